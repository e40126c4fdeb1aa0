# Estimators (§V): the decentralized EKF leader observer and the centralized
# team localizer. Pure cores: no threads, no I/O, no clock.
omniform_library(estimators
  SOURCES leader_ekf.cc rotation_from_vectors.cc team_observations.cc triangle_solver.cc team_localizer.cc
  DEPS Eigen3::Eigen omniform::hybrid)
