# Embree 3 (libembree-dev): target embree.
if(TARGET embree)
  return()
endif()
find_package(embree 3 REQUIRED)
