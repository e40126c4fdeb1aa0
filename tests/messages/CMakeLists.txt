omniform_lcm_messages(TARGET omniform_test_msgs_lcm SCHEMA_FUNCTION OmniformTestSchemaText
                      FILES probe_inner_t.lcm probe_outer_t.lcm)

omniform_test(lcm_schema_test SOURCES lcm_schema_test.cc DEPS omniform::messages)
omniform_test(guarded_decode_test SOURCES guarded_decode_test.cc
              DEPS omniform::messages omniform_test_msgs_lcm)
omniform_test(decode_fuzz_test SOURCES decode_fuzz_test.cc
              DEPS omniform::messages omniform_test_msgs_lcm TIMEOUT 900)
