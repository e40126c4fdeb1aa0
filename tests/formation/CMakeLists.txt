omniform_test(formation_test
  SOURCES control_graph_test.cc formation_shape_test.cc follower_mode_selector_test.cc
          formation_coordinator_test.cc follower_control_test.cc feed_forward_test.cc
          safety_hold_loop_test.cc pass_clearance_test.cc formation_transition_test.cc
          convoy_switch_loop_test.cc
  DEPS omniform::formation)
target_compile_definitions(formation_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
omniform_test(controller_agents_test SOURCES controller_agents_test.cc DEPS omniform::formation LABELS threaded)
target_compile_definitions(controller_agents_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The grasp of §VI-B.4 in the Box2D world (trucks' lag, the box's friction and contacts).
omniform_test(grasp_pressure_loop_test SOURCES grasp_pressure_loop_test.cc DEPS omniform::formation omniform::sim)
target_compile_definitions(grasp_pressure_loop_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
