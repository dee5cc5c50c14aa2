// Coarse mesh extraction, §3.4 and §5 "Polygonal mesh extraction": vertices where three or more
// regions meet (empty space counts at boundaries), edges along region borders, faces = regions;
// edges along constraint curves are tagged, so are their vertices; short edges that are almost
// collinear with an adjacent edge are collapsed when that degenerates no neighbouring face, tagged
// vertices staying fixed (§6). Corners sit on input vertices, so on the input surface.
// Corners are added where a region would otherwise not be a valid polygon (fewer than three
// corners, two edges joining the same corners) so the result is always a manifold polygon mesh
// with the topology of the input.
#include "quadparam/domain/coarse_mesh.h"

#include "internal/edge_key.h"
#include "segment/region_analysis.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <string>

namespace quadparam {

namespace {

using internal::edge_from;

using internal::edge_key;

struct Arc {
  std::vector<int> path;       // input vertices, from corner to corner
  std::vector<int> halfedges;  // region-boundary corners of the first side, in path order
  bool sharp = false;
  bool boundary = false;       // along an input boundary (no triangle on the other side)
};

class Extractor {
public:
  Extractor(const TriangleMesh& mesh, const MeshTopology& topo, const Partition& part,
            std::span<const std::uint8_t> constrained, const CoarseMeshOptions& opt)
      : mesh_(mesh), topo_(topo), part_(part), constrained_(constrained), opt_(opt) {}

  CoarseMesh run() {
    a_ = internal::analyze_regions(mesh_, topo_, part_, constrained_);
    if (opt_.retract_dangling_curves && !constrained_.empty() && retract_dangling_curves())
      a_ = internal::analyze_regions(mesh_, topo_, part_, constrained_);
    for (int r = 0; r < part_.n_regions; ++r)
      if (!a_.is_disk(r))
        throw ProcessingError("domain: region " + std::to_string(r) + " is not a disk; coarse mesh impossible");
    corner_ = a_.corner;
    // Corners where the constraint status changes along a border (§5: sharp edges are whole edges).
    if (!constrained_.empty())
      for (const auto& loop : a_.loops)
        for (std::size_t k = 0; k < loop.size(); ++k) {
          const int prev = loop[(k + loop.size() - 1) % loop.size()];
          if (constrained_[prev] != constrained_[loop[k]]) corner_[edge_from(mesh_, loop[k])] = 1;
        }
    int natural = 0;
    for (auto c : corner_) natural += c ? 1 : 0;
    out_.natural_corners = natural;
    for (int pass = 0; pass < 64; ++pass) {
      if (!insert_loop_corners() && !build_arcs()) break;
    }
    assemble();
    if (opt_.collinear_angle_deg > 0 && opt_.collapse_ratio > 0) collapse();
    mark_crease_borders();
    finish();
    return std::move(out_);
  }

private:
  // §5: a constraint curve that ends where only two regions meet (a feature that fades out along a
  // region border) would need an M_B corner there with two faces: a straight angle in both, which
  // the quadrangulation turns into quads that fold. Its last stretch, from that end back to the
  // curve's previous corner (three or more regions, or a branching of curves), is dropped from the
  // constraints instead; it stays a region border. (Continuing the curve along the border to the
  // next corner was tried: smooth borders are jagged, and a sharp jagged border folded more.)
  // The constraints become this Extractor's own copy. Returns whether any edge was dropped.
  bool retract_dangling_curves() {
    const std::vector<std::uint8_t>& natural = a_.junction;
    std::vector<int> degree = internal::constraint_degree(mesh_, topo_, constrained_);
    own_constraints_.assign(constrained_.begin(), constrained_.end());
    std::vector<std::uint8_t>& con = own_constraints_;
    int dropped = 0;
    for (const auto& loop : a_.loops) {
      const int n = static_cast<int>(loop.size());
      for (int k = 0; k < n; ++k) {
        const int h = loop[k], prev = loop[(k + n - 1) % n];
        const int v = edge_from(mesh_, h);
        if (con[prev] == con[h] || degree[v] != 1 || natural[v]) continue;
        // along the curve (this loop follows it up to the next corner), away from its free end v
        const int step = con[h] ? 1 : -1;
        int j = con[h] ? k : (k + n - 1) % n;
        for (int guard = 0; guard < n; ++guard, j = (j + step + n) % n) {
          const int e = loop[j];
          if (!con[e]) break;
          con[e] = 0;
          if (topo_.opposite[e] >= 0) con[topo_.opposite[e]] = 0;
          ++dropped;
          const int a = edge_from(mesh_, e), b = internal::edge_to(mesh_, e);
          const int far = step > 0 ? b : a;
          --degree[a];
          --degree[b];
          if (natural[far] || degree[far] != 1) break;
        }
      }
    }
    out_.retracted_curve_edges = dropped;
    if (dropped > 0) constrained_ = own_constraints_;
    return dropped > 0;
  }

