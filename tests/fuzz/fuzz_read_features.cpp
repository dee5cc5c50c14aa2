// libFuzzer target: the feature-edge reader (read_feature_edges, `--features FILE`, §5) against a
// fixed small mesh whose file-vertex map has merged (two file vertices -> one) and dropped (-1)
// entries. Bad bytes must end in InputError; every returned edge must be a sorted, unique pair of
// distinct in-range vertices joined by a mesh edge.
#include "fuzz_common.h"

#include "quadparam/mesh/read_features.h"

#include <algorithm>
#include <set>

namespace {

// A 4 x 4 grid of quads (25 vertices, 32 triangles); 27 file vertices: file vertex 25 was welded
// onto vertex 3, file vertex 26 was dropped.
const quadparam::TriangleMesh& fixture() {
  static const quadparam::TriangleMesh mesh = [] {
    quadparam::TriangleMesh m;
    for (int j = 0; j <= 4; ++j)
      for (int i = 0; i <= 4; ++i) m.positions.emplace_back(i, j, 0);
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        const int a = j * 5 + i, b = a + 1, c = a + 6, d = a + 5;
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      }
    for (int v = 0; v < 25; ++v) m.file_vertex_to_vertex.push_back(v);
    m.file_vertex_to_vertex.push_back(3);
    m.file_vertex_to_vertex.push_back(-1);
    return m;
  }();
  return mesh;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const quadparam::TriangleMesh& mesh = fixture();
  const std::string path = qpfuzz::write_input(data, size, "features.txt");
  try {
    const quadparam::FeatureEdges fe = quadparam::read_feature_edges(path, mesh);
    std::set<std::pair<int, int>> mesh_edges;
    for (const auto& t : mesh.triangles)
      for (int i = 0; i < 3; ++i)
        mesh_edges.insert({std::min(t[i], t[(i + 1) % 3]), std::max(t[i], t[(i + 1) % 3])});
    for (std::size_t i = 0; i < fe.edges.size(); ++i) {
      const auto& e = fe.edges[i];
      if (!(e[0] < e[1])) qpfuzz::finding("feature edges", "pair not sorted / degenerate");
      if (!mesh_edges.count({e[0], e[1]})) qpfuzz::finding("feature edges", "pair is not a mesh edge");
      if (i > 0 && !(fe.edges[i - 1] < e)) qpfuzz::finding("feature edges", "edges not sorted unique");
    }
    if (fe.dropped < 0) qpfuzz::finding("feature edges", "negative dropped count");
  } catch (const quadparam::InputError&) {
  } catch (const std::exception& e) {
    qpfuzz::finding("exception other than InputError", e.what());
  }
  return 0;
}
