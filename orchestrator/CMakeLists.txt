# bdl::orchestrator — case loading and validation, process control, the run
# of each kind, recording; plus the `orchestrator` executable.
add_library(bdl_orchestrator
  src/biaxial.cpp
  src/case_schema.cpp
  src/child_process.cpp
  src/coupling.cpp
  src/cli.cpp
  src/dem_link.cpp
  src/lbm_link.cpp
  src/peer_link.cpp
  src/permeability.cpp
  src/poiseuille.cpp
  src/progress.cpp
  src/recording.cpp
  src/run.cpp
  src/sand_production.cpp
  src/sedimentation.cpp
  src/signals.cpp
  src/vtk_xml.cpp)
add_library(bdl::orchestrator ALIAS bdl_orchestrator)
# The commit the binaries were built from, for the versions a run records
# (refreshed at every build, not only at configure time).
set(BDL_BUILD_ID_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/bdl_build_id.hpp)
add_custom_target(bdl_build_id
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${BDL_BUILD_ID_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/BuildId.cmake
  BYPRODUCTS ${BDL_BUILD_ID_HEADER}
  COMMENT "build id"
  VERBATIM)
add_dependencies(bdl_orchestrator bdl_build_id)
target_include_directories(bdl_orchestrator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bdl_orchestrator
  PUBLIC bdl::protocol nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp CLI11::CLI11 spdlog::spdlog fmt::fmt ZLIB::ZLIB bdl::warnings)
target_compile_definitions(bdl_orchestrator PRIVATE
  BDL_VERSION_STRING="${PROJECT_VERSION}"
  BDL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(orchestrator src/main.cpp)
target_link_libraries(orchestrator PRIVATE bdl::orchestrator bdl::warnings)
