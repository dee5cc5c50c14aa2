// Spatial clustering, Alg. 1 on barycentres (§3.2).
#include "quadparam/segment/spatial_clustering.h"
#include "test_common.h"

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

using namespace quadparam;

TEST_CASE("spatial clustering of a flat grid from four generators", "[segment]") {
  const TriangleMesh grid = qptest::make_grid(16, 16);
  const MeshTopology topo = build_topology(grid);
  const std::vector<Vec3> gens{{0.2, 0.2, 0}, {0.8, 0.2, 0}, {0.2, 0.8, 0}, {0.8, 0.8, 0}};
  const SpatialClustering sc = cluster_spatial(grid, topo, gens);
  REQUIRE(sc.partition.n_regions == 4);
  for (int s : region_sizes(sc.partition)) CHECK(s == 128);
  for (const Vec3& c : sc.centers) {
    CHECK(std::abs(c.x() - 0.5) == Approx(0.25).margin(0.02));
    CHECK(std::abs(c.y() - 0.5) == Approx(0.25).margin(0.02));
  }
}

TEST_CASE("spatial clustering with many generators matches a brute-force nearest search", "[segment]") {
  const TriangleMesh sphere = qptest::make_icosphere(4);
  const std::vector<Vec3> bary = barycenters(sphere);
  std::vector<Vec3> gens;
  for (std::size_t t = 0; t < bary.size(); t += 37) gens.push_back(bary[t]);
  std::vector<int> all(bary.size());
  for (std::size_t t = 0; t < all.size(); ++t) all[t] = static_cast<int>(t);
  SpatialClusteringOptions opt;
  opt.max_iterations = 1; // one assignment pass: labels = nearest initial generator
  const std::vector<int> lab = cluster_spatial_of(bary, all, gens, opt);
  for (std::size_t t = 0; t < bary.size(); ++t) {
    int best = 0;
    for (std::size_t g = 1; g < gens.size(); ++g)
      if ((gens[g] - bary[t]).squaredNorm() < (gens[best] - bary[t]).squaredNorm()) best = static_cast<int>(g);
    CHECK(lab[t] == best);
  }
  std::vector<int> one, two;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    one = cluster_spatial_of(bary, all, gens);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    two = cluster_spatial_of(bary, all, gens);
  }
  CHECK(one == two);
}
