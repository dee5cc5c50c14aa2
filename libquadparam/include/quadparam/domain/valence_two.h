#pragma once
//! \file valence_two.h
//! \brief Removal of the interior vertices of M_H0 that lie in only two quads (after §4.1's
//! Catmull-Clark step). Such a vertex is a corner of M_B in two faces only: a corner the coarse
//! mesh inserted on a border between two regions (§3.4: a region with too few corners, two
//! regions sharing two borders, a border bent round a rounded corner). Its two quads then have a
//! straight or reflex corner there, a quad of zero area in the worst case, and the finest level
//! folds around it.

#include "quadparam/domain/base_mesh.h"

namespace quadparam {

//! Options of remove_valence_two_vertices().
struct ValenceTwoOptions {
  bool enabled = true; //!< false: M_H0 is left as it is
};

//! Merges the two quads (v, a, f1, b) and (v, b, f2, a) around every interior vertex v of valence
//! 2 that carries no constraint (no sharp edge or sharp vertex) into the quad (a, f1, b, f2), and
//! drops v, where the merged quad turns the two quads' way at every corner and has a lower shape
//! number than the worse of them; repeated while a and b become such vertices. The mesh stays an all-quad manifold with
//! the same topology; the merged quad keeps the first quad's M_B face, and the input triangles of
//! the second are mapped to it. Vertices and faces are renumbered in their order.
//! \return the vertices removed
int remove_valence_two_vertices(BaseMesh& base, const ValenceTwoOptions& options = {});

} // namespace quadparam
