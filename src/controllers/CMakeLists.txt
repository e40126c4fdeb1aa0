# Control laws of paper §III as pure functions, robot models, saturation,
# Lyapunov functions, leader references and reactive behaviours (DESIGN.md,
# "Controllers"). omniform::config is used by config_adapters.cc only.
omniform_library(controllers
  SOURCES
    controller_types.cc
    decoupling_block.cc
    relative_state.cc
    separation_bearing_controller.cc
    separation_obstacle_controller.cc
    dilation_controller.cc
    separation_separation_controller.cc
    convoy_controller.cc
    lyapunov_functions.cc
    unicycle_model.cc
    car_like_model.cc
    truck_limits.cc
    obstacle_avoider.cc
    collision_recovery.cc
    target_pursuit.cc
    autonomous_navigation.cc
    path_segment.cc
    leader_reference.cc
    reactive_explorer.cc
    grasp_pressure.cc
    config_adapters.cc
  DEPS omniform::config)
