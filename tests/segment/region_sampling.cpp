// Alg. 2 region sampling (§3.2, §6).
#include "quadparam/segment/normal_clustering.h"
#include "quadparam/segment/region_sampling.h"
#include "test_common.h"

#include <catch2/catch.hpp>

using namespace quadparam;

TEST_CASE("region sampling places generators inside their regions", "[segment]") {
  const TriangleMesh cube = qptest::make_cube_grid(8);
  const MeshTopology topo = build_topology(cube);
  const NormalClustering nc = cluster_normals(cube, topo);
  const RegionSampling rs = sample_regions(cube, topo, nc.partition);
  REQUIRE(rs.retained.size() == 6);
  int total = 0;
  for (int n : rs.retained) {
    CHECK(n >= 1);
    CHECK(n <= 128 / 4); // N0 <= N = F_R / 4
    total += n;
  }
  CHECK(static_cast<int>(rs.generators.size()) == total);
  for (std::size_t g = 0; g < rs.generators.size(); ++g) {
    CHECK(nc.partition.triangle_region[rs.generator_face[g]] == rs.generator_region[g]);
    // not on a boundary face of the region: strictly inside the cube face
    const Vec3& p = rs.generators[g];
    int on_side = 0;
    for (int k = 0; k < 3; ++k) on_side += std::abs(std::abs(p[k]) - 0.5) < 1e-9 ? 1 : 0;
    CHECK(on_side == 1);
  }
  // the first sample of every region is its most interior one: near the face centre
  for (int r = 0; r < 6; ++r)
    for (std::size_t g = 0; g < rs.generators.size(); ++g)
      if (rs.generator_region[g] == r) {
        const Vec3& p = rs.generators[g];
        double off = 0;
        for (int k = 0; k < 3; ++k)
          if (std::abs(std::abs(p[k]) - 0.5) > 1e-9) off = std::max(off, std::abs(p[k]));
        CHECK(off < 0.2);
        break;
      }
}

TEST_CASE("region sampling is deterministic and steerable", "[segment]") {
  const TriangleMesh cube = qptest::make_cube_grid(8);
  const MeshTopology topo = build_topology(cube);
  const NormalClustering nc = cluster_normals(cube, topo);
  RegionSamplingOptions opt;
  opt.seed = 7;
  const RegionSampling a = sample_regions(cube, topo, nc.partition, opt);
  const RegionSampling b = sample_regions(cube, topo, nc.partition, opt);
  CHECK(a.generators == b.generators);
  opt.target_generators = 60;
  const RegionSampling c = sample_regions(cube, topo, nc.partition, opt);
  CHECK(c.generators.size() == 60);
  for (int n : c.retained) CHECK(n == 10);
}
