# Scattered points: the CGAL "b9" airborne LiDAR cloud (22,300 points, 91 x 112 m,
# z 73.5..97.2 m) read from CSV. The CSV has no CRS and the real one is unknown, so the
# input is declared to be in a local metric CRS; with crs: auto the working CRS is
# then that local CRS (nothing to reproject).
job:
  name: points
  output: ../out/points

crs: auto

terrain:
  - path: ../../shared/data/cgal_b9_lidar.csv
    kind: points
    z_field: z                 # the CSV's columns are x, y, z, label
    crs: 'LOCAL_CS["unknown projected CRS (metres)",UNIT["metre",1]]'

levels:
  tolerances: [0.25, 0.5, 1, 2]   # metres; roofs and trees make a rough surface

rules:
  snap: 0
  on_bad_sample: skip          # one x,y pair appears twice with different z

outputs:
  - {format: ply, level: 0}
