# bdl::dem_adapter — the backend interface (plain SI structs), the native
# backend over bdl::dem_native and the bdl.v1 request handler.
# bdl::dem_backends — the backends by name (native; liggghts from
# ../liggghts when libliggghts was found); dem_adapter is a thin main()
# around them. Never links or includes the LBM.
add_library(bdl_dem_adapter
  src/native_backend.cpp
  src/service.cpp)
add_library(bdl::dem_adapter ALIAS bdl_dem_adapter)
target_include_directories(bdl_dem_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bdl_dem_adapter PUBLIC bdl::protocol spdlog::spdlog PRIVATE bdl::dem_native bdl::warnings)

add_library(bdl_dem_backends src/backends.cpp)
add_library(bdl::dem_backends ALIAS bdl_dem_backends)
target_link_libraries(bdl_dem_backends PUBLIC bdl::dem_adapter PRIVATE bdl::warnings)
if(LIGGGHTS_FOUND)
  target_link_libraries(bdl_dem_backends PRIVATE bdl::dem_liggghts)
  target_compile_definitions(bdl_dem_backends PRIVATE BDL_HAVE_LIGGGHTS=1)
else()
  target_compile_definitions(bdl_dem_backends PRIVATE BDL_HAVE_LIGGGHTS=0)
endif()

add_executable(dem_adapter src/main.cpp)
target_link_libraries(dem_adapter PRIVATE bdl::dem_backends CLI11::CLI11 bdl::warnings)
