# Typed, validated scenario configuration read with cv::FileStorage (DESIGN.md, "Configuration").
omniform_library(config
  SOURCES
    config_error.cc
    config_document.cc
    config_node.cc
    config_reader.cc
    value_range.cc
    robot_config.cc
    formation_config.cc
    leader_config.cc
    world_config.cc
    estimator_config.cc
    vision_config.cc
    bridge_config.cc
    safety_config.cc
    scenario_config.cc
    scenario_validation.cc
    control_graph_rules.cc
  DEPS ${OpenCV_LIBS} Eigen3::Eigen)
