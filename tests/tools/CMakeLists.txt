# The sources stand on their own: docs/DESIGN.md is the design, nothing points
# outside the repository or cites an issue number.
omniform_test(source_hygiene_test SOURCES source_hygiene_test.cc)
target_compile_definitions(source_hygiene_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET formation_node)
  omniform_test(formation_node_test SOURCES formation_node_test.cc DEPS omniform::messages
                LABELS threaded)
  target_compile_definitions(formation_node_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(formation_node_test formation_node)
endif()
if(TARGET formation_sim)
  omniform_test(formation_sim_test SOURCES formation_sim_test.cc DEPS omniform::messages omniform::controllers ${OpenCV_LIBS}
                LABELS threaded TIMEOUT 900)
  target_compile_definitions(formation_sim_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(formation_sim_test formation_sim)
  # sensing.mode geometric end to end, and formation_sensing_fit on a rendered log.
  omniform_test(geometric_sensing_test SOURCES geometric_sensing_test.cc
                DEPS omniform::messages omniform::controllers omniform::config ${OpenCV_LIBS} LABELS threaded TIMEOUT 600)
  target_compile_definitions(geometric_sensing_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(geometric_sensing_test formation_sim formation_sensing_fit)
endif()
if(TARGET formation_sim)
  # §VI-B.2 with the centralized observer and pure feedback (paper_triangle_line.yaml, 15 s).
  omniform_test(paper_triangle_test SOURCES paper_triangle_test.cc DEPS omniform::messages omniform::controllers
                ${OpenCV_LIBS} LABELS threaded TIMEOUT 600)
  target_compile_definitions(paper_triangle_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(paper_triangle_test formation_sim)
endif()
if(TARGET formation_sim)
  # §VI-B.4 distributed manipulation (configs/paper_box.yaml, 15 s).
  omniform_test(paper_box_test SOURCES paper_box_test.cc DEPS omniform::messages omniform::controllers
                ${OpenCV_LIBS} LABELS threaded TIMEOUT 600)
  target_compile_definitions(paper_box_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(paper_box_test formation_sim)
endif()
if(TARGET formation_sim)
  # The scale scenarios (configs/scale_*.yaml) for a few simulated seconds each:
  # the 30-robot wedge and the 100-robot convoy (about 10 s on 2 cores) ...
  omniform_test(scale_scenarios_test SOURCES scale_scenarios_test.cc DEPS ${OpenCV_LIBS} LABELS threaded TIMEOUT 600)
  target_compile_definitions(scale_scenarios_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" OMNIFORM_SCALE_1000=0)
  add_dependencies(scale_scenarios_test formation_sim)
  # ... and the 1 000-robot lattice on its own, not under ThreadSanitizer
  # (no `threaded` label): most of its wall time is the process's set-up and
  # tear-down of 1 000 robots' subscriptions, not the 3 s it simulates.
  omniform_test(scale_1000_test SOURCES scale_scenarios_test.cc DEPS ${OpenCV_LIBS} TIMEOUT 600)
  target_compile_definitions(scale_1000_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" OMNIFORM_SCALE_1000=1)
  add_dependencies(scale_1000_test formation_sim)
  # 5 000 agents on the machine's cores: alone, not beside other tests' processes.
  set_tests_properties(scale_1000_test PROPERTIES RUN_SERIAL TRUE)
endif()
if(TARGET formation_render)
  omniform_test(formation_render_test SOURCES formation_render_test.cc DEPS ${OpenCV_LIBS})
  target_compile_definitions(formation_render_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(formation_render_test formation_render)
endif()
if(TARGET formation_sim AND TARGET formation_node)
  # Separate processes over udpm:// in a private network namespace (unshare -n).
  omniform_test(multiprocess_test SOURCES multiprocess_test.cc DEPS omniform::messages omniform::controllers
                LABELS threaded TIMEOUT 900)
  target_compile_definitions(multiprocess_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(multiprocess_test formation_sim formation_node)
  # Without unshare -n the test skips (GTEST_SKIP, kNoNetworkNamespace): ctest
  # says "Skipped", and .ci/run fails where unshare -n works.
  set_tests_properties(multiprocess_test PROPERTIES
    SKIP_REGULAR_EXPRESSION "multiprocess_test: unshare -n is not permitted here")
  # Ten formation_node processes and formation_sim in a private network
  # namespace, geometric sensing (configs/team10_geometric.yaml): every command
  # and metric bit for bit the in-process run's. Skips as multiprocess_test does.
  omniform_test(multiprocess_scale_test SOURCES multiprocess_scale_test.cc DEPS omniform::messages
                LABELS threaded TIMEOUT 600)
  target_compile_definitions(multiprocess_scale_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(multiprocess_scale_test formation_sim formation_node)
  set_tests_properties(multiprocess_scale_test PROPERTIES
    SKIP_REGULAR_EXPRESSION "multiprocess_scale_test: unshare -n is not permitted here")
endif()
if(TARGET formation_sim AND TARGET formation_report)
  # tools/demo itself on a 4 s run, with this build tree.
  omniform_test(demo_test SOURCES demo_test.cc DEPS ${OpenCV_LIBS} LABELS threaded TIMEOUT 600)
  target_compile_definitions(demo_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(demo_test formation_sim formation_report)
endif()
if(TARGET formation_sweep AND TARGET formation_report)
  # The seed sweep, and formation_sim's --metrics and --vary-start it runs on.
  omniform_test(formation_sweep_test SOURCES formation_sweep_test.cc
                DEPS omniform::report omniform::messages omniform::controllers ${OpenCV_LIBS}
                LABELS threaded TIMEOUT 600)
  target_compile_definitions(formation_sweep_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(formation_sweep_test formation_sweep formation_sim formation_report)
endif()
# The closed loop over ten untuned seeds of each paper scenario (reduced durations).
if(TARGET formation_sweep)
  omniform_test(closed_loop_sweep_test SOURCES closed_loop_sweep_test.cc DEPS ${OpenCV_LIBS}
                LABELS threaded TIMEOUT 1200)
  target_compile_definitions(closed_loop_sweep_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(closed_loop_sweep_test formation_sweep formation_sim)
  set_tests_properties(closed_loop_sweep_test PROPERTIES
    SKIP_REGULAR_EXPRESSION "closed_loop_sweep_test: too long under ThreadSanitizer")
endif()
# The short subset of tools/reproduce (the paper's §VI-B.2 triangles and the
# §VI-B.3 passage: three seeds each, the triangles at 20 s) with its targets
# as assertions (--check: exit 1 on a target not met). Not labelled threaded:
# its runs are the same agents as closed_loop_sweep_test's, at a tenth of real
# time under ThreadSanitizer.
if(TARGET formation_sweep AND TARGET formation_sim AND TARGET formation_report)
  add_test(NAME reproduce_quick_test
           COMMAND ${PROJECT_SOURCE_DIR}/tools/reproduce --quick --check --only 2,5 --jobs 2
                   --bin ${PROJECT_BINARY_DIR} --out ${PROJECT_BINARY_DIR}/reproduce_quick)
  set_tests_properties(reproduce_quick_test PROPERTIES TIMEOUT 900)
endif()
# Every tool's JSON through a strict RFC 8259 parser (tests/report/strict_json.h).
if(TARGET formation_sim AND TARGET formation_report AND TARGET formation_replay AND TARGET formation_sweep
   AND TARGET formation_bench)
  omniform_test(tools_json_test SOURCES tools_json_test.cc LABELS threaded TIMEOUT 900)
  target_compile_definitions(tools_json_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(tools_json_test formation_sim formation_report formation_replay formation_sweep formation_bench)
endif()
# The README's quick output blocks (replay, report, bridge) are the current
# code's output, numbers masked (tools/readme-output --check).
if(TARGET formation_sim AND TARGET formation_report AND TARGET formation_replay AND TARGET formation_bridge)
  add_test(NAME readme_output_test COMMAND ${PROJECT_SOURCE_DIR}/tools/readme-output --check)
  set_tests_properties(readme_output_test PROPERTIES ENVIRONMENT "BUILD_DIR=${PROJECT_BINARY_DIR}"
                       LABELS threaded TIMEOUT 300)
endif()
if(TARGET formation_sim AND TARGET formation_view)
  # The live view's arguments, without a display.
  omniform_test(formation_view_test SOURCES formation_view_test.cc DEPS ${OpenCV_LIBS} LABELS threaded TIMEOUT 300)
  target_compile_definitions(formation_view_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(formation_view_test formation_sim formation_view)
  # The live view in a window on an X server of the test's own (Xvfb); skips
  # without Xvfb (kNoXvfb) or, for formation_view over udpm://, without unshare -n.
  omniform_test(live_view_xvfb_test SOURCES live_view_xvfb_test.cc DEPS ${OpenCV_LIBS} LABELS threaded TIMEOUT 600)
  target_compile_definitions(live_view_xvfb_test PRIVATE
    OMNIFORM_BINARY_DIR="${PROJECT_BINARY_DIR}" OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(live_view_xvfb_test formation_sim formation_view)
  set_tests_properties(live_view_xvfb_test PROPERTIES
    SKIP_REGULAR_EXPRESSION "live_view_xvfb_test: Xvfb is not installed;live_view_xvfb_test: unshare -n is not permitted here;live_view_xvfb_test: the window's Qt/GLX/X11 stack is not run under ThreadSanitizer")
endif()
