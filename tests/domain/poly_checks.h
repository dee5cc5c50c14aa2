#pragma once
// Test helpers: topology of a PolyMesh (manifoldness, Euler characteristic, boundary loops,
// components), to compare M_B / M_H0 with the input.
#include "quadparam/mesh/poly_mesh.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>
#include <vector>
#include <array>
#include <functional>
#include <set>

namespace qptest {

struct PolyTopology {
  bool manifold = true;       // every undirected edge in <= 2 faces, directed edge once, single fans
  int vertices = 0, edges = 0, faces = 0, boundary_loops = 0, components = 0;
  int euler() const { return vertices - edges + faces; }
  int genus = 0; // sum over components of (2 - b - chi) / 2
};

inline PolyTopology poly_topology(const quadparam::PolyMesh& m) {
  PolyTopology t;
  t.faces = m.n_faces();
  const int nv = m.n_vertices();
  std::map<std::pair<int, int>, int> directed;
  std::vector<int> used(nv, 0);
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const int a = fv[i], b = fv[(i + 1) % fv.size()];
      if (a == b) t.manifold = false;
      if (++directed[{a, b}] > 1) t.manifold = false;
      used[a] = 1;
    }
  }
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::map<int, int> boundary_next; // boundary directed edge a->b where b->a is missing: b = next of... 
  for (const auto& [e, n] : directed) {
    const auto [a, b] = e;
    parent[find(a)] = find(b);
    if (!directed.count({b, a})) {
      ++t.edges;
      // boundary edges as seen from the hole: b -> a
      if (boundary_next.count(b)) t.manifold = false;
      boundary_next[b] = a;
    } else if (a < b) {
      ++t.edges;
    }
  }
  for (int v = 0; v < nv; ++v) t.vertices += used[v];
  // boundary loops
  std::map<int, int> seen;
  for (const auto& [s, n] : boundary_next) {
    if (seen.count(s)) continue;
    int cur = s, guard = 0;
    while (!seen.count(cur) && guard++ < 10000000) {
      seen[cur] = 1;
      auto it = boundary_next.find(cur);
      if (it == boundary_next.end()) {
        t.manifold = false;
        break;
      }
      cur = it->second;
    }
    ++t.boundary_loops;
  }
  // vertex fans: faces around v connected through edges at v
  std::vector<std::vector<int>> vf(nv);
  for (int f = 0; f < m.n_faces(); ++f)
    for (int v : m.face(f)) vf[v].push_back(f);
  for (int v = 0; v < nv; ++v) {
    if (vf[v].size() <= 1) continue;
    // neighbours of v within each face: prev and next; union faces sharing an edge (v, w)
    std::map<int, std::vector<int>> by_w;
    for (int f : vf[v]) {
      const auto fv = m.face(f);
      const int n = static_cast<int>(fv.size());
      for (int i = 0; i < n; ++i)
        if (fv[i] == v) {
          by_w[fv[(i + 1) % n]].push_back(f);
          by_w[fv[(i + n - 1) % n]].push_back(f);
        }
    }
    std::map<int, int> fp;
    for (int f : vf[v]) fp[f] = f;
    std::function<int(int)> ff = [&](int x) { return fp[x] == x ? x : fp[x] = ff(fp[x]); };
    for (auto& [w, fs] : by_w)
      for (std::size_t i = 1; i < fs.size(); ++i) fp[ff(fs[i])] = ff(fs[0]);
    std::set<int> roots;
    for (int f : vf[v]) roots.insert(ff(f));
    if (roots.size() > 1) t.manifold = false;
  }
  std::map<int, std::array<int, 4>> comp; // root -> V, E, F, B
  for (int v = 0; v < nv; ++v)
    if (used[v]) ++comp[find(v)][0];
  for (const auto& [e, n] : directed) {
    const auto [a, b] = e;
    if (!directed.count({b, a}) || a < b) ++comp[find(a)][1];
  }
  for (int f = 0; f < m.n_faces(); ++f) ++comp[find(m.face(f)[0])][2];
  {
    std::map<int, int> seen2;
    for (const auto& [s, n] : boundary_next) {
      if (seen2.count(s)) continue;
      int cur = s, guard = 0;
      while (!seen2.count(cur) && guard++ < 10000000) {
        seen2[cur] = 1;
        auto it = boundary_next.find(cur);
        if (it == boundary_next.end()) break;
        cur = it->second;
      }
      ++comp[find(s)][3];
    }
  }
  t.components = static_cast<int>(comp.size());
  for (const auto& [r, c] : comp) t.genus += (2 - c[3] - (c[0] - c[1] + c[2])) / 2;
  return t;
}

} // namespace qptest
