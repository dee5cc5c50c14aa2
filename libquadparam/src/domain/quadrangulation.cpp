// Polygonal mesh quadrangulation, §4.1: a partial quasi-conformal decomposition by diagonals
// (2k-gon -> k-1 quads, (2k+1)-gon -> k-1 quads + 1 triangle), recursively choosing the lowest
// shape number quad (§6) sharing edges with the remaining polygon. Added here: a valence term that
// prefers diagonals whose endpoints become regular, which lowers the irregular vertices of M_H0.
#include "quadparam/domain/quadrangulation.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>

namespace quadparam {

namespace {

double corner_term(const Vec3& p, const Vec3& prev, const Vec3& next) {
  const Vec3 a = next - p, b = prev - p;
  const double cross = a.cross(b).norm();
  if (!(cross > 1e-300)) return 1e6;
  return std::min(1e6, (a.squaredNorm() + b.squaredNorm()) / (2 * cross));
}

std::uint64_t key(int a, int b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
}

} // namespace

double quad_shape_number(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  return 0.25 * (corner_term(p0, p3, p1) + corner_term(p1, p0, p2) + corner_term(p2, p1, p3) +
                 corner_term(p3, p2, p0));
}

Quadrangulation quadrangulate(const PolyMesh& coarse, const QuadrangulationOptions& options) {
  Quadrangulation out;
  PolyMesh& m = out.mesh;
  m.positions = coarse.positions;
  m.sharp_edges = coarse.sharp_edges;
  m.sharp_vertices = coarse.sharp_vertices;
  const int nv = coarse.n_vertices();
  std::vector<int> valence(nv, 0);
  std::set<std::uint64_t> edges;
  std::vector<int> edge_count_boundary;
  std::map<std::uint64_t, int> edge_faces;
  for (int f = 0; f < coarse.n_faces(); ++f) {
    const auto fv = coarse.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      ++valence[fv[i]];
      const auto k = key(fv[i], fv[(i + 1) % fv.size()]);
      edges.insert(k);
      ++edge_faces[k];
    }
  }
  std::vector<std::uint8_t> boundary(nv, 0);
  for (const auto& [k, n] : edge_faces)
    if (n == 1) {
      boundary[static_cast<int>(k >> 32)] = 1;
      boundary[static_cast<int>(k & 0xffffffffu)] = 1;
    }
  auto regular = [&](int v) { return boundary[v] ? 2 : 4; };
  auto valence_delta = [&](int v) {
    const int r = regular(v);
    return std::abs(valence[v] + 1 - r) - std::abs(valence[v] - r);
  };
  for (int f = 0; f < coarse.n_faces(); ++f) {
    const auto fv = coarse.face(f);
    std::vector<int> poly(fv.begin(), fv.end());
    while (poly.size() > 4) {
      const int n = static_cast<int>(poly.size());
      int best = -1;
      bool best_is_triangle = false;
      double best_cost = std::numeric_limits<double>::infinity();
      for (int i = 0; i < n; ++i) {
        const int a = poly[i], b = poly[(i + 1) % n], c = poly[(i + 2) % n], d = poly[(i + 3) % n];
        if (edges.count(key(a, d))) continue;
        double cost = quad_shape_number(m.positions[a], m.positions[b], m.positions[c], m.positions[d]) +
                      options.valence_weight * (valence_delta(a) + valence_delta(d));
        if (n == 6) // the remaining polygon is a quad too: judge both
          cost += quad_shape_number(m.positions[d], m.positions[poly[(i + 4) % n]], m.positions[poly[(i + 5) % n]],
                                    m.positions[a]);
        if (cost < best_cost) {
          best_cost = cost;
          best = i;
        }
      }
      if (best < 0 && n == 5) {
        // every quad diagonal exists: cut a triangle instead
        for (int i = 0; i < n && best < 0; ++i)
          if (!edges.count(key(poly[i], poly[(i + 2) % n]))) {
            best = i;
            best_is_triangle = true;
          }
      }
      if (best < 0) break;
      const int cut = best_is_triangle ? 3 : 4;
      std::vector<int> piece;
      for (int j = 0; j < cut; ++j) piece.push_back(poly[(best + j) % n]);
      m.add_face(piece);
      out.face_parent.push_back(f);
      const int a = piece.front(), d = piece.back();
      edges.insert(key(a, d));
      ++valence[a];
      ++valence[d];
      ++out.diagonals;
      std::vector<int> rest;
      for (int j = cut - 1; j <= n; ++j) rest.push_back(poly[(best + j) % n]);
      // rest runs d ... a (the remaining polygon)
      poly.swap(rest);
    }
    m.add_face(poly);
    out.face_parent.push_back(f);
  }
  for (int f = 0; f < m.n_faces(); ++f) {
    const int s = m.face_size(f);
    if (s == 4) ++out.quads;
    else if (s == 3) ++out.triangles;
    else ++out.other;
  }
  for (int v = 0; v < nv; ++v)
    if (valence[v] != regular(v)) ++out.irregular_vertices;
  return out;
}

} // namespace quadparam
