# Kinematic integration with exact state, no Box2D (STYLE: the closed loop against z' = k (z_d - z)).
omniform_test(controllers_test
  SOURCES
    separation_bearing_controller_test.cc
    separation_obstacle_controller_test.cc
    triangle_controllers_test.cc
    convoy_controller_test.cc
    robot_models_test.cc
    reactive_behaviours_test.cc
    leader_reference_test.cc
    grasp_pressure_test.cc
  DEPS omniform::controllers GTest::gmock)
