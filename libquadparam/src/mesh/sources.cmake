# mesh/: types, I/O, validation (owned by the mesh phase).
set(QP_MESH_SOURCES
  src/mesh/triangle_mesh.cpp
  src/mesh/topology.cpp
  src/mesh/load.cpp
)
set(QP_MESH_HEADERS
  include/quadparam/mesh/types.h
  include/quadparam/mesh/triangle_mesh.h
  include/quadparam/mesh/poly_mesh.h
  include/quadparam/mesh/topology.h
  include/quadparam/mesh/surface_query.h
  include/quadparam/mesh/load.h
)
