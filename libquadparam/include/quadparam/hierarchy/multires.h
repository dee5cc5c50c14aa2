#pragma once
//! \file multires.h
//! \brief Multiresolution analysis, synthesis and editing on a Catmull-Clark hierarchy (§4.3, §6
//! "Scanning/editing"). \cite boier-martin-2004
//!
//! Levels are related by P(k) = S(P(k-1)) + F(S(P(k-1))) d(k), where S is one Catmull-Clark step
//! (OpenSubdiv rules, constraint edges infinitely sharp) and F(Q) the orthonormal local frames
//! (tangent, bitangent, normal) of the mesh Q at its vertices: the normal is the normalized sum of
//! the vector areas of the incident faces, the tangent the direction to the vertex that follows v in
//! the lowest-numbered incident face, made orthogonal to the normal; bitangent = normal x tangent.

#include "quadparam/hierarchy/hierarchy.h"

#include <span>

namespace quadparam {

//! A plain subdivision hierarchy: levels[k+1] = S(levels[k]), zero details, face maps filled.
//! \pre n_levels >= 1, base has faces
//! \throw std::invalid_argument if n_levels < 1 or > 10
//! \throw ProcessingError if OpenSubdiv rejects the topology of base
Hierarchy subdivide_hierarchy(const PolyMesh& base, int n_levels);

//! Multiresolution analysis: given the positions of every level (levels[k] of subdivision
//! connectivity), restricts from the finest level down, levels[k-1] = argmin |S P - levels[k]|^2
//! (least squares, with a tiny pull towards the given levels[k-1] that only makes the system
//! definite), and stores details[k] = F^T (levels[k] - S(levels[k-1])). levels[L-1] is kept.
//! \pre h has subdivision connectivity (as from subdivide_hierarchy or build_hierarchy)
//! \throw std::invalid_argument if the level sizes do not match
void analyze(Hierarchy& h);

//! Synthesis: rebuilds levels[1 ..] from levels[0] and the details (exact inverse of analyze() up
//! to floating-point rounding). details[k] may be empty (read as zero).
//! \throw std::invalid_argument if a detail array has the wrong size
void synthesize(Hierarchy& h);

//! Which details filter_details() changes.
struct DetailFilter {
  int above_level = 0; //!< details[k] for k > above_level are changed (0: all details)
  double scale = 0.0;  //!< factor applied to them (0 drops them, seed Fig. 8d)
};

//! Scales (or drops) the details above a level, then re-synthesizes. Dropping all details gives the
//! plain Catmull-Clark subdivision of levels[0].
//! \pre filter.above_level >= 0
//! \throw std::invalid_argument if above_level < 0
void filter_details(Hierarchy& h, const DetailFilter& filter);

//! Moves control points of one level (seed Fig. 12) and re-synthesizes the finer levels, whose
//! details ride along in the local frames. For level > 0 the moved points' details are updated so
//! that synthesis from levels[0] keeps the edit; coarser levels are unchanged.
//! \param level     the level edited
//! \param vertices  vertex indices of that level
//! \param positions their new positions (same count)
//! \throw std::invalid_argument on a bad level, index or count mismatch
void move_control_points(Hierarchy& h, int level, std::span<const int> vertices,
                         std::span<const Vec3> positions);

} // namespace quadparam
