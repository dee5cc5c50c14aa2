#pragma once
// Topology checks of hierarchy levels shared by the hierarchy tests (Catch2 CHECKs; header-only, so
// that the benchmark linking the test domains needs no Catch2).
#include "quadparam/hierarchy/hierarchy.h"
#include "quadparam/mesh/topology.h"
#include "quadparam/metrics/surface_distance.h"

#include <catch2/catch.hpp>

namespace qptest {

//! The topology of a polygon mesh as its readers see it: fan-triangulated face by face.
inline quadparam::TopologySummary summary_of(const quadparam::PolyMesh& m) {
  const quadparam::TriangleMesh t = quadparam::triangulate(m);
  return quadparam::summarize_topology(t, quadparam::build_topology(t));
}

//! Every level of h is manifold with the input's genus and boundary loops.
inline void check_levels_keep_topology(const quadparam::Hierarchy& h, const quadparam::TopologySummary& input) {
  for (const quadparam::PolyMesh& level : h.levels) {
    const quadparam::TopologySummary s = summary_of(level);
    CHECK(s.non_manifold_edges == 0);
    CHECK(s.non_manifold_vertices == 0);
    CHECK(s.genus == input.genus);
    CHECK(s.boundary_loops == input.boundary_loops);
  }
}

} // namespace qptest