  // §5: a region border that runs along a crease of the input (every input edge of its path at a
  // dihedral angle of at least crease_border_deg) becomes a constraint edge after the collapses,
  // so that its corners stay on the crease, M_H0 keeps its points on it and the hierarchy keeps
  // it infinitely sharp, resampled from its path. No region is clipped: only borders the
  // clustering already put on a crease.
  void mark_crease_borders() {
    if (!(opt_.crease_border_deg > 0)) return;
    const double cos_lim = std::cos(opt_.crease_border_deg * M_PI / 180.0);
    const std::vector<Vec3> normals = face_normals(mesh_);
    std::vector<std::uint8_t> candidate(arcs_.size(), 0);
    std::vector<int> degree(positions_.size(), 0); // constraint and candidate edges at each vertex
    for (std::size_t e = 0; e < arcs_.size(); ++e) {
      const Arc& arc = arcs_[e];
      if (!edge_alive_[e]) continue;
      bool on_crease = !arc.sharp && !arc.boundary && arc.path.size() >= 2;
      for (std::size_t k = 0; k + 1 < arc.path.size() && on_crease; ++k) {
        const int c = internal::edge_corner(mesh_, topo_, arc.path[k], arc.path[k + 1]);
        const int o = c >= 0 ? topo_.opposite[c] : -1;
        on_crease = o >= 0 && normals[c / 3].dot(normals[o / 3]) <= cos_lim;
      }
      candidate[e] = on_crease ? 1 : 0;
      if (arc.sharp || arc.boundary || on_crease) ++degree[edges_[e][0]], ++degree[edges_[e][1]];
    }
    // a crease that ends in the open (a vertex with no other constraint or crease edge) is no
    // line of the shape's faces: peel such ends until every crease closes or meets a constraint
    for (bool changed = true; changed;) {
      changed = false;
      for (std::size_t e = 0; e < arcs_.size(); ++e)
        if (candidate[e] && (degree[edges_[e][0]] < 2 || degree[edges_[e][1]] < 2)) {
          candidate[e] = 0;
          --degree[edges_[e][0]];
          --degree[edges_[e][1]];
          changed = true;
        }
    }
    for (std::size_t e = 0; e < arcs_.size(); ++e)
      if (candidate[e]) {
        arcs_[e].sharp = true;
        ++out_.crease_borders;
      }
  }

