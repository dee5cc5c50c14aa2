// Corner adjacency, components, boundary loops and genus of a triangle mesh.
#include "quadparam/mesh/topology.h"

#include "internal/union_find.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <numeric>

namespace quadparam {

namespace {

struct DirectedEdge {
  std::uint64_t key; // (min vertex << 32) | max vertex
  int corner;
  bool operator<(const DirectedEdge& o) const {
    return key < o.key || (key == o.key && corner < o.corner);
  }
};

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}

using internal::find_root;

} // namespace

MeshTopology build_topology(const TriangleMesh& mesh) {
  const int n_tri = static_cast<int>(mesh.triangles.size());
  const int n_vert = static_cast<int>(mesh.positions.size());
  MeshTopology topo;
  topo.opposite.assign(3 * static_cast<std::size_t>(n_tri), -1);

  std::vector<DirectedEdge> edges(3 * static_cast<std::size_t>(n_tri));
  for (int t = 0; t < n_tri; ++t)
    for (int i = 0; i < 3; ++i) {
      const int a = mesh.triangles[t][i], b = mesh.triangles[t][(i + 1) % 3];
      assert(a >= 0 && a < n_vert && b >= 0 && b < n_vert);
      edges[3 * t + i] = {edge_key(a, b), 3 * t + i};
    }
  tbb::parallel_sort(edges.begin(), edges.end());

  auto corner_from = [&](int c) { return mesh.triangles[c / 3][c % 3]; };
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    if (j - i == 2) {
      const int c0 = edges[i].corner, c1 = edges[i + 1].corner;
      if (corner_from(c0) != corner_from(c1)) {
        topo.opposite[c0] = c1;
        topo.opposite[c1] = c0;
      } else {
        topo.opposite[c0] = topo.opposite[c1] = -2; // same direction: inconsistent orientation
      }
    } else if (j - i > 2) {
      for (std::size_t k = i; k < j; ++k) topo.opposite[edges[k].corner] = -2;
    }
    i = j;
  }

  topo.vertex_offsets.assign(static_cast<std::size_t>(n_vert) + 1, 0);
  for (const auto& tri : mesh.triangles)
    for (int v : tri) ++topo.vertex_offsets[v + 1];
  std::partial_sum(topo.vertex_offsets.begin(), topo.vertex_offsets.end(), topo.vertex_offsets.begin());
  topo.vertex_corners.resize(3 * static_cast<std::size_t>(n_tri));
  std::vector<int> fill(topo.vertex_offsets.begin(), topo.vertex_offsets.end() - 1);
  for (int t = 0; t < n_tri; ++t)
    for (int i = 0; i < 3; ++i) topo.vertex_corners[fill[mesh.triangles[t][i]]++] = 3 * t + i;

  // Components through manifold edges (union-find, then labels in order of smallest triangle).
  std::vector<int> parent(n_tri);
  std::iota(parent.begin(), parent.end(), 0);
  for (int c = 0; c < 3 * n_tri; ++c) {
    const int o = topo.opposite[c];
    if (o < 0) continue;
    internal::unite(parent, c / 3, o / 3);
  }
  topo.triangle_component.assign(n_tri, -1);
  std::vector<int> label(n_tri, -1);
  for (int t = 0; t < n_tri; ++t) {
    const int r = find_root(parent, t);
    if (label[r] < 0) label[r] = topo.n_components++;
    topo.triangle_component[t] = label[r];
  }
  return topo;
}

