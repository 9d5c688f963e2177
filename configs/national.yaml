# TEMPLATE for a national job: a 25 m DEM mosaic, hydrography and transport networks.
# The paths below are files a user would have (they are not in this repository):
# copy this file next to your data, edit the paths, layers and CRS, then run
#   tnm validate national.yaml && tnm run national.yaml --threads 16
# Relative paths are relative to this file's directory.
job:
  name: national
  output: out/national
  threads: 0                   # all cores (or --threads on the command line)
  memory_limit: 8GiB           # per tile; with tiling below a tile needs well under 2 GiB

crs: EPSG:25833                # ETRS89 / UTM zone 33N; or auto

terrain:
  - {path: data/dem_25m.vrt, kind: raster, band: 1, nodata: -9999}

networks:
  - {name: rivers,    path: data/hydro.gpkg,     layer: rivers,    class: river, z: sample}
  - {name: lakes,     path: data/hydro.gpkg,     layer: lakes,     class: lake,  z: attribute, z_field: hoh}
  - {name: coastline, path: data/hydro.gpkg,     layer: coastline, class: coast, z: sample}
  - {name: roads,     path: data/transport.gpkg, layer: roads,     class: road,  z: geometry,
     where: "category IN ('motorway', 'primary', 'secondary')"}
  - {name: railways,  path: data/transport.gpkg, layer: railways,  class: rail,  z: geometry}

tiling:
  tile_size: 10000             # metres: 400 x 400 posts of 25 m per tile
  halo: 200

levels:
  tolerances: [0.5, 2, 8, 32]           # metres: 5 levels, 0 (coarsest) .. 4 (finest)
  horizontal: [1, 4, 16, 64]

rules:
  snap: 0.5
  lakes: {drop_interior: false}
  rivers: {monotone: fix, flow: auto}
  bridges: [[road, river], [rail, river], [road, rail]]   # [upper, lower]
  on_bad_feature: skip         # listed in the QA report; a nightly run keeps going
  on_bad_sample: skip

outputs:
  - {format: tiles3d}
  - {format: gpkg, level: 0}
  - {format: geotiff, level: 2, path: out/national-level2.tif}