  // Loops with no corner get min(4, length) corners: at the loop's sharpest turns (measured over a
  // window of an eighth of its length on each side), each at least a fifth of the loop's length
  // from the others; where the loop turns evenly (a round hole), spread by arc length from the
  // vertex farthest from its centroid. A corner on a straight stretch of the loop would be a
  // straight angle of its face: a quad of zero area in M_H0 (an open sheet's boundary with
  // corners at even spacing, beetle_lowres_nonmanifold).
  bool insert_loop_corners() {
    bool changed = false;
    for (const auto& loop : a_.loops) {
      bool any = false;
      for (int c : loop) any = any || corner_[edge_from(mesh_, c)];
      if (any) continue;
      const int n = static_cast<int>(loop.size());
      const int want = std::min(4, n);
      std::vector<double> cum(n + 1, 0.0);
      for (int k = 0; k < n; ++k)
        cum[k + 1] = cum[k] + (mesh_.positions[internal::edge_to(mesh_, loop[k])] -
                               mesh_.positions[edge_from(mesh_, loop[k])]).norm();
      const double total = cum[n];
      auto at = [&](int k) { return mesh_.positions[edge_from(mesh_, loop[((k % n) + n) % n])]; };
      // the point of the loop an arc length s after vertex k (s may be negative)
      auto along = [&](int k, double s) {
        int j = k;
        double left = std::abs(s);
        const int step = s >= 0 ? 1 : -1;
        for (int guard = 0; guard < n; ++guard) {
          const int j1 = j + step;
          const double len = (at(j1) - at(j)).norm();
          if (len >= left) return Vec3(at(j) + (left / std::max(len, 1e-300)) * (at(j1) - at(j)));
          left -= len;
          j = j1;
        }
        return Vec3(at(j));
      };
      std::vector<double> turn(n, 0.0);
      const double window = total / 8;
      for (int k = 0; k < n && total > 0; ++k) {
        const Vec3 u = at(k) - along(k, -window), w = along(k, window) - at(k);
        const double c = u.norm() * w.norm();
        turn[k] = c > 0 ? std::acos(std::clamp(u.dot(w) / c, -1.0, 1.0)) : 0.0;
      }
      std::set<int> chosen;
      if (n > 8 && total > 0) {
        std::vector<int> order(n);
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return turn[x] > turn[y]; });
        auto apart = [&](int k) {
          for (int c : chosen) {
            const double d = std::abs(cum[k] - cum[c]);
            if (std::min(d, total - d) < total / 5) return false;
          }
          return true;
        };
        for (int k : order) {
          if (static_cast<int>(chosen.size()) >= want) break;
          if (turn[k] < 30.0 * M_PI / 180.0) break; // no sharp turn left
          if (apart(k)) chosen.insert(k);
        }
        if (static_cast<int>(chosen.size()) < want) chosen.clear(); // an even loop: by arc length
      }
      if (chosen.empty()) {
        // Start at the vertex farthest from the loop's centroid (a geometric corner of a sheet).
        Vec3 centroid = Vec3::Zero();
        for (int c : loop) centroid += mesh_.positions[edge_from(mesh_, c)];
        centroid /= n;
        int start = 0;
        double far = -1;
        for (int k = 0; k < n; ++k) {
          const double d = (mesh_.positions[edge_from(mesh_, loop[k])] - centroid).squaredNorm();
          if (d > far) {
            far = d;
            start = k;
          }
        }
        for (int j = 0; j < want; ++j) {
          double target = cum[start] + total * j / want;
          if (target >= total) target -= total;
          int k = static_cast<int>(std::lower_bound(cum.begin(), cum.end() - 1, target) - cum.begin());
          k = std::clamp(k, 0, n - 1);
          while (chosen.count(k)) k = (k + 1) % n;
          chosen.insert(k);
        }
      }
      for (int k : chosen) corner_[edge_from(mesh_, loop[k])] = 1;
      out_.inserted_corners += static_cast<int>(chosen.size());
      changed = true;
    }
    return changed;
  }

