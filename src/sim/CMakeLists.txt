# The Box2D world, trucks, renderer, faults and the simulator agent that stand
# in for the Clodbuster trucks (docs/DESIGN.md "Simulator").
omniform_library(sim HOT
  SOURCES sim_world.cc truck_drive.cc simulator_agent.cc realtime_pacer.cc parallel_for.cc omni_renderer.cc render_scene.cc
          geometric_sensor.cc sensing_fit.cc
  DEPS omniform::agents omniform::config omniform::controllers omniform::vision box2d::box2d ${OpenCV_LIBS})
# The fast renderer and the per-pixel reference evaluate the same expressions
# in different loops (one vectorized): no fused multiply-add in either, so
# that they agree to the bit whatever -march says.
set_source_files_properties(omni_renderer.cc render_scene.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
