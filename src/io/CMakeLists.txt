# Input readers over GDAL/OGR (rasters, scattered points, network layers) and CRS
# handling. GDAL stays private to this module; config/job_config.hpp is header-only
# and reached through the src/ include path.
tnm_module(io
  SOURCES crs.cpp readers.cpp raster_reader.cpp point_reader.cpp vector_reader.cpp
          gdal_support.cpp convex_hull.cpp self_intersection.cpp domain_clipper.cpp
          input_shape.cpp terrain_window.cpp point_index.cpp csv_points.cpp
  PUBLIC_DEPS tnm_model
  PRIVATE_DEPS GDAL::GDAL fmt::fmt TBB::tbb)
