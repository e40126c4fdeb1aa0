# The Box2D world, trucks, renderer, faults and the simulator agent that stand
# in for the Clodbuster trucks (issue 4).
omniform_library(sim
  SOURCES sim_world.cc simulator_agent.cc omni_renderer.cc
  DEPS omniform::agents omniform::config omniform::controllers omniform::vision box2d::box2d ${OpenCV_LIBS})
