quadparam_add_test(test_export_atlas atlas.cpp lod_chain.cpp fixture.cpp LIBS quadparam_export)
