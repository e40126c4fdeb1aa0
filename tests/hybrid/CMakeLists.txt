omniform_test(hybrid_automaton_test SOURCES hybrid_automaton_test.cc DEPS omniform::hybrid GTest::gmock)
