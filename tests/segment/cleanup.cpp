// Cluster cleanup (§3.3): everything ends as disks.
#include "quadparam/segment/cleanup.h"
#include "quadparam/segment/normal_clustering.h"
#include "test_common.h"

#include <catch2/catch.hpp>

using namespace quadparam;

namespace {
// The six sides of a cube grid as regions (by the axis of each triangle's normal).
Partition cube_sides(const MeshTopology& topo, const std::vector<Vec3>& normals) {
  std::vector<int> labels(normals.size());
  for (std::size_t t = 0; t < labels.size(); ++t) {
    int axis = 0;
    normals[t].cwiseAbs().maxCoeff(&axis);
    labels[t] = 2 * axis + (normals[t][axis] > 0 ? 1 : 0);
  }
  return connected_pieces(topo, labels);
}
} // namespace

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

TEST_CASE("small regions that fold round a tip are still split, other small ones are accepted", "[segment]") {
  // A cap of an icosphere reaching well below the equator: its normals spread beyond 90 degrees of
  // their mean, so a coarse face over it can face against the surface. It is smaller than twice
  // min_region_faces (normally "too small to split"); the bottom cap is small and flat enough.
  const TriangleMesh sphere = qptest::make_icosphere(2);
  const MeshTopology topo = build_topology(sphere);
  const auto normals = face_normals(sphere);
  std::vector<int> labels(sphere.triangles.size(), 1);
  int cap = 0;
  for (std::size_t t = 0; t < sphere.triangles.size(); ++t) {
    const auto& tr = sphere.triangles[t];
    const double z = (sphere.positions[tr[0]] + sphere.positions[tr[1]] + sphere.positions[tr[2]]).z() / 3.0;
    if (z > -0.5) {
      labels[t] = 0;
      ++cap;
    }
  }
  const Partition start = connected_pieces(topo, labels);
  REQUIRE(start.n_regions == 2);
  CleanupOptions opt;
  opt.min_region_faces = 200; // both regions are below 2 x 200 faces
  REQUIRE(cap < 2 * opt.min_region_faces);
  auto widest = [&](const Partition& p) {
    double worst = 0;
    for (const RegionShape& r : test_shapes(sphere, topo, p, normals).regions) worst = std::max(worst, r.max_normal_angle_deg);
    return worst;
  };
  REQUIRE(widest(start) > 90);
  opt.fold_angle_deg = 0; // off: both regions are accepted as they are
  const CleanupResult kept = cleanup_regions(sphere, topo, start, normals, {}, opt);
  CHECK(kept.partition.n_regions == 2);
  CHECK(widest(kept.partition) > 90);
  opt.fold_angle_deg = 90;
  const CleanupResult split = cleanup_regions(sphere, topo, start, normals, {}, opt);
  CHECK(split.partition.n_regions > 2);
  CHECK(widest(split.partition) <= 90);
  const ShapeTest st = test_shapes(sphere, topo, split.partition, normals);
  for (const RegionShape& r : st.regions) CHECK(r.disk);
}

TEST_CASE("neighbours whose union passes the shape test merge back", "[segment]") {
  // a cube with every side cut in two halves: the halves of one side merge (a flat square passes
  // R1-R3), halves of different sides do not (their normals are 90 degrees apart)
  const TriangleMesh cube = qptest::make_cube_grid(4);
  const MeshTopology topo = build_topology(cube);
  const auto normals = face_normals(cube);
  std::vector<int> labels(cube.triangles.size());
  for (std::size_t t = 0; t < labels.size(); ++t) {
    const auto& tri = cube.triangles[t];
    const Vec3 c = (cube.positions[tri[0]] + cube.positions[tri[1]] + cube.positions[tri[2]]) / 3.0;
    int axis = 0;
    normals[t].cwiseAbs().maxCoeff(&axis);
    const int side = 2 * axis + (normals[t][axis] > 0 ? 1 : 0);
    const double along = c[(axis + 1) % 3]; // a coordinate in the side's plane
    labels[t] = 2 * side + (along > 0 ? 1 : 0);
  }
  const Partition halves = connected_pieces(topo, labels);
  REQUIRE(halves.n_regions == 12);
  Partition all = halves;
  CHECK(merge_passing_regions(cube, topo, all, normals, {}, {}) == 6);
  CHECK(all.n_regions == 6);
  for (std::size_t t = 0; t < labels.size(); ++t) // one region per side
    for (std::size_t u = 0; u < labels.size(); ++u)
      if (all.triangle_region[t] == all.triangle_region[u]) CHECK(normals[t].dot(normals[u]) > 0.99);
  Partition some = halves;
  CHECK(merge_passing_regions(cube, topo, some, normals, {}, {}, 9) == 3);
  CHECK(some.n_regions == 9);
  // a union with more corners than allowed stays apart (each side has 4)
  Partition none = halves;
  CHECK(merge_passing_regions(cube, topo, none, normals, {}, {}, 0, 16, 3) == 0);
  CHECK(none.n_regions == 12);
  // nor does one larger than max_area (a side of the unit cube has area 1)
  Partition capped = halves;
  CHECK(merge_passing_regions(cube, topo, capped, normals, {}, {}, 0, 16, 0, 0.9) == 0);
  CHECK(capped.n_regions == 12);
  Partition roomy = halves;
  CHECK(merge_passing_regions(cube, topo, roomy, normals, {}, {}, 0, 16, 0, 1.1) == 6);
}

