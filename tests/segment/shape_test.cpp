// Shape test R1-R3 (§6).
#include "quadparam/segment/normal_clustering.h"
#include "quadparam/segment/shape_test.h"
#include "test_common.h"

#include <catch2/catch.hpp>

using namespace quadparam;

TEST_CASE("the cube passes the shape test after normal clustering", "[segment]") {
  const TriangleMesh cube = qptest::make_cube_grid(4);
  const MeshTopology topo = build_topology(cube);
  const NormalClustering nc = cluster_normals(cube, topo);
  const ShapeTest st = test_shapes(cube, topo, nc.partition, nc.normals);
  REQUIRE(st.regions.size() == 6);
  CHECK(st.all_passed());
  for (const RegionShape& r : st.regions) {
    CHECK(r.disk);
    CHECK(r.corners == 4);
    CHECK(r.convex);
    CHECK(r.boundary_close);
    CHECK(r.height_field);
    CHECK(r.max_normal_angle_deg < 1e-6);
  }
}

TEST_CASE("R3's flatness: the plane through a region's box centre moves onto the region", "[segment]") {
  // A cone of 256 sides, normal clustering: eight wedges round the apex and the base. A wedge
  // along a diagonal cube direction has its bounding-box centre off the surface (about 0.14 in
  // front of it, 5 % of the diagonal is 0.17, the farthest vertex was 0.2 away).
  const TriangleMesh cone = qptest::make_cone(256);
  const MeshTopology topo = build_topology(cone);
  const NormalClustering nc = cluster_normals(cone, topo);
  REQUIRE(nc.partition.n_regions == 9);
  const ShapeTest st = test_shapes(cone, topo, nc.partition, nc.normals);
  for (const RegionShape& r : st.regions) CHECK(r.height_field);
  CHECK(st.all_passed());
  // still strict: at 1 % of the diagonal the curved wedges (sagitta of a 45-degree arc about
  // 0.076) fail, the flat base passes
  ShapeTestOptions strict;
  strict.flatness = 0.01;
  const ShapeTest st1 = test_shapes(cone, topo, nc.partition, nc.normals, {}, strict);
  int flat = 0;
  for (const RegionShape& r : st1.regions) flat += r.height_field ? 1 : 0;
  CHECK(flat == 1);
}

TEST_CASE("R1 fails on a torus as one region, R3 on a sphere as one region", "[segment]") {
  const TriangleMesh torus = qptest::make_torus(24, 12);
  const MeshTopology tt = build_topology(torus);
  Partition one{std::vector<int>(torus.triangles.size(), 0), 1};
  const ShapeTest st = test_shapes(torus, tt, one, face_normals(torus));
  CHECK_FALSE(st.regions[0].disk);
  CHECK_FALSE(st.regions[0].passes());

  const TriangleMesh sphere = qptest::make_icosphere(3);
  const MeshTopology ts = build_topology(sphere);
  // upper cap (z > 0.8) as region 0: a disk, no corners (only two regions meet) -> R2 fails;
  // the rest (a big cap) fails R3
  std::vector<int> labels(sphere.triangles.size());
  for (std::size_t t = 0; t < labels.size(); ++t) {
    const auto& tri = sphere.triangles[t];
    const double z = (sphere.positions[tri[0]] + sphere.positions[tri[1]] + sphere.positions[tri[2]]).z() / 3;
    labels[t] = z > 0.8 ? 0 : 1;
  }
  const Partition caps = connected_pieces(ts, labels);
  REQUIRE(caps.n_regions == 2);
  const ShapeTest sc = test_shapes(sphere, ts, caps, face_normals(sphere));
  int cap = -1;
  for (std::size_t t = 0; t < labels.size() && cap < 0; ++t)
    if (labels[t] == 0) cap = caps.triangle_region[t];
  const int rest = 1 - cap;
  CHECK(sc.regions[cap].disk);
  CHECK(sc.regions[cap].corners == 0);
  CHECK_FALSE(sc.regions[cap].convex);
  CHECK(sc.regions[cap].height_field);
  CHECK_FALSE(sc.regions[rest].height_field);
  CHECK(sc.passed == 0);
}

TEST_CASE("R2 rejects a region whose boundary strays from its coarse polygon", "[segment]") {
  // flat grid: region 0 = an L-shaped set (non-convex corner polygon), region 1 the rest
  const TriangleMesh grid = qptest::make_grid(8, 8);
  const MeshTopology topo = build_topology(grid);
  std::vector<int> labels(grid.triangles.size(), 1);
  for (std::size_t t = 0; t < labels.size(); ++t) {
    const int i = static_cast<int>((t / 2) % 8), j = static_cast<int>((t / 2) / 8);
    if ((i < 6 && j < 2) || (i < 2 && j < 6)) labels[t] = 0;
  }
  const Partition p = connected_pieces(topo, labels);
  REQUIRE(p.n_regions == 2);
  const ShapeTest st = test_shapes(grid, topo, p, face_normals(grid));
  CHECK(st.regions[0].disk);
  CHECK(st.regions[0].height_field);
  CHECK_FALSE(st.regions[0].passes());
}