  // Splits loops into arcs; inserts corners on self-loop and duplicated arcs. Returns true if a
  // corner was inserted (arcs must be rebuilt).
  bool build_arcs() {
    arcs_.clear();
    arc_of_.assign(topo_.opposite.size(), -1);
    arc_dir_.assign(topo_.opposite.size(), 0);
    for (const auto& loop : a_.loops) {
      const int n = static_cast<int>(loop.size());
      int first = -1;
      for (int k = 0; k < n && first < 0; ++k)
        if (corner_[edge_from(mesh_, loop[k])]) first = k;
      if (first < 0) return true; // cannot happen after insert_loop_corners
      for (int k0 = first; k0 < first + n;) {
        int k1 = k0 + 1;
        while (k1 < first + n && !corner_[edge_from(mesh_, loop[k1 % n])]) ++k1;
        const int h0 = loop[k0 % n];
        const int o = topo_.opposite[h0];
        if (o >= 0 && arc_of_[o] >= 0) {
          for (int k = k0; k < k1; ++k) {
            const int h = loop[k % n];
            const int oh = topo_.opposite[h];
            arc_of_[h] = oh >= 0 ? arc_of_[oh] : -1;
            arc_dir_[h] = 1;
          }
        } else {
          Arc arc;
          for (int k = k0; k < k1; ++k) {
            const int h = loop[k % n];
            arc.halfedges.push_back(h);
            arc.path.push_back(edge_from(mesh_, h));
            arc_of_[h] = static_cast<int>(arcs_.size());
            arc_dir_[h] = 0;
          }
          arc.path.push_back(internal::edge_to(mesh_, loop[(k1 - 1) % n]));
          arc.sharp = !constrained_.empty() && constrained_[h0];
          arc.boundary = o < 0;
          arcs_.push_back(std::move(arc));
        }
        k0 = k1;
      }
    }
    bool inserted = false;
    // Arcs bent far from their chord (a border round a rounded corner between two regions that
    // meet nowhere else) get a corner at their farthest vertex: faces with such sides give M_H0
    // quads whose points project onto the wrong side of the bend and fold.
    if (opt_.max_arc_bend > 0 || opt_.max_feature_bend > 0)
      for (const Arc& arc : arcs_) {
        const auto& p = arc.path;
        if (p.size() < 3 || p.front() == p.back()) continue;
        const Vec3 p0 = mesh_.positions[p.front()], d = mesh_.positions[p.back()] - p0;
        const double dd = d.squaredNorm();
        double path_len = 0;
        for (std::size_t k = 1; k < p.size(); ++k)
          path_len += (mesh_.positions[p[k]] - mesh_.positions[p[k - 1]]).norm();
        double far = 0;
        int far_k = -1;
        for (std::size_t k = 1; k + 1 < p.size(); ++k) {
          const Vec3 q = mesh_.positions[p[k]] - p0;
          const double t = dd > 0 ? std::clamp(q.dot(d) / dd, 0.0, 1.0) : 0.0;
          const double dist = (q - t * d).norm();
          if (dist > far) {
            far = dist;
            far_k = static_cast<int>(k);
          }
        }
        // jaggedness of a couple of input edges is no bend
        const bool feature = arc.sharp && !arc.boundary && opt_.max_feature_bend > 0;
        const double jag = feature ? 0.0 : 2.0 * path_len / static_cast<double>(p.size() - 1);
        const double bend = feature ? opt_.max_feature_bend : opt_.max_arc_bend;
        if (!(bend > 0)) continue;
        if (far_k > 0 && far > bend * std::sqrt(dd) && far > jag) {
          corner_[p[far_k]] = 1;
          ++out_.inserted_corners;
          inserted = true;
        }
      }
    if (inserted) return true;
    std::map<std::uint64_t, std::vector<int>> by_pair;
    for (int e = 0; e < static_cast<int>(arcs_.size()); ++e) {
      const auto& p = arcs_[e].path;
      if (p.front() == p.back()) {
        const int n = static_cast<int>(p.size()) - 1; // edges
        if (n >= 3) {
          const int first = sharpest_turn(p, std::max(1, n / 6), std::max(1, n / 2 - 1));
          const int second = sharpest_turn(p, std::max(first + 1, n / 2 + 1), std::max(first + 1, (5 * n) / 6));
          corner_[p[first]] = 1;
          corner_[p[std::min(second, n - 1)]] = 1;
          out_.inserted_corners += 2;
          inserted = true;
        }
        continue;
      }
      by_pair[edge_key(p.front(), p.back())].push_back(e);
    }
    for (auto& [key, list] : by_pair) {
      if (list.size() < 2) continue;
      // keep the shortest (in edges; ties: lowest id), split the others at their middle vertex
      std::stable_sort(list.begin(), list.end(),
                       [&](int x, int y) { return arcs_[x].path.size() < arcs_[y].path.size(); });
      for (std::size_t i = 1; i < list.size(); ++i) {
        const auto& p = arcs_[list[i]].path;
        if (p.size() >= 3) {
          const int last = static_cast<int>(p.size()) - 2;
          corner_[p[sharpest_turn(p, std::max(1, last / 4), std::max(1, (3 * last + 3) / 4))]] = 1;
          ++out_.inserted_corners;
          inserted = true;
        }
      }
    }
    return inserted;
  }

