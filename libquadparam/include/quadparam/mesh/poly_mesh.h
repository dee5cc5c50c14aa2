#pragma once
//! \file poly_mesh.h
//! \brief A polygon mesh with subdivision tags: the coarse mesh M_B, the quad domain M_H0 and every
//! level of the Catmull-Clark hierarchy.

#include "quadparam/mesh/types.h"

#include <array>
#include <span>
#include <vector>

namespace quadparam {

//! Polygon mesh in compressed-row form, with the tags a Catmull-Clark surface needs (§5).
struct PolyMesh {
  std::vector<Vec3> positions;         //!< one per vertex, model units
  std::vector<int> face_offsets{0};    //!< face f's vertices are face_vertices[face_offsets[f] .. face_offsets[f+1])
  std::vector<int> face_vertices;      //!< counter-clockwise vertex indices of all faces
  //! Constraint edges (input boundaries, feature curves): infinitely sharp creases, vertex pairs.
  std::vector<std::array<int, 2>> sharp_edges;
  //! Constraint corners: infinitely sharp vertices (where constraint curves meet or turn).
  std::vector<int> sharp_vertices;

  int n_vertices() const { return static_cast<int>(positions.size()); }
  int n_faces() const { return static_cast<int>(face_offsets.size()) - 1; }
  int face_size(int f) const { return face_offsets[f + 1] - face_offsets[f]; }
  std::span<const int> face(int f) const {
    return {face_vertices.data() + face_offsets[f], static_cast<std::size_t>(face_size(f))};
  }
  //! Appends a face; returns its index.
  int add_face(std::span<const int> vertices) {
    face_vertices.insert(face_vertices.end(), vertices.begin(), vertices.end());
    face_offsets.push_back(static_cast<int>(face_vertices.size()));
    return n_faces() - 1;
  }
  int add_face(std::initializer_list<int> vertices) {
    return add_face(std::span<const int>(vertices.begin(), vertices.size()));
  }
  bool is_all_quads() const {
    for (int f = 0; f < n_faces(); ++f)
      if (face_size(f) != 4) return false;
    return true;
  }
};

} // namespace quadparam
