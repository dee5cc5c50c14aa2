// Chord subdivision of the quadrangulated coarse mesh (an extension of §4.1, before its
// Catmull-Clark step). Quads joined at opposite edges form chords (strips or loops); the edges of
// one chord are split into the same number of pieces, so every quad on it splits into a grid and
// the mesh stays conforming. A chord that runs into a triangle or a larger face is left whole (a
// point on that face's edge would be a T-junction). Vertices on edges of M_B go onto the edge's
// input path at equal arc-length steps; the others are interpolated and projected later.
#include "quadparam/domain/chord_subdivision.h"

#include "internal/edge_key.h"
#include "internal/input_path.h"
#include "internal/union_find.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace quadparam {

namespace {

using internal::edge_key;

using internal::path_length;
using internal::path_point;

} // namespace

Quadrangulation subdivide_chords(const TriangleMesh& mesh, const CoarseMesh& coarse, const Quadrangulation& quads,
                                 const ChordSubdivisionOptions& options) {
  Quadrangulation out = quads;
  if (!(options.min_ratio > 0) || options.max_pieces < 2) return out;
  const PolyMesh& q = quads.mesh;
  const int nf = q.n_faces();
  // edges of the quadrangulation, ids in order of first appearance (deterministic)
  std::map<std::uint64_t, int> edge_id;
  std::vector<std::array<int, 2>> edges; // (smaller, larger) vertex
  std::vector<std::vector<int>> face_edges(nf);
  for (int f = 0; f < nf; ++f) {
    const auto fv = q.face(f);
    for (std::size_t k = 0; k < fv.size(); ++k) {
      const int a = fv[k], b = fv[(k + 1) % fv.size()];
      const auto [it, added] = edge_id.emplace(edge_key(a, b), static_cast<int>(edges.size()));
      if (added) edges.push_back({std::min(a, b), std::max(a, b)});
      face_edges[f].push_back(it->second);
    }
  }
  const int ne = static_cast<int>(edges.size());
  std::map<std::uint64_t, int> coarse_edge;
  for (int e = 0; e < static_cast<int>(coarse.edges.size()); ++e)
    coarse_edge[edge_key(coarse.edges[e][0], coarse.edges[e][1])] = e;
  auto coarse_edge_of = [&](int id) {
    const auto it = coarse_edge.find(edge_key(edges[id][0], edges[id][1]));
    return it == coarse_edge.end() ? -1 : it->second;
  };
  std::vector<double> length(ne);
  for (int id = 0; id < ne; ++id) {
    const int e = coarse_edge_of(id);
    length[id] = e >= 0 ? path_length(mesh, coarse.edge_paths[e])
                        : (q.positions[edges[id][0]] - q.positions[edges[id][1]]).norm();
  }
  // chords: opposite edges of every quad in one set; a set touching another face is blocked
  std::vector<int> parent(ne);
  for (int id = 0; id < ne; ++id) parent[id] = id;
  // A sliver triangle (its shortest edge at most half the others) passes a chord round its apex:
  // its two long edges are split alike, into quads across it and a triangle at the apex.
  std::vector<std::uint8_t> ends(ne, 0);
  std::vector<int> short_edge(nf, -1); // per sliver triangle: the index in the face of its short edge
  std::vector<int> wedge_edge(nf, -1); // per wedge quad: the index of the first of its two long edges
  for (int f = 0; f < nf; ++f) {
    const auto& fe = face_edges[f];
    if (fe.size() == 3) {
      int k = 0;
      for (int i = 1; i < 3; ++i)
        if (length[fe[i]] < length[fe[k]]) k = i;
      if (2 * length[fe[k]] <= std::min(length[fe[(k + 1) % 3]], length[fe[(k + 2) % 3]])) {
        short_edge[f] = k;
        ends[fe[k]] = 1;
        internal::unite(parent, fe[(k + 1) % 3], fe[(k + 2) % 3]);
        continue;
      }
    }
    if (fe.size() == 4) {
      // a wedge: two adjacent long edges (a sliver triangle whose short end is bent): the chord
      // turns round their common vertex, the short edges end it
      int k = -1;
      for (int i = 0; i < 4 && k < 0; ++i) {
        const double lo = std::max(length[fe[(i + 2) % 4]], length[fe[(i + 3) % 4]]);
        if (std::min(length[fe[i]], length[fe[(i + 1) % 4]]) >= 2.5 * lo) k = i;
      }
      if (k >= 0) {
        wedge_edge[f] = k;
        ends[fe[(k + 2) % 4]] = ends[fe[(k + 3) % 4]] = 1;
        internal::unite(parent, fe[k], fe[(k + 1) % 4]);
        continue;
      }
    }
    if (fe.size() != 4) {
      for (int id : fe) ends[id] = 1;
      continue;
    }
    internal::unite(parent, fe[0], fe[2]);
    internal::unite(parent, fe[1], fe[3]);
  }
  std::vector<std::uint8_t> blocked(ne, 0);
  for (int id = 0; id < ne; ++id)
    if (ends[id]) blocked[internal::find_root(parent, id)] = 1;
  for (int f = 0; f < nf; ++f) // a chord crossing itself in a quad would split it both ways alike
    if (face_edges[f].size() == 4 && wedge_edge[f] < 0 &&
        internal::find_root(parent, face_edges[f][0]) == internal::find_root(parent, face_edges[f][1]))
      blocked[internal::find_root(parent, face_edges[f][0])] = 1;
  // per chord: the aspect (along / across) of each of its quads; split where one reaches
  // min_ratio, into the number of pieces that brings its quads' aspects closest to 1 (least sum
  // of |log aspect|: a chord through quads of different lengths is not split for its longest alone)
  std::vector<std::vector<double>> aspects(ne);
  std::vector<std::uint8_t> elongated(ne, 0);
  for (int f = 0; f < nf; ++f) {
    const auto& fe = face_edges[f];
    if (fe.size() != 4 || wedge_edge[f] >= 0) continue;
    for (int p = 0; p < 2; ++p) {
      const double along = 0.5 * (length[fe[p]] + length[fe[p + 2]]);
      const double across = 0.5 * (length[fe[p + 1]] + length[fe[(p + 3) % 4]]);
      const int root = internal::find_root(parent, fe[p]);
      if (blocked[root] || !(across > 0) || !(along > 0)) continue;
      aspects[root].push_back(along / across);
      if (along >= options.min_ratio * across) elongated[root] = 1;
    }
  }
  std::vector<int> pieces(ne, 1); // per chord root
  for (int root = 0; root < ne; ++root) {
    if (!elongated[root]) continue;
    double best = std::numeric_limits<double>::infinity();
    for (int n = 1; n <= options.max_pieces; ++n) {
      double cost = 0;
      for (double a : aspects[root]) cost += std::abs(std::log(a / n));
      if (cost < best - 1e-12) {
        best = cost;
        pieces[root] = n;
      }
    }
  }
  auto pieces_of = [&](int id) { return pieces[internal::find_root(parent, id)]; };
  bool any = false;
  for (int id = 0; id < ne; ++id)
    if (pieces_of(id) > 1) any = true;
  if (!any) return out;

  // new vertices along the split edges, k = 1 .. n-1 from the edge's smaller vertex
  std::vector<Vec3> positions = q.positions;
  std::vector<int> vertex_edge(q.n_vertices(), -1);
  std::vector<double> vertex_t(q.n_vertices(), 0.0);
  std::vector<std::vector<int>> edge_vertices(ne);
  for (int id = 0; id < ne; ++id) {
    const int n = pieces_of(id);
    if (n < 2) continue;
    const int a = edges[id][0], b = edges[id][1];
    const int e = coarse_edge_of(id);
    for (int k = 1; k < n; ++k) {
      const double t = static_cast<double>(k) / n;
      edge_vertices[id].push_back(static_cast<int>(positions.size()));
      if (e >= 0) {
        const double f = coarse.edges[e][0] == a ? t : 1 - t; // along the path's direction
        positions.push_back(path_point(mesh, coarse.edge_paths[e], f));
        vertex_edge.push_back(e);
        vertex_t.push_back(f);
      } else {
        positions.push_back((1 - t) * q.positions[a] + t * q.positions[b]);
        vertex_edge.push_back(-1);
        vertex_t.push_back(0.0);
      }
    }
  }
  // the i-th of n points from u to w along their edge
  auto point = [&](int u, int w, int i, int n) {
    if (i == 0) return u;
    if (i == n) return w;
    const int id = edge_id.at(edge_key(u, w));
    const auto& list = edge_vertices[id];
    return u == edges[id][0] ? list[i - 1] : list[n - 1 - i];
  };
  PolyMesh& m = out.mesh;
  m.face_offsets = {0};
  m.face_vertices.clear();
  out.face_parent.clear();
  for (int f = 0; f < nf; ++f) {
    const auto fv = q.face(f);
    const auto& fe = face_edges[f];
    if (short_edge[f] >= 0 && pieces_of(fe[(short_edge[f] + 1) % 3]) > 1) {
      // apex a, short edge b -> c: a triangle at the apex, then quads between the cuts
      const int k = short_edge[f], n = pieces_of(fe[(k + 1) % 3]);
      const int b = fv[k], c = fv[(k + 1) % 3], a = fv[(k + 2) % 3];
      m.add_face({a, point(a, b, 1, n), point(a, c, 1, n)});
      out.face_parent.push_back(quads.face_parent[f]);
      for (int i = 1; i < n; ++i) {
        m.add_face({point(a, b, i, n), point(a, b, i + 1, n), point(a, c, i + 1, n), point(a, c, i, n)});
        out.face_parent.push_back(quads.face_parent[f]);
      }
      continue;
    }
    if (wedge_edge[f] >= 0 && pieces_of(fe[wedge_edge[f]]) > 1) {
      // apex a between the long edges x -> a -> y, base y -> z -> x: a triangle at the apex, quads
      // between the cuts, and a pentagon between the last cut and the base
      const int k = wedge_edge[f], n = pieces_of(fe[k]);
      const int x = fv[k], a = fv[(k + 1) % 4], y = fv[(k + 2) % 4], z = fv[(k + 3) % 4];
      m.add_face({a, point(a, y, 1, n), point(a, x, 1, n)});
      out.face_parent.push_back(quads.face_parent[f]);
      for (int i = 1; i + 1 < n; ++i) {
        m.add_face({point(a, x, i, n), point(a, y, i, n), point(a, y, i + 1, n), point(a, x, i + 1, n)});
        out.face_parent.push_back(quads.face_parent[f]);
      }
      m.add_face({point(a, x, n - 1, n), point(a, y, n - 1, n), y, z, x});
      out.face_parent.push_back(quads.face_parent[f]);
      continue;
    }
    const int na = fe.size() == 4 ? pieces_of(fe[0]) : 1, nb = fe.size() == 4 ? pieces_of(fe[1]) : 1;
    if (na == 1 && nb == 1) {
      m.add_face(fv);
      out.face_parent.push_back(quads.face_parent[f]);
      continue;
    }
    // grid (i, j): i along c0 -> c1 (na pieces), j along c0 -> c3 (nb pieces)
    const int c0 = fv[0], c1 = fv[1], c2 = fv[2], c3 = fv[3];
    std::vector<std::vector<int>> g(na + 1, std::vector<int>(nb + 1, -1));
    for (int i = 0; i <= na; ++i) {
      g[i][0] = point(c0, c1, i, na);
      g[i][nb] = point(c3, c2, i, na);
    }
    for (int j = 0; j <= nb; ++j) {
      g[0][j] = point(c0, c3, j, nb);
      g[na][j] = point(c1, c2, j, nb);
    }
    for (int i = 1; i < na; ++i)
      for (int j = 1; j < nb; ++j) { // Coons patch of the four sides
        const double s = static_cast<double>(i) / na, t = static_cast<double>(j) / nb;
        const Vec3 p = (1 - s) * positions[g[0][j]] + s * positions[g[na][j]] + (1 - t) * positions[g[i][0]] +
                       t * positions[g[i][nb]] -
                       ((1 - s) * (1 - t) * positions[c0] + s * (1 - t) * positions[c1] + s * t * positions[c2] +
                        (1 - s) * t * positions[c3]);
        g[i][j] = static_cast<int>(positions.size());
        positions.push_back(p);
        vertex_edge.push_back(-1);
        vertex_t.push_back(0.0);
      }
    for (int j = 0; j < nb; ++j)
      for (int i = 0; i < na; ++i) {
        m.add_face({g[i][j], g[i + 1][j], g[i + 1][j + 1], g[i][j + 1]});
        out.face_parent.push_back(quads.face_parent[f]);
      }
  }
  m.positions = std::move(positions);
  m.sharp_edges.clear();
  for (const auto& se : q.sharp_edges) {
    const auto it = edge_id.find(edge_key(se[0], se[1]));
    const int n = it == edge_id.end() ? 1 : pieces_of(it->second);
    for (int k = 0; k < n; ++k) m.sharp_edges.push_back({point(se[0], se[1], k, n), point(se[0], se[1], k + 1, n)});
  }
  out.vertex_coarse_edge = std::move(vertex_edge);
  out.vertex_edge_t = std::move(vertex_t);
  out.quads = 0;
  for (int f = 0; f < m.n_faces(); ++f) out.quads += m.face_size(f) == 4 ? 1 : 0;
  out.subdivided_chords = 0;
  for (int id = 0; id < ne; ++id)
    if (internal::find_root(parent, id) == id && pieces[id] > 1) ++out.subdivided_chords;
  return out;
}

} // namespace quadparam
