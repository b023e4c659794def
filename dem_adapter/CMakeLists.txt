# dem_adapter: the DEM process (native polygon DEM, LIGGGHTS backend).
# Built so far: the native DEM library (native/, target bdl::dem_native). The
# backend interface and the adapter executable come with their own capability.
add_subdirectory(native)
