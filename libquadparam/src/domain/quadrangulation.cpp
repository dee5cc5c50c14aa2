// Polygonal mesh quadrangulation, §4.1: a partial quasi-conformal decomposition by diagonals
// (2k-gon -> k-1 quads, (2k+1)-gon -> k-1 quads + 1 triangle), recursively choosing the lowest
// shape number quad (§6) sharing edges with the remaining polygon. Added here: a valence term that
// prefers diagonals whose endpoints become regular, which lowers the irregular vertices of M_H0;
// and an admissibility test (orientation from the polygon's normal) that keeps every piece inside
// the polygon and free of nearly flat or reflex corners. Coarse polygons along feature curves (§5)
// have tagged corners that may not be collapsed: T-junctions where a region border meets a curve
// (nearly 180 degrees) and bends of the curve (reflex corners). A piece with such a corner, or
// one outside the polygon, becomes quads of almost zero area in M_H0; such polygons are split by
// a diagonal from that corner instead, with extra triangles where no admissible quad exists.
#include "quadparam/domain/quadrangulation.h"

#include "internal/edge_key.h"
#include "internal/triangle_geometry.h"

#include <algorithm>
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

using internal::edge_key;

// Mean corner term of a triangle (1.155 for an equilateral one), the triangle's analogue of the
// shape number.
double triangle_shape(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  return (corner_term(p0, p2, p1) + corner_term(p1, p0, p2) + corner_term(p2, p1, p0)) / 3.0;
}

// Interior angle (0..2 pi) at corner p of a polygon that runs prev -> p -> next counter-clockwise
// about the unit normal n: the 3D angle between the two edges (with in_plane: between their
// projections onto the plane normal to n), reflex when the polygon turns clockwise there.
double interior_angle(const Vec3& p, const Vec3& prev, const Vec3& next, const Vec3& n, bool in_plane = false) {
  Vec3 u = next - p, w = prev - p;
  if (in_plane) {
    u -= n.dot(u) * n;
    w -= n.dot(w) * n;
  }
  const Vec3 c = u.cross(w);
  const double angle = std::atan2(c.norm(), u.dot(w));
  return n.dot(c) >= 0 ? angle : 2 * M_PI - angle;
}

