# The quadparam command line: a thin main over the pipeline (settings -> run -> status).
set(QP_TOOL_SOURCES
  main.cpp
  info_command.cpp
  input_report.cpp
  pipeline.cpp
  previews.cpp
  ktx2_encoder.cpp
  report.cpp
  output_dir.cpp
  progress.cpp
  batch_command.cpp
  batch_inputs.cpp
)
add_executable(quadparam_cli ${QP_TOOL_SOURCES})
set_target_properties(quadparam_cli PROPERTIES OUTPUT_NAME quadparam RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(quadparam_cli PRIVATE quadparam CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
if(TARGET quadparam_export)
  target_link_libraries(quadparam_cli PRIVATE quadparam_export)
endif()
quadparam_target_defaults(quadparam_cli)
install(TARGETS quadparam_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The installed executable finds the installed libraries beside it (PREFIX/bin -> PREFIX/lib).
set_target_properties(quadparam_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
