# Hybrid automaton machinery: modes, guarded transitions, hysteresis (pure, no I/O).
omniform_library(hybrid
  SOURCES mode_graph.cc transition_log.cc hysteresis.cc
  DEPS )
