#pragma once
//! \file topology.h
//! \brief Corner-based adjacency of a triangle mesh and its topological summary (components,
//! boundary loops, genus), computed in O(F log F) without OpenMesh's per-element overhead.

#include "quadparam/mesh/triangle_mesh.h"

#include <vector>

namespace quadparam {

//! Adjacency of a triangle mesh. Corner c = 3 t + i of triangle t starts the directed edge
//! (triangles[t][i], triangles[t][(i+1)%3]).
struct MeshTopology {
  //! For each corner: the corner of the neighbouring triangle that runs along the same edge in the
  //! opposite direction; -1 on a boundary edge, -2 on a non-manifold edge (more than two faces or
  //! two faces with the same direction).
  std::vector<int> opposite;
  //! Vertex -> incident corners, CSR: corners of vertex v are vertex_corners[vertex_offsets[v] ..
  //! vertex_offsets[v+1]).
  std::vector<int> vertex_offsets;
  std::vector<int> vertex_corners;
  //! Connected component of each triangle (through manifold edges), 0-based, ordered by smallest
  //! triangle index.
  std::vector<int> triangle_component;
  int n_components = 0;

  //! The triangle across corner c's edge, or -1.
  int neighbour(int c) const { return opposite[c] >= 0 ? opposite[c] / 3 : -1; }
};

//! Builds the adjacency. \pre every index in mesh.triangles is in [0, n_vertices).
MeshTopology build_topology(const TriangleMesh& mesh);

//! Topological summary of a triangle mesh (vertices counted if used by a face).
struct TopologySummary {
  int vertices = 0;           //!< vertices used by at least one triangle
  long long edges = 0;        //!< undirected edges
  int faces = 0;              //!< triangles
  int components = 0;         //!< connected components
  int boundary_loops = 0;     //!< closed loops of boundary edges
  int boundary_edges = 0;     //!< edges with one incident face
  int non_manifold_edges = 0; //!< edges with more than two faces or inconsistent orientation
  int non_manifold_vertices = 0; //!< vertices whose incident faces form more than one fan
  int genus = 0;              //!< sum over components
  std::vector<int> genus_per_component; //!< g = (2 - b - chi) / 2 per component
};

//! Counts elements, components, boundary loops and genus (as an orientable 2-manifold).
TopologySummary summarize_topology(const TriangleMesh& mesh, const MeshTopology& topology);

} // namespace quadparam