  // The vertex of path[lo .. hi] (inner vertices) where the path turns most, seen over a window of
  // an eighth of its length on each side (ties: the one nearest the middle of the range): a corner
  // inserted on a straight stretch of a border would be a straight angle of both its faces, a
  // quad of zero area in M_H0.
  int sharpest_turn(const std::vector<int>& path, int lo, int hi) const {
    const int last = static_cast<int>(path.size()) - 1;
    lo = std::clamp(lo, 1, std::max(1, last - 1));
    hi = std::clamp(hi, lo, std::max(1, last - 1));
    std::vector<double> cum(path.size(), 0.0);
    for (int k = 1; k <= last; ++k) cum[k] = cum[k - 1] + (mesh_.positions[path[k]] - mesh_.positions[path[k - 1]]).norm();
    const double window = cum[last] / 8;
    auto point_at = [&](double s) {
      s = std::clamp(s, 0.0, cum[last]);
      const int k = std::clamp(static_cast<int>(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin()), 1, last);
      const double len = cum[k] - cum[k - 1];
      const double t = len > 0 ? (s - cum[k - 1]) / len : 0.0;
      return Vec3((1 - t) * mesh_.positions[path[k - 1]] + t * mesh_.positions[path[k]]);
    };
    int best = (lo + hi) / 2;
    double best_turn = -1, best_off = 0;
    for (int k = lo; k <= hi; ++k) {
      const Vec3 p = mesh_.positions[path[k]];
      const Vec3 u = p - point_at(cum[k] - window), w = point_at(cum[k] + window) - p;
      const double c = u.norm() * w.norm();
      const double turn = c > 0 ? std::acos(std::clamp(u.dot(w) / c, -1.0, 1.0)) : 0.0;
      const double off = std::abs(k - 0.5 * (lo + hi));
      if (turn > best_turn + 1e-9 || (std::abs(turn - best_turn) <= 1e-9 && off < best_off)) {
        best_turn = turn;
        best_off = off;
        best = k;
      }
    }
    return best;
  }

  void assemble() {
    // vertices: corners in input-vertex order
    std::vector<int> index(mesh_.positions.size(), -1);
    for (int v = 0; v < static_cast<int>(corner_.size()); ++v)
      if (corner_[v]) {
        index[v] = static_cast<int>(out_.vertex_input.size());
        out_.vertex_input.push_back(v);
      }
    faces_.assign(part_.n_regions, {});
    face_arcs_.assign(part_.n_regions, {});
    for (int r = 0; r < part_.n_regions; ++r) {
      const auto& loop = a_.loops[a_.region_loops[r][0]];
      const int n = static_cast<int>(loop.size());
      int first = 0;
      while (!corner_[edge_from(mesh_, loop[first])]) ++first;
      for (int k = 0; k < n; ++k) {
        const int h = loop[(first + k) % n];
        if (!corner_[edge_from(mesh_, h)]) continue;
        faces_[r].push_back(index[edge_from(mesh_, h)]);
        face_arcs_[r].push_back(arc_of_[h]);
      }
    }
    edges_.resize(arcs_.size());
    for (std::size_t e = 0; e < arcs_.size(); ++e)
      edges_[e] = {index[arcs_[e].path.front()], index[arcs_[e].path.back()]};
    positions_.resize(out_.vertex_input.size());
    for (std::size_t i = 0; i < positions_.size(); ++i) positions_[i] = mesh_.positions[out_.vertex_input[i]];
    alive_.assign(positions_.size(), 1);
    edge_alive_.assign(arcs_.size(), 1);
  }

