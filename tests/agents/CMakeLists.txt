omniform_test(bus_test SOURCES bus_test.cc DEPS omniform::agents LABELS threaded)
omniform_test(log_recorder_test SOURCES log_recorder_test.cc DEPS omniform::agents ${OpenCV_LIBS} LABELS threaded)
omniform_test(live_object_test SOURCES live_object_test.cc DEPS omniform::agents LABELS threaded
              TIMEOUT 600)
omniform_test(clock_test SOURCES clock_test.cc DEPS omniform::agents LABELS threaded)
omniform_test(teammate_liveness_test SOURCES teammate_liveness_test.cc DEPS omniform::agents)
