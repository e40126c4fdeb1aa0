omniform_test(bus_test SOURCES bus_test.cc DEPS omniform::agents LABELS threaded)
omniform_test(log_recorder_test SOURCES log_recorder_test.cc DEPS omniform::agents ${OpenCV_LIBS} LABELS threaded)
omniform_test(live_object_test SOURCES live_object_test.cc DEPS omniform::agents LABELS threaded
              TIMEOUT 600)
omniform_test(clock_test SOURCES clock_test.cc DEPS omniform::agents LABELS threaded)
omniform_test(teammate_liveness_test SOURCES teammate_liveness_test.cc DEPS omniform::agents)
omniform_test(executor_test SOURCES executor_test.cc DEPS omniform::agents LABELS threaded TIMEOUT 300)
if(TARGET formation_sim AND TARGET formation_node)
  # run.threads: per_agent and pool give the same lockstep run (formation_sim --inproc).
  omniform_test(pool_closed_loop_test SOURCES pool_closed_loop_test.cc DEPS omniform::messages
                LABELS threaded TIMEOUT 900)
  target_compile_definitions(pool_closed_loop_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(pool_closed_loop_test formation_sim formation_node)
endif()
