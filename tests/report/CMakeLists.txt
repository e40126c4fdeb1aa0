omniform_test(report_test
  SOURCES run_log_test.cc run_series_test.cc run_metrics_test.cc collision_counter_test.cc
          csv_export_test.cc report_figures_test.cc object_and_frame_metrics_test.cc run_video_test.cc
          run_verdict_test.cc fault_metrics_test.cc sweep_results_test.cc json_writer_test.cc lyapunov_monitor_test.cc
          carried_object_metrics_test.cc carried_grasp_verdict_test.cc
  DEPS omniform::report omniform::sim)
target_compile_definitions(report_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET formation_report)
  omniform_test(formation_report_test SOURCES formation_report_test.cc DEPS omniform::report)
  target_compile_definitions(formation_report_test PRIVATE OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(formation_report_test formation_report)
endif()
if(TARGET formation_sim)
  # The stability monitor on a real in-process run of configs/paper_switching.yaml (about 5 s).
  omniform_test(lyapunov_run_test SOURCES lyapunov_run_test.cc DEPS omniform::report)
  target_compile_definitions(lyapunov_run_test PRIVATE OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                                       OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(lyapunov_run_test formation_sim)
endif()
# The live view's core (formation_view, formation_sim --view), drawn without a display.
omniform_test(live_view_test SOURCES live_view_test.cc DEPS omniform::report LABELS threaded)
