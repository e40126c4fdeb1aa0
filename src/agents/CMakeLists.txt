omniform_library(agents
  SOURCES bus.cc clock.cc executor.cc heartbeat_agent.cc live_object.cc log_recorder.cc mailbox.cc process.cc teammate_liveness.cc
  DEPS omniform::messages Threads::Threads ${OpenCV_LIBS})