TopologySummary summarize_topology(const TriangleMesh& mesh, const MeshTopology& topo) {
  TopologySummary s;
  const int n_tri = static_cast<int>(mesh.triangles.size());
  const int n_vert = static_cast<int>(mesh.positions.size());
  s.faces = n_tri;
  s.components = topo.n_components;

  std::vector<long long> comp_v(topo.n_components, 0), comp_e2(topo.n_components, 0),
      comp_f(topo.n_components, 0), comp_b(topo.n_components, 0);
  for (int t = 0; t < n_tri; ++t) ++comp_f[topo.triangle_component[t]];

  // Edges: a manifold interior edge is seen from two corners, count it once from the smaller one.
  // Non-manifold edges are counted once per distinct vertex pair.
  std::vector<std::uint64_t> nm_keys;
  for (int c = 0; c < 3 * n_tri; ++c) {
    const int o = topo.opposite[c];
    const int comp = topo.triangle_component[c / 3];
    if (o == -1) {
      ++s.edges;
      ++s.boundary_edges;
      comp_e2[comp] += 2;
    } else if (o >= 0) {
      if (c < o) {
        ++s.edges;
        comp_e2[comp] += 2;
      }
    } else {
      nm_keys.push_back(edge_key(mesh.triangles[c / 3][c % 3], mesh.triangles[c / 3][(c + 1) % 3]));
      comp_e2[comp] += 1; // approximation for the Euler characteristic of non-manifold input
    }
  }
  std::sort(nm_keys.begin(), nm_keys.end());
  s.non_manifold_edges = static_cast<int>(std::unique(nm_keys.begin(), nm_keys.end()) - nm_keys.begin());
  s.edges += s.non_manifold_edges;

  // Vertices used, per component (a vertex shared by components counts in each), and fans.
  for (int v = 0; v < n_vert; ++v) {
    const int begin = topo.vertex_offsets[v], end = topo.vertex_offsets[v + 1];
    if (begin == end) continue;
    ++s.vertices;
    // Count fans: walk around v through opposite corners.
    int fans = 0;
    std::vector<int> comps;
    std::vector<char> seen(end - begin, 0);
    for (int k = begin; k < end; ++k) {
      const int cc = topo.triangle_component[topo.vertex_corners[k] / 3];
      if (std::find(comps.begin(), comps.end(), cc) == comps.end()) comps.push_back(cc);
    }
    for (int cc : comps) ++comp_v[cc];
    for (int k = begin; k < end; ++k) {
      if (seen[k - begin]) continue;
      ++fans;
      // flood within the vertex star through manifold edges touching v
      std::vector<int> stack{topo.vertex_corners[k]};
      seen[k - begin] = 1;
      while (!stack.empty()) {
        const int c = stack.back();
        stack.pop_back();
        const int t = c / 3, i = c % 3;
        // the two edges of t at v: corner c (v -> next) and corner prev (prev -> v)
        for (int e : {3 * t + i, 3 * t + (i + 2) % 3}) {
          const int o = topo.opposite[e];
          if (o < 0) continue;
          const int nt = o / 3;
          for (int m = begin; m < end; ++m)
            if (!seen[m - begin] && topo.vertex_corners[m] / 3 == nt) {
              seen[m - begin] = 1;
              stack.push_back(topo.vertex_corners[m]);
            }
        }
      }
    }
    if (fans > 1) ++s.non_manifold_vertices;
  }

  // Boundary loops: follow boundary corners; the next boundary edge starts at this edge's end.
  std::vector<char> visited(3 * static_cast<std::size_t>(n_tri), 0);
  auto next_boundary = [&](int c) -> int {
    // from the end vertex of corner c, rotate to find an outgoing boundary edge
    const int v = mesh.triangles[c / 3][(c % 3 + 1) % 3];
    for (int k = topo.vertex_offsets[v]; k < topo.vertex_offsets[v + 1]; ++k) {
      const int cand = topo.vertex_corners[k];
      if (topo.opposite[cand] == -1 && !visited[cand]) return cand;
    }
    return -1;
  };
  for (int c = 0; c < 3 * n_tri; ++c) {
    if (topo.opposite[c] != -1 || visited[c]) continue;
    ++s.boundary_loops;
    ++comp_b[topo.triangle_component[c / 3]];
    int cur = c;
    while (cur >= 0 && !visited[cur]) {
      visited[cur] = 1;
      cur = next_boundary(cur);
    }
  }

  s.genus_per_component.resize(topo.n_components);
  for (int k = 0; k < topo.n_components; ++k) {
    const long long chi = comp_v[k] - comp_e2[k] / 2 + comp_f[k];
    const long long g2 = 2 - comp_b[k] - chi;
    s.genus_per_component[k] = static_cast<int>(g2 / 2);
    s.genus += s.genus_per_component[k];
  }
  return s;
}

} // namespace quadparam
