# End-to-end tests: run the real quadparam executable and read its files back.
quadparam_add_test(test_e2e_cli cli_contract.cpp)
add_dependencies(test_e2e_cli quadparam_cli)
quadparam_add_test(test_e2e_robustness robustness.cpp)
add_dependencies(test_e2e_robustness quadparam_cli)
quadparam_add_test(test_e2e_determinism determinism.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_e2e_determinism quadparam_cli)
