# demla::la — log-spiral upper-bound limit analysis of cliffs and slopes.
# Depends on Eigen, Boost.Math and NLopt (NLopt only inside src/, never in a public header);
# must not depend on demla::dem.
demla_add_library(demla_la ALIAS demla::la)
