omniform_test(config_test
  SOURCES
    config_reader_test.cc
    scenario_config_test.cc
  DEPS omniform::config GTest::gmock)
# The committed scenarios are loaded from the source tree.
target_compile_definitions(config_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
