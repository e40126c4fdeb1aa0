omniform_test(leader_ekf_test SOURCES leader_ekf_test.cc DEPS omniform::estimators)
omniform_test(rotation_from_vectors_test SOURCES rotation_from_vectors_test.cc DEPS omniform::estimators)
omniform_test(team_localizer_test SOURCES team_localizer_test.cc DEPS omniform::estimators)
omniform_test(estimator_config_test SOURCES estimator_config_test.cc DEPS omniform::estimators)
target_compile_definitions(estimator_config_test PRIVATE OMNIFORM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The agents' wiring tests run threads over memq://: also under ThreadSanitizer.
omniform_test(leader_observer_test SOURCES leader_observer_test.cc DEPS omniform::estimators LABELS threaded)
omniform_test(team_localizer_agent_test SOURCES team_localizer_agent_test.cc DEPS omniform::estimators LABELS threaded)
# The observer in the closed loop: car-like trucks, SB12C on its own estimate.
omniform_test(leader_ekf_loop_test SOURCES leader_ekf_loop_test.cc DEPS omniform::estimators omniform::controllers)
# The followers' estimates from the team localizer (estimators.controller_input: team_localizer).
omniform_test(team_leader_estimates_test SOURCES team_leader_estimates_test.cc DEPS omniform::estimators
              LABELS threaded)
