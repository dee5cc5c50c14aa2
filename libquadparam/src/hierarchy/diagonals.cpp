// The diagonal of each finest quad as written (§6, output; diagonals.h). Boier-Martin, Rushmeier &
// Jin, SGP 2004 fit the hierarchy as a subdivision surface (§4.2) and leave its control meshes'
// triangulation to the renderer; the level files here are read as polygons fan-split from their
// first corner, so the first corner decides which diagonal a reader splits along.
#include "hierarchy/diagonals.h"

#include "internal/edge_key.h"
#include "internal/flip_rule.h"
#include "internal/triangle_geometry.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

namespace quadparam::hierarchy_detail {

namespace {

// Triangles of face f fanned from corner s (positions p) that face against the input as judged.
int fan_against(const internal::FlipJudge& judge, const PolyMesh& m,
                const std::vector<Vec3>& p, int f, int s, double min_area) {
  const auto fv = m.face(f);
  const int n = static_cast<int>(fv.size());
  // a sliver (twice its area below 1e-5 of the face's squared mean edge: three corners on a crease
  // line) counts as against: its orientation is the rounding's, and the file's 9 digits decide it
  double edges = 0;
  for (int k = 0; k < n; ++k) edges += (p[fv[(k + 1) % n]] - p[fv[k]]).norm();
  const double sliver = 1e-5 * (edges / n) * (edges / n);
  int against = 0;
  for (int k = 1; k + 1 < n; ++k) {
    const Vec3 &a = p[fv[s]], &b = p[fv[(s + k) % n]], &c = p[fv[(s + k + 1) % n]];
    against += (b - a).cross(c - a).norm() < sliver || judge.triangle(a, b, c, min_area) == 1;
  }
  return against;
}

} // namespace

int best_fan_against(const internal::FlipJudge& judge, const PolyMesh& m,
                     const std::vector<Vec3>& p, int f, double min_area) {
  const int a0 = fan_against(judge, m, p, f, 0, min_area);
  if (a0 == 0 || m.face_size(f) != 4) return a0;
  return std::min(a0, fan_against(judge, m, p, f, 1, min_area));
}

namespace {

// Squared distance from point q to the faces around v (positions p), each split along either
// diagonal: the gap the fold repair bounds (the input where v was, on it, against the faces moved).
double gap_to_faces2(const PolyMesh& m, const PolyAdjacency& adj, const std::vector<Vec3>& p, int v, const Vec3& q) {
  double gap2 = std::numeric_limits<double>::infinity();
  for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) {
    const auto fv = m.face(adj.faces[k]);
    const std::size_t n = fv.size();
    for (std::size_t i = 1; i + 1 < n; ++i)
      gap2 = std::min({gap2, internal::point_triangle_d2(q, p[fv[0]], p[fv[i]], p[fv[i + 1]]),
                       internal::point_triangle_d2(q, p[fv[i]], p[fv[i + 1]], p[fv[(i + 2) % n]])});
  }
  return gap2;
}

// The input where v was (old, on it) lies within max_gap of v's mean edge of the faces around v.
bool keeps_input_near(const PolyMesh& m, const PolyAdjacency& adj, const std::vector<Vec3>& p, int v,
                      const Vec3& old, double max_gap) {
  const int b = adj.neighbour_offsets[v], e = adj.neighbour_offsets[v + 1];
  if (e == b) return true;
  double mean_edge = 0;
  for (int k = b; k < e; ++k) mean_edge += (p[adj.neighbours[k]] - p[v]).norm();
  return gap_to_faces2(m, adj, p, v, old) <= std::pow(max_gap * mean_edge / (e - b), 2);
}

// Folds that no single vertex move opens (two corners must move together): the free vertices
// within two rings of each face still folded are relaxed together, a few Jacobi steps of each to
// the input point closest to its neighbours' centroid; the step with the fewest triangles against
// the input on the faces around them is kept when it has fewer than before and every vertex's old
// place stays within max_gap of its faces. Faces in increasing order; the work is bounded by twice
// the level's vertices (a model folded everywhere is left to the domain). against[f]: face f's
// triangles against the input at p (best_fan_against()), kept so for the faces moved.
void relax_fold_patches(const internal::FlipJudge& judge, const PolyMesh& m, const PolyAdjacency& adj,
                        const std::function<bool(int)>& movable, const std::function<bool(int, int)>& allows,
                        double max_gap, double min_area, std::vector<Vec3>& p, std::vector<char>& moved,
                        std::vector<int>& against) {
  constexpr int steps = 6;
  const int nf = m.n_faces();
  std::vector<int> left;
  for (int f = 0; f < nf; ++f)
    if (against[f] > 0) left.push_back(f);
  long long budget = 2LL * m.n_vertices();
  std::vector<int> mark(m.n_vertices(), -1), face_mark(nf, -1);
  for (int f0 : left) {
    if (budget <= 0) break;
    if (against[f0] == 0) continue; // opened by a patch before
    std::vector<int> patch;
    for (int v : m.face(f0))
      if (mark[v] != f0) mark[v] = f0, patch.push_back(v);
    for (int ring = 0; ring < 2; ++ring)
      for (std::size_t i = 0, n = patch.size(); i < n; ++i)
        for (int k = adj.neighbour_offsets[patch[i]]; k < adj.neighbour_offsets[patch[i] + 1]; ++k) {
          const int u = adj.neighbours[k];
          if (mark[u] != f0) mark[u] = f0, patch.push_back(u);
        }
    std::vector<int> faces;
    for (int v : patch)
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k)
        if (face_mark[adj.faces[k]] != f0) face_mark[adj.faces[k]] = f0, faces.push_back(adj.faces[k]);
    patch.erase(std::remove_if(patch.begin(), patch.end(), [&](int v) { return !movable(v); }), patch.end());
    if (patch.empty()) continue;
    std::sort(patch.begin(), patch.end());
    budget -= static_cast<long long>(patch.size()) * steps;
    const auto against_around = [&] {
      int sum = 0;
      for (int f : faces) sum += best_fan_against(judge, m, p, f, min_area);
      return sum;
    };
    int before = 0;
    for (int f : faces) before += against[f];
    std::vector<Vec3> start(patch.size()), best(patch.size()), next(patch.size());
    for (std::size_t i = 0; i < patch.size(); ++i) start[i] = p[patch[i]];
    int best_sum = before;
    bool improved = false;
    for (int step = 0; step < steps; ++step) {
      for (std::size_t i = 0; i < patch.size(); ++i) {
        const int v = patch[i];
        const int b = adj.neighbour_offsets[v], e = adj.neighbour_offsets[v + 1];
        next[i] = p[v];
        if (e == b) continue;
        Vec3 c = Vec3::Zero();
        for (int k = b; k < e; ++k) c += p[adj.neighbours[k]];
        const ClosestPoint q = judge.query().closest_point_near(c / static_cast<double>(e - b));
        if (q.found() && allows(v, q.triangle)) next[i] = q.point;
      }
      for (std::size_t i = 0; i < patch.size(); ++i) p[patch[i]] = next[i];
      const int sum = against_around();
      if (sum >= best_sum) continue;
      bool near = true;
      for (std::size_t i = 0; i < patch.size() && near; ++i)
        near = keeps_input_near(m, adj, p, patch[i], start[i], max_gap);
      if (!near) continue;
      best_sum = sum;
      improved = true;
      for (std::size_t i = 0; i < patch.size(); ++i) best[i] = p[patch[i]];
    }
    for (std::size_t i = 0; i < patch.size(); ++i) {
      p[patch[i]] = improved ? best[i] : start[i];
      if (improved && p[patch[i]] != m.positions[patch[i]]) moved[patch[i]] = 1;
    }
    if (improved)
      for (int f : faces) against[f] = best_fan_against(judge, m, p, f, min_area);
  }
}

} // namespace

