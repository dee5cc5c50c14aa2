#pragma once
//! \file hierarchy.h
//! \brief The Catmull-Clark multiresolution hierarchy M_H0 .. M_H(L-1) (§2.1, §4.2-§4.3).

#include "quadparam/mesh/poly_mesh.h"

#include <cstdint>
#include <vector>

namespace quadparam {

//! Control meshes and details. Level k+1 is the uniform Catmull-Clark refinement of level k
//! (OpenSubdiv face and vertex order) displaced by details[k+1].
struct Hierarchy {
  //! Control meshes after multiresolution analysis; levels[0] is M_H0's restricted control mesh.
  std::vector<PolyMesh> levels;
  //! details[k][v] for k >= 1: level k's vertex v minus the subdivided level k-1, in the local frame
  //! (tangent, bitangent, normal) of the subdivided level k-1 at v. details[0] is empty.
  std::vector<std::vector<Vec3>> details;
  //! face_base[k][f]: the face of levels[0] that contains face f of level k.
  std::vector<std::vector<int>> face_base;
  //! face_parent[k][f] for k >= 1: the face of level k-1 that face f of level k refines.
  std::vector<std::vector<int>> face_parent;

  //! finest_fan_start[f]: the corner the finest level's face f was turned to start at (0 or 1),
  //! counted in the face order of the subdivided level before it, so that the fan triangulation
  //! (v0, vi, vi+1) a reader of the written level splits it into faces the input (§6: the diagonal
  //! of each quad, diagonals.cpp). Empty: no face turned (levels[k] as subdivided).
  std::vector<std::uint8_t> finest_fan_start;

  int n_levels() const { return static_cast<int>(levels.size()); }
  const PolyMesh& finest() const { return levels.back(); }
};

} // namespace quadparam
