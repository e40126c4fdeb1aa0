omniform_library(agents
  SOURCES bus.cc clock.cc live_object.cc mailbox.cc process.cc
  DEPS omniform::messages Threads::Threads)
