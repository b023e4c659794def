# dem_adapter: the DEM process (native polygon DEM, LIGGGHTS backend).
# Not built yet: the native DEM and the adapter executable come with their own
# capability; this folder holds the seam so the layout is complete.
