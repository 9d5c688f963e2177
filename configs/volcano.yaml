# Maunga Whau (Mt Eden): 61 x 87 posts on a nominal 10 m grid in a local engineering
# CRS (not georeferenced; x 0..610 m, y 0..870 m, heights 94..195 m). crs: auto keeps
# a local CRS as the working CRS, since it cannot be reprojected.
job:
  name: volcano
  output: ../out/volcano

crs: auto

terrain:
  - path: ../../shared/data/volcano_dem.tif

levels:
  tolerances: [0.5, 1, 2, 5]          # metres
  horizontal: [5, 10, 20, 40]

outputs:
  - {format: ply, level: 0}
  - {format: obj, level: 2}
