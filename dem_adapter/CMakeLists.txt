# dem_adapter: the DEM process (native polygon DEM, LIGGGHTS backend).
# native/: the native DEM library (bdl::dem_native). liggghts/: the LIGGGHTS
# backend (bdl::dem_liggghts, where libliggghts-dev is found). adapter/: the
# backend interface, the native backend, the request handler
# (bdl::dem_adapter), the backends by name and the dem_adapter executable.
add_subdirectory(native)
add_subdirectory(liggghts)
add_subdirectory(adapter)
