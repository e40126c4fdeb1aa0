omniform_test(leader_ekf_test SOURCES leader_ekf_test.cc DEPS omniform::estimators)
omniform_test(rotation_from_vectors_test SOURCES rotation_from_vectors_test.cc DEPS omniform::estimators)
omniform_test(team_localizer_test SOURCES team_localizer_test.cc DEPS omniform::estimators)
