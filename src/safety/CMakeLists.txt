# Barrier-certificate safety filter on the robot's own perception: the exact
# planar QP and the filter (docs/DESIGN.md "Safety filter"). Pure cores, no I/O.
omniform_library(safety
  SOURCES
    planar_qp.cc
    safety_filter.cc
    safety_hold.cc
  DEPS omniform::controllers Eigen3::Eigen)
