# bdl::dem_native — the in-house 2D polygon DEM (grains, contacts, bonds,
# walls, specimen preparation). No protocol, no LBM: it is driven in-process.
add_library(bdl_dem_native
  src/geometry.cpp
  src/contact.cpp
  src/world.cpp
  src/world_checkpoint.cpp
  src/specimen.cpp)
add_library(bdl::dem_native ALIAS bdl_dem_native)
target_include_directories(bdl_dem_native PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bdl_dem_native PUBLIC bdl::simd bdl::archive PRIVATE bdl::warnings)
