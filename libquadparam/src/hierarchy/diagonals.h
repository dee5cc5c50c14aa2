#pragma once
// The diagonal of each quad of the finest level (§6, output): a quad written to a file is split by
// its readers into the fan triangles (v0, v1, v2), (v0, v2, v3); a non-convex or folded-over quad
// the fit leaves (a reflex corner after the final projection, §4.2) can have one diagonal along
// which both halves face the input and one along which a half turns over. Each face is started at
// the corner whose fan faces the input best. Private, internal.
#include "quadparam/mesh/poly_mesh.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"

#include "hierarchy/poly_adjacency.h"
#include "internal/flip_rule.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace quadparam::hierarchy_detail {

//! Per face of m: 1 where m's quad f split from corner 1 has fewer fan triangles against the
//! input (judge) than split from corner 0; 0 otherwise (ties,
//! polygons other than quads). Deterministic at any thread count.
std::vector<std::uint8_t> choose_fan_starts(const internal::FlipJudge& judge,
                                            const PolyMesh& m);

//! Fan triangles of face f (positions p) against the input (judge) along its better diagonal, a
//! sliver counting as against (as choose_fan_starts() judges them); min_area:
//! internal::degenerate_area() of the level.
int best_fan_against(const internal::FlipJudge& judge, const PolyMesh& m, const std::vector<Vec3>& p, int f,
                     double min_area);

//! What repair_fan_folds() found and did.
struct FoldRepair {
  std::vector<int> vertices;   //!< the vertices moved, increasing
  std::vector<Vec3> positions; //!< their new places (on the input)
  int folded_before = 0;       //!< faces with a triangle against the input whichever diagonal is chosen
  int folded_after = 0;        //!< the same with the moves
  //! per face: its fan triangles against the input along its better diagonal (best_fan_against())
  //! with the moves
  std::vector<int> against;
};

//! The last folds of the finest level as written (§4.2 untangling, judged as the flipped-face count
//! of §6 judges it): faces of m that have a fan triangle against the input along either diagonal
//! (judge; the untangling's own rule, at its vertices' input normals,
//! can pass a quad whose corners straddle a tip or a thin part). Their movable vertices move, one
//! after another, to the input point closest to their neighbours' centroid, or halfway there,
//! where that point's triangle is allowed (allows(v, triangle)) and the faces around them then have
//! fewer such triangles, and the vertex's old place (on the input) lies within max_gap of its mean
//! edge of the faces around it (a tip or a rim is not cut off); at most `passes` sweeps. Then, with
//! `patches`, the free vertices within two rings of each face still folded are relaxed together
//! (a few Jacobi steps to the input, kept when fewer triangles face against it, within max_gap).
//! m is not changed. Deterministic.
FoldRepair repair_fan_folds(const internal::FlipJudge& judge, const PolyMesh& m,
                            const PolyAdjacency& adj, const std::function<bool(int)>& movable,
                            const std::function<bool(int, int)>& allows, int passes, double max_gap,
                            bool patches = true);

//! Rotates each face f of m to start at corner start[f] (start empty: none).
void apply_fan_starts(PolyMesh& m, const std::vector<std::uint8_t>& start);

} // namespace quadparam::hierarchy_detail
