# Thin mains over the libraries; every executable lands in the build root.
add_library(omniform_cli STATIC cli/command_line.cc)
target_include_directories(omniform_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(omniform_cli PRIVATE ${OMNIFORM_WARNINGS})
target_link_libraries(omniform_cli PUBLIC ${OpenCV_LIBS})

omniform_tool(formation_bench
  SOURCES formation_bench.cc bench/benchmark.cc bench/bus_bench.cc
  DEPS omniform::agents omniform_cli)
target_include_directories(formation_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

if(TARGET omniform_config)
  omniform_tool(formation_node SOURCES formation_node.cc
    DEPS omniform::agents omniform::config omniform_cli)
endif()
