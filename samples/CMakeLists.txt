# Numbered sample programs using the library API, each one main.cpp with narrated comments. Built
# inside the project (QUADPARAM_BUILD_SAMPLES), or on their own against an installed quadparam:
#   cmake --install build --prefix /opt/quadparam
#   cmake -S samples -B build-samples -DCMAKE_PREFIX_PATH=/opt/quadparam && cmake --build build-samples
# Each sample checks its own result and exits non-zero when it is wrong (samples/run_samples.sh).
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.21)
  project(quadparam_samples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  find_package(quadparam 0.1 REQUIRED CONFIG)
endif()

foreach(sample 01_quad_domain 02_hierarchy_editing)
  add_executable(sample_${sample} ${sample}/main.cpp)
  target_link_libraries(sample_${sample} PRIVATE quadparam::quadparam)
  if(COMMAND quadparam_target_defaults)
    quadparam_target_defaults(sample_${sample})
  endif()
endforeach()
