# bdl::lbm — the lattice Boltzmann library (no protocol, no DEM).
add_library(bdl_lbm
  src/coverage.cpp
  src/solver.cpp
  src/solver_checkpoint.cpp)
add_library(bdl::lbm ALIAS bdl_lbm)
target_include_directories(bdl_lbm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bdl_lbm PUBLIC bdl::simd bdl::archive PRIVATE bdl::warnings)

# lbm_server — the process: bdl.v1 requests in, the solver behind them.
add_library(bdl_lbm_service src/service.cpp)
add_library(bdl::lbm_service ALIAS bdl_lbm_service)
target_include_directories(bdl_lbm_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bdl_lbm_service PUBLIC bdl::lbm bdl::protocol spdlog::spdlog PRIVATE bdl::warnings)

add_executable(lbm_server src/main.cpp)
target_link_libraries(lbm_server PRIVATE bdl::lbm_service CLI11::CLI11 bdl::warnings)
