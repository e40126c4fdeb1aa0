# formation_report's library (DESIGN.md "Contract of the tools"): an LCM log
# -> time series -> metrics JSON, per-robot CSV, PNG figures and the top-view video;
# the same RunLog collected in memory from a running bus (formation_sim --metrics);
# the files of a seed sweep (formation_sweep); and the live view's state and
# drawing (formation_view, formation_sim --view).
omniform_library(report
  SOURCES
    log_event_walker.cc
    run_log.cc
    run_series.cc
    collision_counter.cc
    run_metrics.cc
    lyapunov_monitor.cc
    json_writer.cc
    metrics_json.cc
    csv_export.cc
    plot_canvas.cc
    report_figures.cc
    object_path.cc
    frame_image.cc
    video_canvas.cc
    video_file_writer.cc
    run_video.cc
    run_log_collector.cc
    sweep_results.cc
    live_view.cc
    live_view_agent.cc
  DEPS omniform::messages omniform::agents omniform::controllers omniform::config ${OpenCV_LIBS})
