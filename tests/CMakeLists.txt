# One folder per area; each adds its GoogleTest executables with omniform_test().
foreach(area messages agents hybrid config)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
