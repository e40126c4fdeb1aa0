file(GLOB OMNIFORM_MESSAGE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
omniform_lcm_messages(TARGET omniform_msgs_lcm SCHEMA_FUNCTION OmniformMessageSchemaText
                      FILES ${OMNIFORM_MESSAGE_FILES})

omniform_library(messages SOURCES lcm_schema.cc DEPS omniform_msgs_lcm)
