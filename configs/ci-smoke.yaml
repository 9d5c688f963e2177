# CI smoke job: the small Jacksboro 3-arc-second DEM (403 x 344 posts, about 30 x 32 km),
# two threads and 2 x 2 tiles so that borders and the tile pipeline are exercised.
job:
  name: ci-smoke
  output: ../out/ci-smoke
  threads: 2
  memory_limit: 512MiB

crs: auto

terrain:
  - path: ../../shared/data/jacksboro_dem.tif

tiling:
  tile_size: 16000             # metres
  halo: 200

levels:
  tolerances: [1, 5, 20]       # metres; heights span 236..1076 m

outputs:
  - {format: gpkg, level: 0}
