omniform_test(log_event_reader_test SOURCES log_event_reader_test.cc DEPS omniform::replay)
omniform_test(logged_run_test SOURCES logged_run_test.cc DEPS omniform::replay)
omniform_test(output_comparison_test SOURCES output_comparison_test.cc DEPS omniform::replay)
if(TARGET formation_replay AND TARGET formation_sim)
  # Runs the built tools: a 3 s lockstep log of the paper scenario, then its replays.
  omniform_test(formation_replay_test SOURCES formation_replay_test.cc DEPS omniform::messages ${OpenCV_LIBS}
                LABELS threaded TIMEOUT 900)
  target_compile_definitions(formation_replay_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(formation_replay_test formation_sim formation_replay)
endif()
if(TARGET formation_replay AND TARGET formation_sim AND TARGET formation_report)
  # Runs the built tools on logs it writes (a few seconds each) and damaged copies of them.
  omniform_test(replay_logs_test SOURCES replay_logs_test.cc DEPS omniform::messages ${OpenCV_LIBS}
                LABELS threaded TIMEOUT 900)
  target_compile_definitions(replay_logs_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(replay_logs_test formation_sim formation_replay formation_report)
endif()
