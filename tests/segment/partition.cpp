// connected_pieces: labels split into edge-connected pieces, never across blocked edges (§3.1, §5).
#include "quadparam/segment/partition.h"
#include "test_common.h"

#include <catch2/catch.hpp>

using namespace quadparam;

TEST_CASE("connected pieces split labels and respect blocked edges", "[segment]") {
  const TriangleMesh grid = qptest::make_grid(4, 4);
  const MeshTopology topo = build_topology(grid);
  // left and right columns share label 0, the middle label 1: three pieces
  std::vector<int> labels(grid.triangles.size());
  for (std::size_t t = 0; t < labels.size(); ++t) {
    const int column = static_cast<int>((t / 2) % 4);
    labels[t] = (column == 0 || column == 3) ? 0 : 1;
  }
  const Partition p = connected_pieces(topo, labels);
  CHECK(p.n_regions == 3);
  CHECK(p.triangle_region[0] == 0);
  const auto sizes = region_sizes(p);
  CHECK(sizes[0] + sizes[1] + sizes[2] == 32);
  // blocking every edge isolates every triangle
  std::vector<std::uint8_t> blocked(topo.opposite.size(), 1);
  const Partition q = connected_pieces(topo, std::vector<int>(grid.triangles.size(), 0), blocked);
  CHECK(q.n_regions == 32);
  CHECK_THROWS_AS(connected_pieces(topo, std::vector<int>(3, 0)), std::invalid_argument);
}