TEST_CASE("regions that pass but cover too much area are split, and merges keep under the limit", "[segment]") {
  // the unit cube's six sides as regions pass R1-R3 whatever their size; with a target of 6
  // regions and max_area_factor 0.5, no region may cover more than half a side
  const TriangleMesh cube = qptest::make_cube_grid(8);
  const MeshTopology topo = build_topology(cube);
  const auto normals = face_normals(cube);
  const Partition sides = cube_sides(topo, normals);
  REQUIRE(sides.n_regions == 6);
  CleanupOptions off;
  off.target_regions = 6;
  off.max_area_factor = 0;
  CHECK(cleanup_regions(cube, topo, sides, normals, {}, off).partition.n_regions == 6);
  CleanupOptions on = off;
  on.max_area_factor = 0.5;
  const CleanupResult cr = cleanup_regions(cube, topo, sides, normals, {}, on);
  CHECK(cr.area_splits >= 6);
  CHECK(cr.partition.n_regions >= 12);
  const std::vector<double> area = face_areas(cube);
  std::vector<double> region_area(cr.partition.n_regions, 0.0);
  for (std::size_t t = 0; t < area.size(); ++t) region_area[cr.partition.triangle_region[t]] += area[t];
  for (double a : region_area) CHECK(a <= 0.5 + 1e-12);
  const ShapeTest st = test_shapes(cube, topo, cr.partition, normals);
  for (const RegionShape& r : st.regions) CHECK(r.disk);
}

TEST_CASE("area limits split the regions they cover, and merges keep under them", "[segment]") {
  // the unit cube's sides as regions; triangles of one side get an area limit of 0.3 (a side is 1)
  const TriangleMesh cube = qptest::make_cube_grid(8);
  const MeshTopology topo = build_topology(cube);
  const auto normals = face_normals(cube);
  const Partition sides = cube_sides(topo, normals);
  REQUIRE(sides.n_regions == 6);
  const int limited_side = sides.triangle_region[0];
  CleanupOptions opt;
  opt.max_area_factor = 0;
  opt.area_limit.assign(cube.triangles.size(), 0.0);
  for (std::size_t t = 0; t < cube.triangles.size(); ++t)
    if (sides.triangle_region[t] == limited_side) opt.area_limit[t] = 0.3;
  const std::vector<double> area = face_areas(cube);
  for (bool merge : {false, true}) {
    opt.merge_passing = merge;
    const CleanupResult cr = cleanup_regions(cube, topo, sides, normals, {}, opt);
    std::vector<double> region_area(cr.partition.n_regions, 0.0);
    std::vector<std::uint8_t> on_limited(cr.partition.n_regions, 0);
    for (std::size_t t = 0; t < area.size(); ++t) {
      region_area[cr.partition.triangle_region[t]] += area[t];
      if (sides.triangle_region[t] == limited_side) on_limited[cr.partition.triangle_region[t]] = 1;
    }
    int limited_pieces = 0, whole_sides = 0;
    for (int r = 0; r < cr.partition.n_regions; ++r) {
      if (on_limited[r]) {
        ++limited_pieces;
        CHECK(region_area[r] <= 0.3 + 1e-12);
      } else if (std::abs(region_area[r] - 1.0) < 1e-9) {
        ++whole_sides;
      }
    }
    CHECK(limited_pieces >= 4);
    CHECK(whole_sides == 5); // the other sides are left as they were
    CHECK(cr.area_splits >= 2);
  }
  // without limits nothing is split
  opt.area_limit.clear();
  CHECK(cleanup_regions(cube, topo, sides, normals, {}, opt).partition.n_regions == 6);
}
