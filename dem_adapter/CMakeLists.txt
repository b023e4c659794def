# dem_adapter: the DEM process (native polygon DEM, LIGGGHTS backend).
# native/: the native DEM library (bdl::dem_native). adapter/: the backend
# interface, the native backend, the request handler (bdl::dem_adapter) and
# the dem_adapter executable. The LIGGGHTS backend is not built yet.
add_subdirectory(native)
add_subdirectory(adapter)
