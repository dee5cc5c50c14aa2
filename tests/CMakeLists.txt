# Catch2 tests mirroring the source folders. Each folder's CMakeLists adds its executables with
# quadparam_add_test(). Tests on ../shared/data are tagged [shared]; when that folder is absent
# (a user's clone), they are not run and one CTest entry reports itself skipped instead.
get_filename_component(QUADPARAM_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
if(DEFINED ENV{QUADPARAM_SHARED_DATA})
  set(QUADPARAM_SHARED_DATA_DIR "$ENV{QUADPARAM_SHARED_DATA}")
endif()
if(EXISTS "${QUADPARAM_SHARED_DATA_DIR}/README.md")
  set(QUADPARAM_HAVE_SHARED_DATA ON)
else()
  set(QUADPARAM_HAVE_SHARED_DATA OFF)
endif()
set(QUADPARAM_NODE_DIR "${PROJECT_SOURCE_DIR}/build/node" CACHE PATH "npm readers installed by tools/setup.sh")
message(STATUS "quadparam tests: shared data ${QUADPARAM_SHARED_DATA_DIR} present: ${QUADPARAM_HAVE_SHARED_DATA}")

add_library(quadparam_test_common STATIC common/test_common.cpp common/catch_main.cpp)
target_include_directories(quadparam_test_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(quadparam_test_common PUBLIC quadparam Catch2::Catch2)
target_compile_definitions(quadparam_test_common PRIVATE
  QUADPARAM_SHARED_DATA_DIR="${QUADPARAM_SHARED_DATA_DIR}"
  QUADPARAM_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  QUADPARAM_EXE="$<IF:$<TARGET_EXISTS:quadparam_cli>,$<TARGET_FILE:quadparam_cli>,quadparam>")
quadparam_target_defaults(quadparam_test_common)

# catch_discover_tests hands CTest the test names as a CMake list, so a ';' in a name splits it
# into names that match no test case and the test silently never runs: refuse such names here.
file(GLOB_RECURSE quadparam_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(src IN LISTS quadparam_test_sources)
  file(STRINGS "${src}" bad_names REGEX "TEST_CASE\\(\"[^\"]*;")
  if(bad_names)
    message(FATAL_ERROR "${src}: a test name holds ';', which CTest would split: ${bad_names}")
  endif()
endforeach()

# quadparam_add_test(NAME src... [LIBS libs...] [PRIVATE_INCLUDES]) : one Catch2 executable.
# Test cases tagged [shared] run only when ../shared/data is present.
function(quadparam_add_test name)
  cmake_parse_arguments(T "PRIVATE_INCLUDES" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE quadparam_test_common ${T_LIBS})
  target_compile_definitions(${name} PRIVATE QUADPARAM_NODE_DIR="${QUADPARAM_NODE_DIR}"
    QUADPARAM_EVAL_DIR="${QUADPARAM_SHARED_DATA_DIR}/../eval")
  if(T_PRIVATE_INCLUDES)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/libquadparam/src)
    target_link_libraries(${name} PRIVATE TBB::tbb quadparam_opensubdiv embree)
  endif()
  quadparam_target_defaults(${name})
  if(QUADPARAM_HAVE_SHARED_DATA)
    catch_discover_tests(${name} PROPERTIES TIMEOUT 900)
  else()
    catch_discover_tests(${name} TEST_SPEC "~[shared]" PROPERTIES TIMEOUT 900)
  endif()
endfunction()

if(NOT QUADPARAM_HAVE_SHARED_DATA)
  add_test(NAME shared_data_tests COMMAND ${CMAKE_COMMAND} -E echo "../shared/data is absent: [shared] tests skipped")
  set_tests_properties(shared_data_tests PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
endif()

foreach(dir mesh segment domain hierarchy metrics exporters e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
