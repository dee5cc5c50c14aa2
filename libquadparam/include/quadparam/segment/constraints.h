#pragma once
//! \file constraints.h
//! \brief Constraint curves along input edges (§5): input boundaries always, optionally edges whose
//! dihedral angle exceeds a threshold and explicit feature edges. Regions are clipped to them.

#include "quadparam/mesh/topology.h"

#include <array>
#include <cstdint>
#include <vector>

namespace quadparam {

//! Options of find_constraints().
struct ConstraintOptions {
  //! Edges whose faces' normals differ by more than this angle (degrees) are constraints. 0 = off.
  double feature_angle_deg = 0;
  //! Of the edges found by feature_angle_deg, a connected set (edges joined at shared vertices) of
  //! fewer than this many edges that touches no input boundary is dropped: a lone crease of one to
  //! three edges, where a few long thin triangles meet at an angle, is no feature line. At 40
  //! degrees springer_chess has 50 of them (65 sets in all); M_B's region borders had to run
  //! through each, doubling back at their free ends. 0 or 1 = keep every edge. Explicit
  //! feature_edges are always kept.
  int min_feature_edges = 4;
  //! Explicit constraint edges as pairs of mesh vertex indices (of the TriangleMesh, after welding).
  std::vector<std::array<int, 2>> feature_edges;
};

//! Which input edges are constraints. Boundary edges are always constraints.
struct Constraints {
  //! One flag per corner (3 t + i, the edge from triangles[t][i] to triangles[t][(i+1)%3]); both
  //! corners of an interior constraint edge are flagged.
  std::vector<std::uint8_t> corner_constrained;
  int boundary_edges = 0;  //!< input boundary edges
  int dihedral_edges = 0;  //!< interior edges above feature_angle_deg
  int explicit_edges = 0;  //!< interior edges from feature_edges (not already counted)
  int dropped_short_edges = 0; //!< dihedral edges dropped as short lone creases (min_feature_edges)
  //! Number of constrained interior edges (dihedral + explicit).
  int interior_edges() const { return dihedral_edges + explicit_edges; }
};

//! Tags the constraint edges of a mesh (§5).
//! \param mesh the input mesh
//! \param topology its adjacency (build_topology(mesh))
//! \param options feature angle and explicit edges
//! \throw InputError if an explicit feature edge is out of range or not an edge of the mesh
Constraints find_constraints(const TriangleMesh& mesh, const MeshTopology& topology,
                             const ConstraintOptions& options = {});

} // namespace quadparam
