# The exact planar QP against brute force, and the barrier filter on the
# car-like truck model (docs/DESIGN.md "Safety filter").
omniform_test(safety_test
  SOURCES planar_qp_test.cc safety_filter_test.cc safety_hold_test.cc
  DEPS omniform::safety)
omniform_test(safety_agent_test SOURCES safety_agent_test.cc DEPS omniform::formation LABELS threaded)
target_compile_definitions(safety_agent_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
omniform_test(safety_config_test SOURCES safety_config_test.cc DEPS omniform::config)
target_compile_definitions(safety_config_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
