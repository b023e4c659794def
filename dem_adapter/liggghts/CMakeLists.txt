# bdl::dem_liggghts — the liggghts backend: LIGGGHTS 3.8 (Debian's
# libliggghts) embedded through its library interface, behind the same
# Backend interface as native. Built only where libliggghts-dev is found.
if(LIGGGHTS_FOUND)
  add_library(bdl_dem_liggghts src/liggghts_backend.cpp)
  add_library(bdl::dem_liggghts ALIAS bdl_dem_liggghts)
  target_include_directories(bdl_dem_liggghts PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(bdl_dem_liggghts PUBLIC bdl::dem_adapter PRIVATE bdl::dem_native bdl::liggghts bdl::warnings)
endif()
