# A robot's agents composed as one node (formation_node, formation_sim --inproc).
omniform_library(nodes
  SOURCES robot_node.cc run_watchers.cc
  DEPS omniform::agents omniform::estimators omniform::formation omniform::vision)