std::vector<std::uint8_t> choose_fan_starts(const internal::FlipJudge& judge,
                                            const PolyMesh& m) {
  std::vector<std::uint8_t> start(m.n_faces(), 0);
  const double min_area = internal::degenerate_area(m.positions);
  tbb::parallel_for(tbb::blocked_range<int>(0, m.n_faces(), 512), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f != r.end(); ++f) {
      if (m.face_size(f) != 4) continue;
      // the fan from corner s: (s, s+1, s+2), (s, s+2, s+3); corner 1 only where corner 0's turns
      const int a0 = fan_against(judge, m, m.positions, f, 0, min_area);
      if (a0 > 0 && fan_against(judge, m, m.positions, f, 1, min_area) < a0) start[f] = 1;
    }
  });
  // A diagonal that is an edge of the mesh (the two faces of an interior valence-2 vertex share it)
  // or another face's diagonal would give an edge of more than two triangles: such a face keeps
  // corner 0 (as subdivided).
  if (std::find(start.begin(), start.end(), std::uint8_t{1}) == start.end()) return start;
  std::vector<std::uint64_t> keys;
  keys.reserve(m.face_vertices.size());
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) keys.push_back(internal::edge_key(fv[i], fv[(i + 1) % fv.size()]));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  auto diagonal = [&](int f) {
    const auto fv = m.face(f);
    return start[f] ? internal::edge_key(fv[1], fv[3]) : internal::edge_key(fv[0], fv[2]);
  };
  for (int f = 0; f < m.n_faces(); ++f)
    if (m.face_size(f) == 4) keys.push_back(diagonal(f));
  std::sort(keys.begin(), keys.end());
  for (int f = 0; f < m.n_faces(); ++f) {
    if (!start[f]) continue;
    const auto range = std::equal_range(keys.begin(), keys.end(), diagonal(f));
    if (range.second - range.first > 1) start[f] = 0;
  }
  return start;
}

