# libFuzzer targets (QUADPARAM_FUZZ=ON, clang only): one per reader and one for the pipeline on
# tiny meshes. The library itself is instrumented for coverage (fuzzer-no-link) and sanitized by
# quadparam_target_defaults(); tools/run_fuzz.sh builds and runs them, seeded from corpus/ and from
# the seeds make_seeds.py writes into the build folder.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "QUADPARAM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()

set(QP_FUZZ_TARGETS
  fuzz_read_obj fuzz_read_ply fuzz_read_off fuzz_read_stl fuzz_read_gltf fuzz_read_glb
  fuzz_read_features fuzz_pipeline)
foreach(t ${QP_FUZZ_TARGETS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE quadparam TBB::tbb)
  quadparam_target_defaults(${t})
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
add_custom_target(quadparam_fuzz DEPENDS ${QP_FUZZ_TARGETS})

# Seed corpora generated into the build folder (valid small files of every format plus hostile
# variants): fuzz/seeds/<format>/.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/fuzz/seeds/.stamp
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.py ${PROJECT_BINARY_DIR}/fuzz/seeds
  COMMAND ${CMAKE_COMMAND} -E touch ${PROJECT_BINARY_DIR}/fuzz/seeds/.stamp
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.py
  COMMENT "Generating fuzz seed corpora")
add_custom_target(quadparam_fuzz_seeds ALL DEPENDS ${PROJECT_BINARY_DIR}/fuzz/seeds/.stamp)