// The polygon being split, seen along its normal (Newell's), for the admissibility tests.
class PolygonFrame {
public:
  PolygonFrame(const std::vector<Vec3>& positions, const std::vector<int>& poly,
               const std::vector<std::uint8_t>& in_plane)
      : pos_(positions), in_plane_(in_plane) {
    const Vec3 n = internal::newell_normal(pos_, poly);
    double scale = 0;
    for (std::size_t i = 0; i < poly.size(); ++i)
      scale = std::max(scale, (pos_[poly[(i + 1) % poly.size()]] - pos_[poly[i]]).squaredNorm());
    // a polygon with no area seen along any direction has no orientation: no test
    valid_ = n.norm() > 1e-12 * scale && std::isfinite(n.norm());
    if (!valid_) return;
    n_ = n.normalized();
    e1_ = (std::abs(n_.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n_).normalized();
    e2_ = n_.cross(e1_);
  }
  bool valid() const { return valid_; }
  double angle(int v, int prev, int next) const {
    return interior_angle(pos_[v], pos_[prev], pos_[next], n_, in_plane_[v] != 0);
  }
  //! every corner of the piece (consecutive vertices, closed) within [min_angle, pi - min_angle],
  //! and the piece tilted from the polygon by at most max_tilt
  bool piece_ok(const int* piece, int size, double min_angle, double max_tilt) const {
    for (int j = 0; j < size; ++j) {
      const double a = angle(piece[j], piece[(j + size - 1) % size], piece[(j + 1) % size]);
      if (!(a >= min_angle && a <= M_PI - min_angle)) return false;
    }
    return tilt(piece, size) <= max_tilt;
  }
  //! how far the piece's corners fall outside [min_angle, pi - min_angle] and its tilt beyond
  //! max_tilt (radians summed; 0: ok)
  double piece_badness(const int* piece, int size, double min_angle, double max_tilt) const {
    double bad = 0;
    for (int j = 0; j < size; ++j) {
      const double a = angle(piece[j], piece[(j + size - 1) % size], piece[(j + 1) % size]);
      bad += std::max(0.0, min_angle - a) + std::max(0.0, a - (M_PI - min_angle));
    }
    return bad + std::max(0.0, tilt(piece, size) - max_tilt);
  }
  //! angle between the piece's normal (Newell's) and the polygon's (pi for a piece without area)
  double tilt(const int* piece, int size) const {
    const Vec3 n = internal::newell_normal(pos_, {piece, static_cast<std::size_t>(size)});
    const double len = n.norm();
    if (!(len > 0)) return M_PI;
    return std::acos(std::clamp(n.dot(n_) / len, -1.0, 1.0));
  }
  //! the diagonal poly[i] - poly[k] (i < k) leaves both ends into the polygon's interior and
  //! crosses no edge
  bool diagonal_inside(const std::vector<int>& poly, int i, int k) const {
    const int n = static_cast<int>(poly.size());
    const double at_i = angle(poly[i], poly[k], poly[(i + 1) % n]);
    const double at_k = angle(poly[k], poly[(k + n - 1) % n], poly[i]);
    const double full_i = angle(poly[i], poly[(i + n - 1) % n], poly[(i + 1) % n]);
    const double full_k = angle(poly[k], poly[(k + n - 1) % n], poly[(k + 1) % n]);
    return at_i > 0 && at_i < full_i && at_k > 0 && at_k < full_k && diagonal_clear(poly, i, k);
  }
  //! the diagonal poly[i] - poly[k] crosses no edge of poly that it does not share a vertex with
  bool diagonal_clear(const std::vector<int>& poly, int i, int k) const {
    const int n = static_cast<int>(poly.size());
    const Vec3 a = pos_[poly[i]], b = pos_[poly[k]];
    for (int j = 0; j < n; ++j) {
      const int j1 = (j + 1) % n;
      if (j == i || j == k || j1 == i || j1 == k) continue;
      if (crosses(a, b, pos_[poly[j]], pos_[poly[j1]])) return false;
    }
    return true;
  }

private:
  double orient(const Vec3& a, const Vec3& b, const Vec3& c) const {
    const Vec3 u = b - a, w = c - a;
    return u.dot(e1_) * w.dot(e2_) - u.dot(e2_) * w.dot(e1_);
  }
  // closed segments a-b and c-d intersect in the projection (touching counts)
  bool crosses(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) const {
    const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
    return (o1 <= 0 ? o2 >= 0 : o2 <= 0) && (o3 <= 0 ? o4 >= 0 : o4 <= 0);
  }
  const std::vector<Vec3>& pos_;
  const std::vector<std::uint8_t>& in_plane_;
  Vec3 n_ = Vec3::UnitZ(), e1_ = Vec3::UnitX(), e2_ = Vec3::UnitY();
  bool valid_ = false;
};

// Cost of a partition, compared lexicographically: corners outside the admissible range first,
// then the number of triangles, then the summed shape numbers.
struct SplitCost {
  double bad = 0;
  int triangles = 0;
  double shape = 0;
  SplitCost operator+(const SplitCost& o) const {
    return {bad + o.bad, triangles + o.triangles, shape + o.shape};
  }
  bool operator<(const SplitCost& o) const {
    if (bad != o.bad) return bad < o.bad;
    if (triangles != o.triangles) return triangles < o.triangles;
    return shape < o.shape;
  }
};

// The best split of a polygon into quads and triangles along diagonals that run inside it and are
// not edges of the mesh yet (exhaustive over the O(n^2) sub-chains, n = polygon size). Used where
// the greedy rule finds no admissible quad: a nearly flat or reflex corner must be split by a
// diagonal from it, which may need triangles (a pentagon with two adjacent flat corners gives
// three). Returns the pieces (polygon vertices, in order), or nothing if no split exists.
std::vector<std::vector<int>> best_split(const std::vector<int>& poly, const PolygonFrame& frame,
                                         const std::set<std::uint64_t>& edges, const std::vector<Vec3>& pos,
                                         double min_angle, double max_tilt) {
  const int n = static_cast<int>(poly.size());
  if (n < 4 || n > 64) return {};
  // diagonal (i, j), i < j: usable as a side of a sub-chain i..j
  std::vector<std::uint8_t> usable(n * n, 0);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) usable[i * n + j] = 1;
      else usable[i * n + j] = !edges.count(edge_key(poly[i], poly[j])) && frame.diagonal_inside(poly, i, j);
    }
  const SplitCost none{std::numeric_limits<double>::infinity(), 0, 0};
  std::vector<SplitCost> best(n * n, none);
  std::vector<std::array<int, 2>> choice(n * n, {-1, -1}); // apex (k) or (k, l)
  for (int i = 0; i + 1 < n; ++i) best[i * n + i + 1] = SplitCost{};
  auto piece_cost = [&](const int* idx, int size) {
    int piece[4];
    for (int t = 0; t < size; ++t) piece[t] = poly[idx[t]];
    SplitCost c;
    c.bad = frame.piece_badness(piece, size, min_angle, max_tilt);
    if (size == 3) {
      c.triangles = 1;
      c.shape = triangle_shape(pos[piece[0]], pos[piece[1]], pos[piece[2]]);
    } else {
      c.shape = quad_shape_number(pos[piece[0]], pos[piece[1]], pos[piece[2]], pos[piece[3]]);
    }
    return c;
  };
  for (int len = 2; len < n; ++len)
    for (int i = 0; i + len < n; ++i) {
      const int j = i + len;
      if (!usable[i * n + j]) continue;
      SplitCost& b = best[i * n + j];
      for (int k = i + 1; k < j; ++k) {
        if (!usable[i * n + k] || !usable[k * n + j]) continue;
        const int tri[3] = {i, k, j};
        const SplitCost c = piece_cost(tri, 3) + best[i * n + k] + best[k * n + j];
        if (c < b) {
          b = c;
          choice[i * n + j] = {k, -1};
        }
        for (int l = k + 1; l < j; ++l) {
          if (!usable[k * n + l] || !usable[l * n + j]) continue;
          const int quad[4] = {i, k, l, j};
          const SplitCost cq = piece_cost(quad, 4) + best[i * n + k] + best[k * n + l] + best[l * n + j];
          if (cq < b) {
            b = cq;
            choice[i * n + j] = {k, l};
          }
        }
      }
    }
  if (!std::isfinite(best[n - 1].bad)) return {};
  std::vector<std::vector<int>> pieces;
  std::vector<std::array<int, 2>> stack{{0, n - 1}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    if (j == i + 1) continue;
    const auto [k, l] = choice[i * n + j];
    if (l < 0) {
      pieces.push_back({poly[i], poly[k], poly[j]});
      stack.push_back({i, k});
      stack.push_back({k, j});
    } else {
      pieces.push_back({poly[i], poly[k], poly[l], poly[j]});
      stack.push_back({i, k});
      stack.push_back({k, l});
      stack.push_back({l, j});
    }
  }
  return pieces;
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
  std::map<std::uint64_t, int> edge_faces;
  for (int f = 0; f < coarse.n_faces(); ++f) {
    const auto fv = coarse.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      ++valence[fv[i]];
      const auto k = edge_key(fv[i], fv[(i + 1) % fv.size()]);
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
  std::vector<std::uint8_t> in_plane(nv, 0);
  for (int v : coarse.sharp_vertices) in_plane[v] = 1;
  const double min_angle = std::clamp(options.min_corner_angle_deg, 0.0, 45.0) * M_PI / 180.0;
  const double max_tilt =
      options.max_piece_tilt_deg > 0 ? std::clamp(options.max_piece_tilt_deg, 0.0, 180.0) * M_PI / 180.0 : M_PI;
  for (int f = 0; f < coarse.n_faces(); ++f) {
    const auto fv = coarse.face(f);
    const std::vector<int> face(fv.begin(), fv.end());
    const PolygonFrame frame(m.positions, face, in_plane);
    std::vector<std::vector<int>> pieces;     // of this face, added to the mesh at the end
    std::vector<std::array<int, 2>> diagonals; // of this face
    auto add_diagonal = [&](int a, int d) {
      edges.insert(edge_key(a, d));
      ++valence[a];
      ++valence[d];
      diagonals.push_back({a, d});
    };
    auto undo = [&]() {
      for (const auto& [a, d] : diagonals) {
        edges.erase(edge_key(a, d));
        --valence[a];
        --valence[d];
      }
      diagonals.clear();
      pieces.clear();
    };
    // The greedy rule of §4.1 on the face: cut the quad of lowest cost, and with test, only an
    // admissible one. Returns false (stuck) when test is on and no admissible cut, or no
    // admissible last quad, is left.
    auto greedy = [&](bool test) {
      std::vector<int> poly = face;
      // Cutting the quad poly[i .. i+3] along the diagonal poly[i] - poly[i+3] is admissible when
      // the quad has no nearly flat or reflex corner, the diagonal runs inside the polygon (it
      // splits the angles at both ends into admissible parts and crosses no edge) and a remainder
      // that is final (a triangle or quad) is admissible too.
      auto admissible = [&](int i) {
        const int n = static_cast<int>(poly.size());
        int piece[4];
        for (int j = 0; j < 4; ++j) piece[j] = poly[(i + j) % n];
        if (!frame.piece_ok(piece, 4, min_angle, max_tilt)) return false;
        const int k = (i + 3) % n;
        const double split_a = frame.angle(poly[i], poly[(i + n - 1) % n], poly[(i + 1) % n]) -
                               frame.angle(poly[i], poly[k], poly[(i + 1) % n]);
        const double split_d = frame.angle(poly[k], poly[(k + n - 1) % n], poly[(k + 1) % n]) -
                               frame.angle(poly[k], poly[(k + n - 1) % n], poly[i]);
        if (!(split_a >= min_angle && split_d >= min_angle)) return false;
        if (!frame.diagonal_clear(poly, i, k)) return false;
        const int rest = n - 2;
        if (rest <= 4) {
          int r[4];
          for (int j = 0; j < rest; ++j) r[j] = poly[(k + j) % n];
          if (!frame.piece_ok(r, rest, min_angle, max_tilt)) return false;
        }
        return true;
      };
      while (poly.size() > 4) {
        const int n = static_cast<int>(poly.size());
        int best = -1;
        bool best_is_triangle = false;
        double best_cost = std::numeric_limits<double>::infinity();
        for (int i = 0; i < n; ++i) {
          const int a = poly[i], b = poly[(i + 1) % n], c = poly[(i + 2) % n], d = poly[(i + 3) % n];
          if (edges.count(edge_key(a, d))) continue;
          double cost = quad_shape_number(m.positions[a], m.positions[b], m.positions[c], m.positions[d]) +
                        options.valence_weight * (valence_delta(a) + valence_delta(d));
          if (n == 6) // the remaining polygon is a quad too: judge both
            cost += quad_shape_number(m.positions[d], m.positions[poly[(i + 4) % n]],
                                      m.positions[poly[(i + 5) % n]], m.positions[a]);
          if (cost < best_cost && (!test || admissible(i))) {
            best_cost = cost;
            best = i;
          }
        }
        if (best < 0 && test) return false;
        if (best < 0 && n == 5) {
          // every quad diagonal exists: cut a triangle instead
          for (int i = 0; i < n && best < 0; ++i)
            if (!edges.count(edge_key(poly[i], poly[(i + 2) % n]))) {
              best = i;
              best_is_triangle = true;
            }
        }
        if (best < 0) break;
        const int cut = best_is_triangle ? 3 : 4;
        std::vector<int> piece;
        for (int j = 0; j < cut; ++j) piece.push_back(poly[(best + j) % n]);
        add_diagonal(piece.front(), piece.back());
        pieces.push_back(std::move(piece));
        std::vector<int> rest;
        for (int j = cut - 1; j <= n; ++j) rest.push_back(poly[(best + j) % n]);
        // rest runs d ... a (the remaining polygon)
        poly.swap(rest);
      }
      if (test && poly.size() == 4 && !frame.piece_ok(poly.data(), 4, min_angle, max_tilt)) return false;
      pieces.push_back(std::move(poly));
      return true;
    };
    const bool test = min_angle > 0 && frame.valid();
    if (!greedy(test)) {
      // A nearly flat or reflex corner that no admissible quad splits: the whole face at once by
      // best_split (a triangle pair for a quad, three triangles for a pentagon with two adjacent
      // flat corners, ...); the plain rule if the face has no split by inside diagonals.
      undo();
      const auto split = best_split(face, frame, edges, m.positions, min_angle, max_tilt);
      if (split.empty()) {
        greedy(false);
      } else {
        std::set<std::uint64_t> sides;
        for (std::size_t i = 0; i < face.size(); ++i)
          sides.insert(edge_key(face[i], face[(i + 1) % face.size()]));
        for (const auto& piece : split)
          for (std::size_t t = 0; t < piece.size(); ++t) {
            const int a = piece[t], b = piece[(t + 1) % piece.size()];
            if (!sides.count(edge_key(a, b)) && !edges.count(edge_key(a, b))) add_diagonal(a, b);
          }
        pieces = split;
      }
    }
    for (const auto& piece : pieces) {
      m.add_face(piece);
      out.face_parent.push_back(f);
    }
    out.diagonals += static_cast<int>(diagonals.size());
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
