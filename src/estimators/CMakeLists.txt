# Estimators (§V): the decentralized EKF leader observer and the centralized
# team localizer. The cores (leader_ekf … team_localizer) are pure: no
# threads, no I/O, no clock; leader_observer and team_localizer_agent are the
# live objects around them, estimator_config_adapters the bridge from the
# scenario config.
omniform_library(estimators
  SOURCES
    leader_ekf.cc
    follower_motion_model.cc
    command_history.cc
    rotation_from_vectors.cc
    team_observations.cc
    triangle_solver.cc
    team_localizer.cc
    leader_observer.cc
    team_localizer_agent.cc
    team_leader_estimates.cc
    estimator_config_adapters.cc
  DEPS Eigen3::Eigen omniform::hybrid omniform::agents omniform::messages omniform::config omniform::controllers)
