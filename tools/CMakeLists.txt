# Thin mains over the libraries; every executable lands in the build root.
add_library(omniform_cli STATIC cli/command_line.cc cli/robot_scenario.cc cli/thread_selection.cc)
target_include_directories(omniform_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(omniform_cli PRIVATE ${OMNIFORM_WARNINGS})
target_link_libraries(omniform_cli PUBLIC ${OpenCV_LIBS} omniform::config)

# formation_bench: one bench/<area>_bench.cc per library area, built in when
# the area's library exists. It needs the report library: --json goes through
# its JsonWriter, as every tool's JSON.
if(TARGET omniform_report)
  set(bench_sources formation_bench.cc bench/benchmark.cc bench/bus_bench.cc bench/run_environment.cc)
  set(bench_deps omniform::agents omniform::report omniform_cli)
  foreach(area controllers safety formation estimators vision sim nodes)
    # The vision benchmark draws its frames with the simulator's renderer.
    if(area STREQUAL "vision" AND NOT TARGET omniform_sim)
      continue()
    endif()
    if(TARGET omniform_${area} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/${area}_bench.cc)
      list(APPEND bench_sources bench/${area}_bench.cc)
      list(APPEND bench_deps omniform::${area})
    endif()
  endforeach()
  # The scale scenarios (configs/scale_*.yaml) run whole teams: nodes and simulator.
  if(TARGET omniform_nodes AND TARGET omniform_sim)
    list(APPEND bench_sources bench/scale_bench.cc)
  endif()
  omniform_tool(formation_bench SOURCES ${bench_sources} DEPS ${bench_deps})
  target_include_directories(formation_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
  # The commit the results came from (bench/run_environment.h), taken at every build.
  add_custom_target(formation_bench_git_revision
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/bench/git_revision.h
            -P ${CMAKE_CURRENT_SOURCE_DIR}/bench/git_revision.cmake
    BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/bench/git_revision.h
    COMMENT "git describe for formation_bench"
    VERBATIM)
  add_dependencies(formation_bench formation_bench_git_revision)
endif()

if(TARGET omniform_nodes)
  omniform_tool(formation_node SOURCES formation_node.cc
    DEPS omniform::agents omniform::config omniform::nodes omniform_cli)
endif()

if(TARGET omniform_report)
  omniform_tool(formation_report SOURCES formation_report.cc
    DEPS omniform::report omniform_cli)
endif()

if(TARGET omniform_report)
  # The live view's window (report/live_view.h in an OpenCV window), for
  # formation_view and formation_sim --view.
  add_library(omniform_live_view_window STATIC cli/live_view_window.cc)
  target_include_directories(omniform_live_view_window PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(omniform_live_view_window PRIVATE ${OMNIFORM_WARNINGS})
  target_link_libraries(omniform_live_view_window PUBLIC omniform::report ${OpenCV_LIBS})
  omniform_tool(formation_view SOURCES formation_view.cc
    DEPS omniform_live_view_window omniform::agents omniform::config omniform_cli)
endif()

if(TARGET omniform_nodes AND TARGET omniform_sim AND TARGET omniform_report)
  # --metrics computes the report's metrics in the process (src/report); --view draws the live view.
  omniform_tool(formation_sim SOURCES formation_sim.cc
    DEPS omniform::nodes omniform::sim omniform::config omniform::report omniform_live_view_window omniform_cli
         ${OpenCV_LIBS})
  # Runs formation_sim once per seed, several at a time, and summarises the verdicts.
  omniform_tool(formation_sweep SOURCES formation_sweep.cc
    DEPS omniform::report omniform::config omniform_cli ${OpenCV_LIBS})
  add_dependencies(formation_sweep formation_sim)
endif()
if(TARGET omniform_sim)
  omniform_tool(formation_render SOURCES formation_render.cc DEPS omniform::sim omniform_cli ${OpenCV_LIBS})
  # Fits the geometric sensor's noise model to a rendered run's log.
  omniform_tool(formation_sensing_fit SOURCES formation_sensing_fit.cc
    DEPS omniform::sim omniform::report omniform::config omniform_cli ${OpenCV_LIBS})
endif()

# The radio bridge to a real truck (src/bridge).
if(TARGET omniform_bridge AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/formation_bridge.cc)
  omniform_tool(formation_bridge SOURCES formation_bridge.cc
    DEPS omniform::bridge omniform::config omniform_cli ${OpenCV_LIBS})
endif()

# Re-runs perception, estimation and control on a log (src/replay).
if(TARGET omniform_replay AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/formation_replay.cc)
  omniform_tool(formation_replay SOURCES formation_replay.cc
    DEPS omniform::replay omniform::config omniform_cli)
endif()

# Learns a collar colour's YUV thresholds from sample frames (src/vision).
if(TARGET omniform_vision AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/formation_calibrate_colors.cc)
  omniform_tool(formation_calibrate_colors SOURCES formation_calibrate_colors.cc
    DEPS omniform::vision omniform::config omniform_cli ${OpenCV_LIBS})
endif()
