// Normal smoothing and Alg. 1 on normals (§3.1).
#include "quadparam/segment/normal_clustering.h"
#include "test_common.h"

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <set>

using namespace quadparam;

TEST_CASE("normal clustering of a cube gives its six faces", "[segment]") {
  const TriangleMesh cube = qptest::make_cube_grid(4);
  const MeshTopology topo = build_topology(cube);
  const NormalClustering nc = cluster_normals(cube, topo);
  REQUIRE(nc.partition.n_regions == 6);
  for (int size : region_sizes(nc.partition)) CHECK(size == 32);
  // every region is flat: all its faces share one exact normal
  const auto n = face_normals(cube);
  for (std::size_t t = 0; t < cube.triangles.size(); ++t)
    for (std::size_t u = 0; u < cube.triangles.size(); ++u)
      if (nc.partition.triangle_region[t] == nc.partition.triangle_region[u]) CHECK(n[t].dot(n[u]) > 0.999);
  // feature-preserving smoothing keeps the cube's normals exact
  for (std::size_t t = 0; t < cube.triangles.size(); ++t) CHECK(nc.normals[t].dot(n[t]) > 0.999);
  CHECK(nc.iterations >= 1);
  CHECK(nc.iterations <= 50);
}

TEST_CASE("open cylinder splits into eight wedges", "[segment]") {
  const TriangleMesh cyl = qptest::make_open_cylinder(32, 8);
  const NormalClustering nc = cluster_normals(cyl, build_topology(cyl));
  CHECK(nc.partition.n_regions == 8);
  std::set<int> clusters(nc.cluster.begin(), nc.cluster.end());
  CHECK(clusters.size() == 8);
}

TEST_CASE("smoothing averages noise but not sharp edges", "[segment]") {
  TriangleMesh sphere = qptest::make_icosphere(3);
  const MeshTopology topo = build_topology(sphere);
  const auto raw = face_normals(sphere);
  const auto smooth = smooth_normals(sphere, topo, 10, {}, 60);
  double moved = 0;
  for (std::size_t t = 0; t < raw.size(); ++t) moved = std::max(moved, 1 - raw[t].dot(smooth[t]));
  CHECK(moved > 1e-6); // curved surface: normals are averaged
  for (const auto& n : smooth) CHECK(n.norm() == Approx(1.0));
}

TEST_CASE("normal clustering is identical at 1 and 2 threads", "[segment]") {
  const TriangleMesh torus = qptest::make_torus(48, 24);
  const MeshTopology topo = build_topology(torus);
  NormalClustering a, b;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    a = cluster_normals(torus, topo);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    b = cluster_normals(torus, topo);
  }
  CHECK(a.partition.triangle_region == b.partition.triangle_region);
  CHECK(a.normals == b.normals);
}
