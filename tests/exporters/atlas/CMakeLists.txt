quadparam_add_test(test_export_atlas atlas.cpp fixture.cpp LIBS quadparam_export)
