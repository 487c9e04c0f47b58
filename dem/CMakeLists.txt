# demla::dem — 2D bonded-disc DEM engine. HDF5 and toml++ are included by one .cpp each;
# must not depend on demla::la.
demla_add_library(demla_dem ALIAS demla::dem)
