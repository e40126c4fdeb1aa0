omniform_test(sim_world_test SOURCES sim_world_test.cc DEPS omniform::sim)
omniform_test(simulator_agent_test SOURCES simulator_agent_test.cc DEPS omniform::sim LABELS threaded)
omniform_test(omni_renderer_test SOURCES omni_renderer_test.cc DEPS omniform::sim ${OpenCV_LIBS})