  // §3.4 / §6: collapse short edges almost collinear with an adjacent edge, if no face degenerates.
  void collapse() {
    tagged_.assign(positions_.size(), 0);
    for (std::size_t e = 0; e < arcs_.size(); ++e)
      if (arcs_[e].sharp) tagged_[edges_[e][0]] = tagged_[edges_[e][1]] = 1;
    const double cos_lim = std::cos(opt_.collinear_angle_deg * M_PI / 180.0);
    // faces around each edge
    std::vector<std::vector<int>> edge_faces(arcs_.size());
    for (int f = 0; f < static_cast<int>(faces_.size()); ++f)
      for (int e : face_arcs_[f]) edge_faces[e].push_back(f);
    auto face_mean = [&](int f) {
      double s = 0;
      const int m = static_cast<int>(faces_[f].size());
      for (int i = 0; i < m; ++i) s += (positions_[faces_[f][(i + 1) % m]] - positions_[faces_[f][i]]).norm();
      return s / std::max(m, 1);
    };
    const double cos_straight = std::cos(opt_.straight_angle_deg * M_PI / 180.0);
    // vertex -> incident edges (kept up to date)
    std::vector<std::vector<int>> vedges(positions_.size());
    for (int e = 0; e < static_cast<int>(arcs_.size()); ++e) {
      vedges[edges_[e][0]].push_back(e);
      vedges[edges_[e][1]].push_back(e);
    }
    // best continuation at x of edge e (towards y): max over other edges of -cos(angle)
    auto straightness = [&](int e, int x) {
      const int y = edges_[e][0] == x ? edges_[e][1] : edges_[e][0];
      const Vec3 d = (positions_[y] - positions_[x]).normalized();
      double best = -2;
      for (int e2 : vedges[x]) {
        if (e2 == e || !edge_alive_[e2]) continue;
        const int w = edges_[e2][0] == x ? edges_[e2][1] : edges_[e2][0];
        best = std::max(best, -d.dot((positions_[w] - positions_[x]).normalized()));
      }
      return best;
    };
    // candidate order: shortest relative length first (deterministic)
    std::vector<std::pair<double, int>> cand;
    // an edge along a feature curve (triangles on both sides) collapses only along the curve
    auto feature_arc = [&](int e) { return arcs_[e].sharp && !arcs_[e].boundary; };
    for (int e = 0; e < static_cast<int>(arcs_.size()); ++e) {
      if (arcs_[e].sharp && !(opt_.collapse_along_curves && feature_arc(e))) continue;
      const double len = (positions_[edges_[e][0]] - positions_[edges_[e][1]]).norm();
      double ref = 0;
      for (int f : edge_faces[e]) ref += face_mean(f);
      ref /= std::max<std::size_t>(edge_faces[e].size(), 1);
      const double ratio = arcs_[e].sharp ? opt_.curve_collapse_ratio : std::max(opt_.collapse_ratio, opt_.straight_ratio);
      if (len < ratio * ref) cand.push_back({len / std::max(ref, 1e-300), e});
    }
    std::sort(cand.begin(), cand.end());
    std::vector<std::vector<int>> vfaces(positions_.size());
    for (int f = 0; f < static_cast<int>(faces_.size()); ++f)
      for (int v : faces_[f]) vfaces[v].push_back(f);
    for (const auto& [rel, e] : cand) {
      if (!edge_alive_[e]) continue;
      const int a = edges_[e][0], b = edges_[e][1];
      if (a == b || !alive_[a] || !alive_[b]) continue;
      // gone = the endpoint where e continues (most) straight; it must not be tagged
      int gone = -1;
      double best_s = -2;
      for (int x : {a, b}) {
        double st = -2;
        if (arcs_[e].sharp) {
          // x must be an interior point of its curve: its only other constraint edge is a
          // feature edge, and e continues into that one (not into a region border)
          int other = -1, n_sharp = 0;
          for (int e2 : vedges[x])
            if (e2 != e && edge_alive_[e2] && arcs_[e2].sharp) {
              ++n_sharp;
              other = e2;
            }
          if (n_sharp != 1 || !feature_arc(other)) continue;
          const int y = edges_[e][0] == x ? edges_[e][1] : edges_[e][0];
          const int w = edges_[other][0] == x ? edges_[other][1] : edges_[other][0];
          st = -(positions_[y] - positions_[x]).normalized().dot((positions_[w] - positions_[x]).normalized());
        } else {
          if (tagged_[x]) continue;
          st = straightness(e, x);
        }
        const bool ok_x = arcs_[e].sharp ? st >= cos_lim && rel < opt_.curve_collapse_ratio
                                         : (st >= cos_lim && rel < opt_.collapse_ratio) ||
                                               (st >= cos_straight && rel < opt_.straight_ratio);
        if (ok_x && st > best_s) {
          best_s = st;
          gone = x;
        }
      }
      if (gone < 0) continue;
      const int keep = gone == a ? b : a;
      // faces on the edge keep >= 3 corners (>= 4 along a curve: a face there that would become
      // a triangle had a straight angle at one end of e and a sharp one at the other, and its
      // triangle's three quads folded: on anchor_cad, --feature-angle 40, one flipped face at the
      // finest level); link condition: common neighbours of a and b are only the opposite corners
      // of the faces on e
      bool ok = true;
      for (int f : edge_faces[e])
        if (faces_[f].size() <= (arcs_[e].sharp ? 4u : 3u)) ok = false;
      if (!ok) continue;
      std::set<int> na, nb;
      for (int e2 : vedges[a])
        if (edge_alive_[e2] && e2 != e) na.insert(edges_[e2][0] == a ? edges_[e2][1] : edges_[e2][0]);
      for (int e2 : vedges[b])
        if (edge_alive_[e2] && e2 != e) nb.insert(edges_[e2][0] == b ? edges_[e2][1] : edges_[e2][0]);
      for (int w : na)
        if (nb.count(w)) ok = false; // would create a duplicate edge
      // a vertex shared by two faces that are not on e would make a face visit `keep` twice
      for (int f : vfaces[gone])
        if (std::find(edge_faces[e].begin(), edge_faces[e].end(), f) == edge_faces[e].end() &&
            std::find(faces_[f].begin(), faces_[f].end(), keep) != faces_[f].end())
          ok = false;
      if (!ok) continue;
      std::vector<int> epath = arcs_[e].path; // from input vertex of edges_[e][0] to edges_[e][1]
      if (edges_[e][0] != gone) std::reverse(epath.begin(), epath.end()); // now gone -> keep
      // the joined borders stay close to their new chords
      for (int e2 : vedges[gone]) {
        if (e2 == e || !edge_alive_[e2] || !ok) continue;
        const Vec3 p0 = mesh_.positions[arcs_[e2].path[edges_[e2][0] == gone ? arcs_[e2].path.size() - 1 : 0]];
        const Vec3 p1 = mesh_.positions[epath.back()];
        const Vec3 d = p1 - p0;
        const double dd = d.squaredNorm();
        // jaggedness of a couple of input edges is no deviation
        double path_len = 0;
        int path_edges = 0;
        for (const std::vector<int>* path : {&arcs_[e2].path, &epath})
          for (std::size_t k = 1; k < path->size(); ++k, ++path_edges)
            path_len += (mesh_.positions[(*path)[k]] - mesh_.positions[(*path)[k - 1]]).norm();
        const double lim = std::max(opt_.max_path_deviation * std::sqrt(dd), 2.0 * path_len / std::max(path_edges, 1));
        for (const std::vector<int>* path : {&arcs_[e2].path, &epath})
          for (int v : *path) {
            const Vec3 q = mesh_.positions[v];
            const double t = dd > 0 ? std::clamp((q - p0).dot(d) / dd, 0.0, 1.0) : 0.0;
            if ((q - (p0 + t * d)).norm() > lim) ok = false;
          }
      }
      if (!ok) continue;
      // do it: faces on e drop `gone`; others rename gone -> keep; edges rename; paths concatenate
      for (int f : vfaces[gone]) {
        auto& fv = faces_[f];
        auto& fa = face_arcs_[f];
        const bool on_e = std::find(fa.begin(), fa.end(), e) != fa.end();
        if (on_e) {
          const int m = static_cast<int>(fv.size());
          int pos = -1;
          for (int i = 0; i < m; ++i)
            if (fa[i] == e) pos = i; // edge from fv[pos] to fv[pos+1]
          const int gi = fv[pos] == gone ? pos : (pos + 1) % m;
          fv.erase(fv.begin() + gi);
          fa.erase(fa.begin() + pos);
          if (gi == 0 && pos == m - 1) std::rotate(fa.begin(), fa.begin() + 1, fa.end());
        } else {
          for (int& v : fv)
            if (v == gone) v = keep;
        }
        if (std::find(vfaces[keep].begin(), vfaces[keep].end(), f) == vfaces[keep].end()) vfaces[keep].push_back(f);
      }
      vfaces[gone].clear();
      for (int e2 : vedges[gone]) {
        if (e2 == e || !edge_alive_[e2]) continue;
        auto& p = arcs_[e2].path;
        if (edges_[e2][0] == gone) { // path starts at gone: prepend keep..gone
          std::vector<int> np(epath.rbegin(), epath.rend());
          np.insert(np.end(), p.begin() + 1, p.end());
          p.swap(np);
          edges_[e2][0] = keep;
        } else { // path ends at gone: append gone..keep
          p.insert(p.end(), epath.begin() + 1, epath.end());
          edges_[e2][1] = keep;
        }
        vedges[keep].push_back(e2);
      }
      vedges[gone].clear();
      edge_alive_[e] = 0;
      alive_[gone] = 0;
      ++out_.collapsed_edges;
    }
  }

