# Debian's LCM ships no CMake helpers: this is the small one the project uses.
#
# omniform_lcm_messages(TARGET <name> SCHEMA_FUNCTION <c++ function> FILES a.lcm ...)
#   Runs `lcm-gen --cpp` at build time into the build tree (nothing generated is
#   committed) and makes a static library <name> whose users get the generated
#   headers (as SYSTEM includes: they are not our code to warn about) and LCM.
#   The library also holds `const char* <function>()`, returning the text of
#   every .lcm file, which the guarded decoder parses to validate untrusted bytes.
set(OMNIFORM_LCM_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/embed_lcm_schema.cmake)

function(omniform_lcm_messages)
  cmake_parse_arguments(ARG "" "TARGET;SCHEMA_FUNCTION" "FILES" ${ARGN})
  set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/lcmgen)
  set(headers "")
  set(sources "")
  foreach(file ${ARG_FILES})
    get_filename_component(abs ${file} ABSOLUTE)
    file(STRINGS ${abs} package_line REGEX "^[ \t]*package[ \t]+[A-Za-z0-9_]+[ \t]*;")
    string(REGEX REPLACE "^[ \t]*package[ \t]+([A-Za-z0-9_]+).*" "\\1" package "${package_line}")
    if(NOT package)
      message(FATAL_ERROR "${file}: every .lcm file of the project must declare a package")
    endif()
    get_filename_component(type ${file} NAME_WE)
    list(APPEND headers ${gen_dir}/${package}/${type}.hpp)
    list(APPEND sources ${abs})
  endforeach()
  add_custom_command(
    OUTPUT ${headers}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
    COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-hpath ${gen_dir} ${sources}
    DEPENDS ${sources}
    COMMENT "lcm-gen --cpp for ${ARG_TARGET}"
    VERBATIM)
  set(schema_cc ${CMAKE_CURRENT_BINARY_DIR}/${ARG_TARGET}_schema.cc)
  add_custom_command(
    OUTPUT ${schema_cc}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${schema_cc} -DFUNCTION=${ARG_SCHEMA_FUNCTION}
            "-DFILES=${sources}" -P ${OMNIFORM_LCM_EMBED_SCRIPT}
    DEPENDS ${sources} ${OMNIFORM_LCM_EMBED_SCRIPT}
    COMMENT "Embedding the .lcm schemas of ${ARG_TARGET}"
    VERBATIM)
  add_library(${ARG_TARGET} STATIC ${schema_cc} ${headers})
  target_include_directories(${ARG_TARGET} SYSTEM PUBLIC ${gen_dir})
  target_link_libraries(${ARG_TARGET} PUBLIC PkgConfig::LCM)
endfunction()
