#pragma once
// The finest level placed as a fit, not an interpolation (§4.2 step 7, refined). After the final
// projection every vertex of the finest level lies on the input, so its flat faces cut chords under
// the convex parts of the surface and bridge the concave ones: the level loses volume and its
// distance to the input has a sign. Each free vertex is moved along its normal by minus the mean
// signed distance to the input over the area its hat function covers, a Jacobi step of the
// least-squares fit of the piecewise-flat level to the input. Private, internal.
#include "quadparam/mesh/poly_mesh.h"
#include "quadparam/mesh/surface_query.h"

#include "hierarchy/poly_adjacency.h"
#include "internal/flip_rule.h"

#include <functional>
#include <vector>

namespace quadparam::hierarchy_detail {

//! What balance_offsets() found.
struct OffsetBalance {
  std::vector<int> vertices;   //!< the vertices moved, increasing
  std::vector<Vec3> positions; //!< their new places
  double max_offset = 0;       //!< largest step a vertex made, in units of its mean edge length
  long long samples = 0;       //!< surface samples measured over all passes
  long long samples_skipped = 0; //!< of them: no input point near, or one facing the other way
  int undone = 0;               //!< vertices put back: a face of theirs would fold
};

//! Offsets of m's movable vertices along their normals (`passes` Jacobi steps): per face, the
//! signed distances to the input (closest point within the face's mean edge length, on an input
//! triangle whose normal input_face_normals[t] agrees with the vertex's) at its corners, edge
//! midpoints and centre are integrated with Simpson's weights (1 : 4 : 16 of the bilinear patch)
//! against each corner's hat function; a vertex moves by minus their weighted mean, at most
//! max_step times its mean edge length per pass. Samples that find no such point are left out
//! (a thin part's other side, a fold). The moves never add a fold: where a face would then have
//! more fan triangles against the input (judge, along its better diagonal) than against_before[f]
//! (best_fan_against() of m; empty: measured here), its vertices are put back, until none does.
//! m is not changed. Deterministic at any thread count.
OffsetBalance balance_offsets(const SurfaceQuery& surface, const std::vector<Vec3>& input_face_normals,
                              const internal::FlipJudge& judge, const PolyMesh& m, const PolyAdjacency& adj,
                              const std::function<bool(int)>& movable, int passes, double max_step,
                              const std::vector<int>& against_before = {});

} // namespace quadparam::hierarchy_detail
