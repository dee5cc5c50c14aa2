// Cluster cleanup (§3.3): everything ends as disks.
#include "quadparam/segment/cleanup.h"
#include "quadparam/segment/normal_clustering.h"
#include "test_common.h"

#include <catch2/catch.hpp>

using namespace quadparam;

TEST_CASE("cleanup turns a torus-as-one-region into disks that pass R3", "[segment]") {
  const TriangleMesh torus = qptest::make_torus(48, 24);
  const MeshTopology topo = build_topology(torus);
  const auto normals = smooth_normals(torus, topo, 10);
  const CleanupResult cr = cleanup_regions(torus, topo, Partition{std::vector<int>(torus.triangles.size(), 0), 1},
                                           normals, {});
  REQUIRE(cr.partition.n_regions > 1);
  const ShapeTest st = test_shapes(torus, topo, cr.partition, normals);
  for (const RegionShape& r : st.regions) CHECK(r.disk);
  int height = 0;
  for (const RegionShape& r : st.regions) height += r.height_field ? 1 : 0;
  CHECK(height >= 0.9 * cr.partition.n_regions);
  CHECK(cr.normal_splits > 0);
  CHECK(cr.rounds >= 1);
}

TEST_CASE("tiny regions merge into a compatible neighbour", "[segment]") {
  const TriangleMesh grid = qptest::make_grid(8, 8);
  const MeshTopology topo = build_topology(grid);
  std::vector<int> labels(grid.triangles.size(), 0);
  labels[40] = 1; // one triangle in the middle
  Partition p = connected_pieces(topo, labels);
  REQUIRE(p.n_regions == 2);
  const int merges = merge_tiny_regions(topo, p, 4, face_normals(grid), 45);
  CHECK(merges == 1);
  CHECK(p.n_regions == 1);
}
