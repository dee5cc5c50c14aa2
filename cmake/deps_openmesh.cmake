# OpenMesh 9 (libopenmesh-dev): targets OpenMeshCore, OpenMeshTools.
if(TARGET OpenMeshCore)
  return()
endif()
find_package(OpenMesh REQUIRED)
