# Numbered sample programs using the library API, each one main.cpp with narrated comments.
foreach(sample 01_quad_domain 02_hierarchy_editing)
  add_executable(sample_${sample} ${sample}/main.cpp)
  target_link_libraries(sample_${sample} PRIVATE quadparam)
  quadparam_target_defaults(sample_${sample})
endforeach()