void apply_fan_starts(PolyMesh& m, const std::vector<std::uint8_t>& start) {
  if (start.empty()) return;
  if (static_cast<int>(start.size()) != m.n_faces()) throw std::invalid_argument("apply_fan_starts: one entry per face");
  for (int f = 0; f < m.n_faces(); ++f) {
    const int s = start[f];
    if (s == 0) continue;
    const int n = m.face_size(f);
    if (s >= n) throw std::invalid_argument("apply_fan_starts: start beyond the face's corners");
    auto first = m.face_vertices.begin() + m.face_offsets[f];
    std::rotate(first, first + s, first + n);
  }
}

FoldRepair repair_fan_folds(const internal::FlipJudge& judge, const PolyMesh& m,
                            const PolyAdjacency& adj, const std::function<bool(int)>& movable,
                            const std::function<bool(int, int)>& allows, int passes, double max_gap,
                            bool patches) {
  FoldRepair out;
  const double min_area = internal::degenerate_area(m.positions);
  const int nf = m.n_faces();
  std::vector<int> folded(nf, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 512), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f != r.end(); ++f) folded[f] = best_fan_against(judge, m, m.positions, f, min_area);
  });
  std::vector<int> movers;
  for (int f = 0; f < nf; ++f)
    if (folded[f] > 0) {
      ++out.folded_before;
      for (int v : m.face(f))
        if (movable(v)) movers.push_back(v);
    }
  std::sort(movers.begin(), movers.end());
  movers.erase(std::unique(movers.begin(), movers.end()), movers.end());
  // and their neighbours: a fold at a tip may open only when the ring around it moves
  for (std::size_t i = 0, n = movers.size(); i < n; ++i)
    for (int k = adj.neighbour_offsets[movers[i]]; k < adj.neighbour_offsets[movers[i] + 1]; ++k)
      if (movable(adj.neighbours[k])) movers.push_back(adj.neighbours[k]);
  std::sort(movers.begin(), movers.end());
  movers.erase(std::unique(movers.begin(), movers.end()), movers.end());
  if (movers.empty()) {
    out.folded_after = out.folded_before;
    out.against = std::move(folded);
    return out;
  }
  std::vector<Vec3> p = m.positions;
  std::vector<char> moved(m.n_vertices(), 0);
  auto around = [&](int v) {
    int sum = 0;
    for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k)
      sum += best_fan_against(judge, m, p, adj.faces[k], min_area);
    return sum;
  };
  // one vertex after another (deterministic): to the input point closest to its neighbours'
  // centroid, or halfway there, when that leaves fewer triangles against the input around it
  for (int pass = 0; pass < passes; ++pass) {
    bool any = false;
    for (int v : movers) {
      int before = around(v);
      if (before == 0) continue;
      const int b = adj.neighbour_offsets[v], e = adj.neighbour_offsets[v + 1];
      if (e == b) continue;
      Vec3 c = Vec3::Zero();
      for (int k = b; k < e; ++k) c += p[adj.neighbours[k]];
      c /= static_cast<double>(e - b);
      const Vec3 old = p[v];
      double mean_edge = 0;
      for (int k = b; k < e; ++k) mean_edge += (p[adj.neighbours[k]] - old).norm();
      const double max_gap2 = std::pow(max_gap * mean_edge / (e - b), 2);
      for (const Vec3& target : {c, Vec3(0.5 * (old + c))}) {
        const ClosestPoint q = judge.query().closest_point_near(target);
        if (!q.found() || !allows(v, q.triangle)) continue;
        p[v] = q.point;
        // the input where v was (on it) stays within max_gap of the faces around v
        if (gap_to_faces2(m, adj, p, v, old) > max_gap2) {
          p[v] = old;
          continue;
        }
        const int after = around(v);
        if (after < before) {
          before = after;
          moved[v] = 1;
          any = true;
          break;
        }
        p[v] = old;
      }
    }
    if (!any) break;
  }
  // the faces around the vertices moved judged again: folded[] is the level's count with the moves
  for (int f = 0; f < nf; ++f) {
    bool near = false;
    for (int v : m.face(f)) near = near || moved[v];
    if (near) folded[f] = best_fan_against(judge, m, p, f, min_area);
  }
  if (patches) relax_fold_patches(judge, m, adj, movable, allows, max_gap, min_area, p, moved, folded);
  for (int v = 0; v < m.n_vertices(); ++v)
    if (moved[v]) out.vertices.push_back(v), out.positions.push_back(p[v]);
  out.folded_after = static_cast<int>(std::count_if(folded.begin(), folded.end(), [](int a) { return a > 0; }));
  out.against = std::move(folded);
  return out;
}

} // namespace quadparam::hierarchy_detail
