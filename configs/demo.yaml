# The demo job: the PRISM 4 km DEM of the northern Rockies with the GSHHG/WDBII rivers,
# lakes and state borders over the same window (../../shared/data, see its README.md).
# Run from the repository root:  tnm run configs/demo.yaml   (writes out/demo)
# output is relative to this file: <repo>/out/demo (gitignored); threads 0 = all cores.
job: {name: demo, output: ../out/demo, threads: 0}

crs: auto                      # UTM zone of the domain's centre

terrain:
  - path: ../../shared/data/rockies_north_prism_dem.tif

networks:
  - {name: rivers,  path: ../../shared/data/rockies_north_gshhg.gpkg, layer: rivers,  class: river, z: sample}
  - {name: lakes,   path: ../../shared/data/rockies_north_gshhg.gpkg, layer: lakes,   class: lake,  z: sample}
  - {name: borders, path: ../../shared/data/rockies_north_gshhg.gpkg, layer: borders, class: other, z: sample}

tiling:
  tile_size: 250000            # metres: 5 x 2 tiles, so the demo shows borders and the tiled driver
  halo: 10000                  # metres read around a tile (posts are ~4 km apart)

levels:
  # Posts are 3.3-4.6 km apart and heights span 416..3781 m, so metre-scale tolerances
  # would keep nearly every post; these give four clearly different coarser levels.
  tolerances: [10, 25, 50, 100]          # metres, fine to coarse
  horizontal: [1000, 2000, 4000, 8000]   # metres a simplified link may move sideways

rules:
  snap: 500                    # WDBII lines are 1:1M-3M: drop posts within 500 m of a network
  lakes: {drop_interior: false}
  rivers: {monotone: fix, flow: auto}
  # WDBII has a closed river loop of 177 m (rivers fid 11), shorter than the 500 m snap
  # distance: it is skipped and listed in out/demo/qa/input.json (with fail the run
  # would stop there with exit code 3).
  on_bad_feature: skip
  on_bad_sample: skip

outputs:
  - {format: gpkg, level: 0}
  - {format: ply, level: 0}
