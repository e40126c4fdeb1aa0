# Formations F = (g, r, H), control graphs, palettes and the switching strategy (paper §IV).
omniform_library(formation
  SOURCES
    control_graph.cc
    controller_agents.cc
    controller_choice.cc
    follower_control.cc
    pass_clearance.cc
    follower_mode_selector.cc
    formation_coordinator.cc
    formation_shape.cc
    formation_transition.cc
  DEPS omniform::agents omniform::config omniform::controllers omniform::hybrid omniform::safety Eigen3::Eigen)
