# demla::la — log-spiral upper-bound limit analysis of cliffs and slopes.
# Depends on Eigen (public: points in the API), Boost.Math (root brackets and the field quadrature, private) and NLopt
# (only inside src/optimizer_nlopt.cpp, never in a public header); must not depend on demla::dem
# (numbers as text: the shared header-only demla::text).
demla_add_library(demla_la ALIAS demla::la SOURCES
  src/geometry.cpp
  src/moments.cpp
  src/intersect.cpp
  src/profile.cpp
  src/mechanism.cpp
  src/optimizer_nlopt.cpp
  src/critical.cpp
  src/sequence.cpp
  src/window.cpp
  src/practice.cpp
  src/fronts.cpp
  src/fronts_sequence.cpp)
target_link_libraries(demla_la PUBLIC Eigen3::Eigen PRIVATE demla::text Boost::headers NLopt::nlopt Threads::Threads)
