# The bridge's pure cores (protocol, calibration, watchdog, config).
omniform_test(bridge_test
  SOURCES
    truck_protocol_test.cc
    drive_calibration_test.cc
    command_watchdog_test.cc
    bridge_config_test.cc
  DEPS omniform::bridge omniform::config GTest::gmock)
target_compile_definitions(bridge_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The live objects against a fake truck on a pty and video files the tests write.
omniform_test(truck_link_test SOURCES truck_link_test.cc
  DEPS omniform::bridge util GTest::gmock
  LABELS threaded)
omniform_test(camera_publisher_test SOURCES camera_publisher_test.cc
  DEPS omniform::bridge omniform::vision ${OpenCV_LIBS} GTest::gmock
  LABELS threaded)
target_compile_definitions(camera_publisher_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The tool itself, as a child process.
if(TARGET formation_bridge)
  omniform_test(formation_bridge_test SOURCES formation_bridge_test.cc
    DEPS omniform::bridge ${OpenCV_LIBS} util GTest::gmock
    LABELS threaded)
  target_compile_definitions(formation_bridge_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(formation_bridge_test formation_bridge)
endif()
