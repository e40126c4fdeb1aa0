# formation_report's library (DESIGN.md "Contract of the tools"): an LCM log
# -> time series -> metrics JSON, per-robot CSV and PNG figures.
omniform_library(report
  SOURCES
    run_log.cc
    run_series.cc
    collision_counter.cc
    run_metrics.cc
    metrics_json.cc
    csv_export.cc
    plot_canvas.cc
    report_figures.cc
  DEPS omniform::messages omniform::controllers omniform::config ${OpenCV_LIBS})
