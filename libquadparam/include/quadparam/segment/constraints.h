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

//! Options of detect_machined_edges(): how a machined part (CAD output, a polyhedral model) is told
//! from a scan. A machined part is made of faces that are flat or smoothly curved up to edges where
//! they meet at an angle, so many of its edges are exactly flat (its faces are planes cut into
//! triangles) and its bent edges form long lines; a scan's triangles all bend a little, and its
//! bent edges are scattered noise or short creases.
struct MachinedEdgeOptions {
  double sharp_angle_deg = 40;  //!< an edge bent by at least this is sharp (and the feature angle used)
  double flat_angle_deg = 0.5;  //!< an edge bent by at most this is flat
  //! Machined: at least this share of the interior edges is flat ...
  double min_flat_share = 0.15;
  //! ... and the sharp edges on feature lines (sets of at least ConstraintOptions::min_feature_edges
  //! edges) are at least this many bounding-box diagonals long in all. Measured on the corpus of
  //! ../shared/data: every CAD part and assembly has a flat share of 0.18-0.87 and feature lines of
  //! 3.9-139 diagonals; the scans have flat shares of 0.02-0.17 (flat shares above that only where
  //! there is no sharp edge at all: a tube, a half tunnel) or feature lines of at most 0.51 diagonals
  //! where their flat share passes 0.15.
  double min_sharp_length = 1.0;
  int min_feature_edges = 4; //!< see ConstraintOptions::min_feature_edges
};

//! What detect_machined_edges() found.
struct MachinedEdges {
  bool machined = false;
  double flat_share = 0;        //!< of the interior edges
  double sharp_share = 0;       //!< of the interior edges (before the short sets are dropped)
  double sharp_length = 0;      //!< sharp edges on feature lines, in bounding-box diagonals
  int sharp_edges = 0;          //!< edges on feature lines
  //! The feature angle for a machined part (MachinedEdgeOptions::sharp_angle_deg), else 0.
  double feature_angle_deg = 0;
};

//! Tells a machined part from a scan by its dihedral angles (§5's automatic detection of sharp
//! features, with a rule for when to apply it). O(edges).
MachinedEdges detect_machined_edges(const TriangleMesh& mesh, const MeshTopology& topology,
                                    const MachinedEdgeOptions& options = {});

//! Tags the constraint edges of a mesh (§5).
//! \param mesh the input mesh
//! \param topology its adjacency (build_topology(mesh))
//! \param options feature angle and explicit edges
//! \throw InputError if an explicit feature edge is out of range or not an edge of the mesh
Constraints find_constraints(const TriangleMesh& mesh, const MeshTopology& topology,
                             const ConstraintOptions& options = {});

} // namespace quadparam