  void finish() {
    // compact vertices and edges
    std::vector<int> vmap(positions_.size(), -1);
    std::vector<int> vinput;
    for (std::size_t v = 0; v < positions_.size(); ++v)
      if (alive_[v]) {
        vmap[v] = static_cast<int>(vinput.size());
        vinput.push_back(out_.vertex_input[v]);
      }
    PolyMesh& pm = out_.mesh;
    pm.positions.resize(vinput.size());
    for (std::size_t i = 0; i < vinput.size(); ++i) pm.positions[i] = mesh_.positions[vinput[i]];
    out_.vertex_input = vinput;
    for (const auto& f : faces_) {
      std::vector<int> fv;
      for (int v : f) fv.push_back(vmap[v]);
      pm.add_face(fv);
    }
    out_.vertex_tagged.assign(vinput.size(), 0);
    std::vector<int> sharp_degree(vinput.size(), 0);
    std::vector<std::vector<int>> sharp_edges_at(vinput.size());
    for (std::size_t e = 0; e < arcs_.size(); ++e) {
      if (!edge_alive_[e]) continue;
      const std::array<int, 2> ev{vmap[edges_[e][0]], vmap[edges_[e][1]]};
      out_.edges.push_back(ev);
      out_.edge_paths.push_back(arcs_[e].path);
      out_.edge_sharp.push_back(arcs_[e].sharp ? 1 : 0);
      if (arcs_[e].sharp) {
        pm.sharp_edges.push_back(ev);
        for (int v : ev) {
          out_.vertex_tagged[v] = 1;
          ++sharp_degree[v];
          sharp_edges_at[v].push_back(static_cast<int>(out_.edges.size()) - 1);
        }
      }
    }
    const double cos_turn = std::cos(opt_.sharp_turn_deg * M_PI / 180.0);
    for (int v = 0; v < static_cast<int>(vinput.size()); ++v) {
      if (sharp_degree[v] == 0) continue;
      bool sharp = sharp_degree[v] != 2;
      if (!sharp) {
        // turning angle between the two curves, from their chords
        Vec3 d[2];
        for (int i = 0; i < 2; ++i) {
          const int e = sharp_edges_at[v][i];
          const int w = out_.edges[e][0] == v ? out_.edges[e][1] : out_.edges[e][0];
          d[i] = (pm.positions[w] - pm.positions[v]).normalized();
        }
        // straight continuation: d0 = -d1, turn 0
        if (-d[0].dot(d[1]) < cos_turn) sharp = true;
      }
      if (sharp) pm.sharp_vertices.push_back(v);
    }
  }

  const TriangleMesh& mesh_;
  const MeshTopology& topo_;
  const Partition& part_;
  std::span<const std::uint8_t> constrained_;
  std::vector<std::uint8_t> own_constraints_; // constrained_ without the dangling curves' last stretches
  const CoarseMeshOptions& opt_;
  internal::RegionAnalysis a_;
  std::vector<std::uint8_t> corner_;
  std::vector<Arc> arcs_;
  std::vector<int> arc_of_;
  std::vector<std::uint8_t> arc_dir_;
  std::vector<std::vector<int>> faces_, face_arcs_;
  std::vector<std::array<int, 2>> edges_;
  std::vector<Vec3> positions_;
  std::vector<std::uint8_t> alive_, edge_alive_, tagged_;
  CoarseMesh out_;
};

} // namespace

CoarseMesh extract_coarse_mesh(const TriangleMesh& mesh, const MeshTopology& topology, const Partition& partition,
                               std::span<const std::uint8_t> constrained, const CoarseMeshOptions& options) {
  return Extractor(mesh, topology, partition, constrained, options).run();
}

} // namespace quadparam
