# formation_replay's library: a run's LCM log re-run through the robots'
# nodes, and the new outputs compared with the logged ones.
omniform_library(replay
  SOURCES
    log_event_reader.cc
    run_outputs.cc
    logged_run.cc
    output_comparison.cc
    output_collector.cc
    run_replayer.cc
    replay_summary.cc
  DEPS omniform::nodes omniform::agents omniform::messages omniform::config omniform::report ${OpenCV_LIBS})
