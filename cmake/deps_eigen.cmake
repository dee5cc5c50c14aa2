# Eigen 3 (libeigen3-dev): header-only, used in public headers.
if(TARGET Eigen3::Eigen)
  return()
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
