# One folder per area; each adds its GoogleTest executables with omniform_test().
foreach(area ${OMNIFORM_BUILD_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# Tests of the command-line tools (exit codes, messages, signals).
add_subdirectory(tools)
