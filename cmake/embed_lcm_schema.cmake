# cmake -P script: writes OUTPUT, a C++ file defining `const char* FUNCTION()`
# that returns the concatenated text of the .lcm FILES.
set(text "")
foreach(file ${FILES})
  file(READ ${file} content)
  string(APPEND text "${content}\n")
endforeach()
if(text MATCHES "\\)lcm\"")
  message(FATAL_ERROR "an .lcm file contains the raw-string delimiter )lcm\"")
endif()
file(WRITE ${OUTPUT}.tmp "// Generated from the .lcm files; do not edit.\nconst char* ${FUNCTION}();\nconst char* ${FUNCTION}() {\n  return R\"lcm(${text})lcm\";\n}\n")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
