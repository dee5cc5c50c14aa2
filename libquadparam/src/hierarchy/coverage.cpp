// Coverage of the input by the levels of the progressive resampling, Alg. 3 (§4.2), Boier-Martin,
// Rushmeier & Jin, SGP 2004, after the final projection (and on the levels between, after their
// regularization): the input samples (vertices, triangle centroids, points along creased edges)
// that the level bridges pull its nearest free vertices onto the input, and the level faces that
// lie off the input pull their vertex nearest to the input. An addition to the paper's Alg. 3
// (step 7 only puts the finest control points on the input).
#include "hierarchy/coverage.h"

#include "quadparam/metrics/self_intersection.h"
#include "quadparam/metrics/surface_distance.h"

#include "internal/edge_key.h"
#include "internal/flip_rule.h"
#include "internal/spatial_order.h"
#include "internal/triangle_geometry.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <unordered_map>

namespace quadparam::hierarchy_detail {

using internal::edge_key;

namespace {

// Median length of the mesh's face sides (an interior edge counts twice).
double median_edge_length(const PolyMesh& m) {
  std::vector<double> len;
  len.reserve(m.face_vertices.size());
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) len.push_back((m.positions[fv[i]] - m.positions[fv[(i + 1) % fv.size()]]).norm());
  }
  if (len.empty()) return 0;
  std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
  return len[len.size() / 2];
}

} // namespace

Coverage::Coverage(const InputSurface& input, const CoverageOptions& options)
    : input_(input), options_(options) {
  input_diagonal_ = bounding_box_diagonal(input_.mesh.positions);
  cover_floor_ = options_.distance * input_diagonal_;
}

void Coverage::cover_coarse(const LevelConstraints& constraints, PolyMesh& m, const PolyAdjacency& adj,
                            ResamplingLevelStats& st) {
  // against the level's own edge length: a protrusion the levels above cut under is reached while
  // it is an edge or two away, not many finest-level edges
  if (options_.coarse_edges > 0)
    cover(constraints, m, adj, st, std::max(cover_floor_, options_.coarse_edges * median_edge_length(m)),
          false);
}

void Coverage::cover_final(const LevelConstraints& constraints, PolyMesh& m, const PolyAdjacency& adj,
                           ResamplingLevelStats& st) {
  cover(constraints, m, adj, st, cover_floor_, true);
}

// Coverage of the input by the finest level (after Alg. 3's final projection). Every level vertex
// lies on the input, but the input between them need not lie on the level: a protrusion tip or a
// rim that no vertex reached is bridged. Input samples (vertices and triangle centroids) farther
// than the limit from the level pull the nearest free vertex of the nearest level face that faces
// their way onto themselves; level faces whose fan-triangle centroids are farther than the limit
// from the input pull their vertex nearest to that centroid's closest input point. Farthest first,
// one move per one-ring per pass, no move that folds a face or nearly merges two vertices; a
// vertex that moved keeps its new place. A pull longer than the vertex's mean edge that its faces
// cannot follow goes part of the way (HierarchyOptions::cover_partial) and is taken on later. Each
// pass measures against an Embree scene of the level, built once and refitted after the moves
// (after the first pass, only the samples still uncovered or next to a move are measured).
void Coverage::cover(const LevelConstraints& constraints, PolyMesh& m, const PolyAdjacency& adj,
                     ResamplingLevelStats& st, double limit, bool final_level) {
  if (cover_points_.empty()) {
    cover_points_ = input_.mesh.positions;
    cover_normals_ = input_.vertex_normals;
    const std::vector<Vec3>& pos = input_.mesh.positions;
    for (std::size_t t = 0; t < input_.mesh.triangles.size(); ++t) {
      const auto& tri = input_.mesh.triangles[t];
      cover_points_.push_back((pos[tri[0]] + pos[tri[1]] + pos[tri[2]]) / 3.0);
      cover_normals_.push_back(input_.face_normals[t]);
    }
    cover_base_samples_ = cover_points_.size();
    cover_order_ = internal::spatial_order(cover_points_);
  }
  if (final_level && options_.edge_angle_deg > 0 && cover_points_.size() == cover_base_samples_)
    add_edge_samples(median_edge_length(m), m.n_vertices());
  const std::vector<Vec3>& sample_point = cover_points_;
  const std::vector<Vec3>& sample_normal = cover_normals_;
  const std::vector<std::uint32_t>& sample_order = cover_order_;
  const int n_in = static_cast<int>(final_level ? sample_point.size() : cover_base_samples_);
  const int n_base = static_cast<int>(cover_base_samples_);
  const double edge_limit = std::min(limit, options_.edge_distance * input_diagonal_);
  auto limit_of = [&](int i) { return i < n_base ? limit : edge_limit; };
  const int n_f = m.n_faces();
  std::vector<char> movable(m.n_vertices(), 0);
  for (int v = 0; v < m.n_vertices(); ++v)
    movable[v] = !constraints.fixed[v] && !constraints.on_curve[v] && !adj.boundary[v];
  // A pull moves level vertex v onto input point target; key orders equal distances (input
  // samples first, then level faces, by index), so the result does not depend on thread timing.
  struct Pull {
    double distance = 0;
    int key = -1;
    int v = -1;
    Vec3 target = Vec3::Zero();
  };
  auto nearest_movable = [&](int f, const Vec3& q) {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int v : m.face(f)) {
      const double d = (m.positions[v] - q).squaredNorm();
      if (movable[v] && d < best_d) best_d = d, best = v;
    }
    return best;
  };
  auto fan_centroid = [&](std::span<const int> fv, std::size_t k) { // of fan triangle (0, k, k + 1)
    return Vec3((m.positions[fv[0]] + m.positions[fv[k]] + m.positions[fv[k + 1]]) / 3.0);
  };
  auto faces_near = [&](int f, std::vector<int>& out) { // faces sharing a vertex with f
    out.clear();
    for (int u : m.face(f))
      for (int k = adj.face_offsets[u]; k < adj.face_offsets[u + 1]; ++k) out.push_back(adj.faces[k]);
  };
  std::vector<char> edge_tried(n_in, 0); // edge samples whose pull failed: not measured or tried again
  std::vector<std::pair<int, Vec3>> edge_moves; // vertices pulled onto edge samples, from where
  std::vector<double> sample_d(n_in, 0.0);
  std::vector<int> sample_face(n_in, -1);
  std::vector<int> tri_face, face_tri(n_f + 1, 0); // fan triangle -> face; face -> its first fan triangle
  for (int f = 0; f < n_f; ++f) {
    face_tri[f] = static_cast<int>(tri_face.size());
    for (int k = 2; k < m.face_size(f); ++k) tri_face.push_back(f);
  }
  face_tri[n_f] = static_cast<int>(tri_face.size());
  // nearest level face and distance of the samples that need it: all at first, then those still
  // uncovered or whose nearest face changed. The level's scene (its fan triangles, tri_face's
  // order) is built once and refitted to the moved vertices before each later pass.
  std::unique_ptr<SurfaceQuery> level_query;
  auto measure = [&](const std::vector<char>& face_dirty, bool all) {
    if (!level_query) {
      level_query = std::make_unique<SurfaceQuery>(triangulate(m), SurfaceQuery::Build::refittable);
    } else {
      level_query->update_positions(m.positions);
    }
    const SurfaceQuery& level = *level_query;
    tbb::parallel_for(tbb::blocked_range<int>(0, n_in, 512), [&](const tbb::blocked_range<int>& r) {
      for (int j = r.begin(); j != r.end(); ++j) {
        const int i = static_cast<int>(sample_order[j]); // spatial order: the level's BVH stays in cache
        if (i >= n_in || edge_tried[i]) continue;
        if (!all && !(sample_d[i] > limit_of(i)) && !(sample_face[i] >= 0 && face_dirty[sample_face[i]])) continue;
        // a query bounded by the limit is quick and answers most samples
        ClosestPoint c = level.closest_point(sample_point[i], limit);
        if (!c.found()) c = level.closest_point_near(sample_point[i], limit);
        sample_d[i] = c.found() ? c.distance : 0.0;
        sample_face[i] = c.found() ? tri_face[c.triangle] : -1;
      }
    });
  };
  // the faces around v: largest distance to the input of their fan-triangle centroids, and how
  // many of them face against the input's normal at their centroid's closest point
  struct Bridging {
    double distance = 0;
    int flipped = 0;
    std::uint64_t flipped_mask = 0; // which of the first 64 faces around v
  };
  auto bridging = [&](int v) {
    Bridging b;
    for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) {
      const int f = adj.faces[k];
      const auto fv = m.face(f);
      if (internal::faces_against_input_at_centroid(fv, m.positions, input_.query, input_.mesh, input_.vertex_normals,
                                                    input_.face_normals)) {
        ++b.flipped;
        if (k - adj.face_offsets[v] < 64) b.flipped_mask |= std::uint64_t{1} << (k - adj.face_offsets[v]);
      }
      for (std::size_t j = 1; j + 1 < fv.size(); ++j) {
        const ClosestPoint q = input_.query.closest_point_near(fan_centroid(fv, j));
        if (q.found()) b.distance = std::max(b.distance, q.distance);
      }
    }
    return b;
  };
  // Whether an edge or diagonal from v (at its new place) to the other corners of its faces crosses a
  // fan triangle of the level (candidates from the scene of the last measure, the crossing tested at
  // the current positions, as count_self_intersections tests it) that shares no vertex with that
  // face: the move would make the level cut itself.
  auto shares_vertex = [&](int f, int g) {
    for (int a : m.face(f))
      for (int b : m.face(g))
        if (a == b) return true;
    return false;
  };
  std::vector<Ray> segs;
  std::vector<int> seg_face;
  auto crosses_level = [&](int v, const std::vector<int>& faces) {
    segs.clear();
    seg_face.clear();
    for (int g : faces)
      for (int u : m.face(g)) {
        if (u == v) continue;
        Ray r;
        r.origin = m.positions[v];
        r.dir = m.positions[u] - m.positions[v];
        r.tnear = 0.01;
        r.tfar = 0.99;
        segs.push_back(r);
        seg_face.push_back(g);
      }
    std::atomic<bool> crosses{false};
    level_query->intersect_all(segs, [&](std::size_t i, int t) {
      const int h = tri_face[t];
      if (shares_vertex(seg_face[i], h)) return;
      const auto hv = m.face(h);
      const int k = t - face_tri[h] + 1;
      const Ray& r = segs[i];
      if (internal::segment_crosses_triangle(r.origin + r.tnear * r.dir, r.origin + r.tfar * r.dir, m.positions[hv[0]],
                                             m.positions[hv[k]], m.positions[hv[k + 1]]))
        crosses.store(true, std::memory_order_relaxed);
    });
    return crosses.load();
  };
  std::vector<char> face_dirty(n_f, 1); // faces changed by the last pass (all, at first)
  for (int pass = 0; pass < options_.passes; ++pass) {
    measure(face_dirty, pass == 0);
    std::vector<Pull> pulls(n_in + n_f);
    // input -> level
    tbb::parallel_for(tbb::blocked_range<int>(0, n_in, 512), [&](const tbb::blocked_range<int>& r) {
      std::vector<int> near2;
      for (int i = r.begin(); i != r.end(); ++i) {
        int f = sample_face[i];
        if (f < 0 || !(sample_d[i] > limit_of(i)) || edge_tried[i]) continue;
        const Vec3& q = sample_point[i];
        // the pulled vertex belongs to the nearest face that faces the way the input does there
        // (not the other side of a thin part): the closest face or one around its vertices
        const Vec3& n = sample_normal[i];
        if (!(face_vector_area(m, m.positions, f).dot(n) > 0)) {
          faces_near(f, near2);
          int best = -1;
          double best_d = std::numeric_limits<double>::infinity();
          for (int g : near2) {
            if (!(face_vector_area(m, m.positions, g).dot(n) > 0)) continue;
            for (int w : m.face(g)) {
              const double d = (m.positions[w] - q).squaredNorm();
              if (d < best_d || (d == best_d && g < best)) best_d = d, best = g;
            }
          }
          if (best < 0) continue;
          f = best;
        }
        pulls[i] = {sample_d[i], i, nearest_movable(f, q), q};
      }
    });
    // level -> input: the farthest fan-triangle centroid of each changed face
    tbb::parallel_for(tbb::blocked_range<int>(0, n_f, 512), [&](const tbb::blocked_range<int>& r) {
      for (int f = r.begin(); f != r.end(); ++f) {
        if (!face_dirty[f]) continue;
        const auto fv = m.face(f);
        ClosestPoint far;
        far.distance = -1;
        for (std::size_t k = 1; k + 1 < fv.size(); ++k) {
          const Vec3 c = fan_centroid(fv, k);
          if (input_.query.closest_point(c, limit).found()) continue; // covered
          const ClosestPoint q = input_.query.closest_point_near(c, limit);
          if (q.found() && q.distance > far.distance) far = q;
        }
        if (!far.found() || !(far.distance > limit)) continue;
        pulls[n_in + f] = {far.distance, n_in + f, nearest_movable(f, far.point), far.point};
      }
    });
    pulls.erase(std::remove_if(pulls.begin(), pulls.end(), [](const Pull& p) { return p.v < 0; }), pulls.end());
    if (pulls.empty()) break;
    std::sort(pulls.begin(), pulls.end(), [](const Pull& a, const Pull& b) {
      return a.distance != b.distance ? a.distance > b.distance : a.key < b.key;
    });
    std::vector<char> locked(m.n_vertices(), 0);
    std::fill(face_dirty.begin(), face_dirty.end(), 0);
    std::vector<Vec3> before;
    std::vector<int> before_faces;
    int moved = 0;
    for (const Pull& p : pulls) {
      const int v = p.v;
      if (locked[v]) continue;
      const Vec3 old = m.positions[v];
      double mean_len = 0;
      const int nb0 = adj.neighbour_offsets[v], nb1 = adj.neighbour_offsets[v + 1];
      for (int k = nb0; k < nb1; ++k) mean_len += (m.positions[adj.neighbours[k]] - old).norm();
      mean_len /= std::max(nb1 - nb0, 1);
      before.clear();
      before_faces.clear();
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) {
        before.push_back(face_vector_area(m, m.positions, adj.faces[k]));
        before_faces.push_back(adj.faces[k]);
      }
      // a pull onto an edge sample closes a small gap: it must neither make the level cut itself nor
      // leave its faces farther from the input than they were
      const bool edge_pull = p.key >= n_base && p.key < n_in;
      std::optional<Bridging> bridge_before; // measured once, when a move first gets that far
      // v moved onto target, unless that folds a face, nearly merges two vertices or leaves the faces
      // around v farther from the input than the gap the move closes (gap), or facing against it; and
      // with check_crossing, unless an edge from v then pierces the level (crosses_level)
      auto try_move = [&](const Vec3& target, double gap, bool check_crossing) {
        // an edge sample pulls a vertex that is near it already: farther moves stretch its faces
        if (edge_pull && (target - old).norm() > options_.edge_reach * mean_len) return false;
        // no edge of v may shrink below a tenth of their mean length (two vertices pulled onto one
        // input point would leave zero-area faces)
        for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k)
          for (int u : m.face(adj.faces[k]))
            if (u != v && (m.positions[u] - target).norm() < 0.1 * mean_len) return false;
        if (!bridge_before) bridge_before = bridging(v);
        m.positions[v] = target;
        bool ok = true;
        for (int k = adj.face_offsets[v], j = 0; k < adj.face_offsets[v + 1] && ok; ++k, ++j)
          {
            // folded, or shrunk to a sliver (options_.min_face_fill)
            const Vec3 a_now = face_vector_area(m, m.positions, adj.faces[k]);
            if (!(a_now.dot(before[j]) > 0)) {
              ok = false;
            } else if (options_.min_face_fill > 0 && a_now.squaredNorm() < before[j].squaredNorm()) {
              const auto fv = m.face(adj.faces[k]);
              double quarter = 0; // a quarter of the perimeter: the side of the square with that perimeter
              for (std::size_t i = 0; i < fv.size(); ++i) quarter += (m.positions[fv[i]] - m.positions[fv[(i + 1) % fv.size()]]).norm();
              quarter /= 4;
              if (a_now.norm() < options_.min_face_fill * quarter * quarter) ok = false;
            }
          }
        if (ok && check_crossing && level_query && crosses_level(v, before_faces)) ok = false;
        if (ok) {
          const Bridging after = bridging(v);
          const double allowed = edge_pull ? std::max(bridge_before->distance, edge_limit)
                                           : std::max({gap, bridge_before->distance, limit});
          if (after.distance > allowed || after.flipped > bridge_before->flipped ||
              (edge_pull && (after.flipped_mask & ~bridge_before->flipped_mask) != 0))
            ok = false;
        }
        if (!ok) m.positions[v] = old;
        return ok;
      };
      // A pull longer than v's mean edge that the faces around v cannot follow (a tip several level
      // edges beyond them) goes half or a quarter of the way instead, onto the input near that point
      // of the chord, on a face oriented like v's faces: when no face around v then folds, cuts
      // through the level or lies farther from the input than before, v moves there and stays free,
      // and a later pass pulls it on from its new place.
      const bool full = try_move(p.target, p.distance, edge_pull);
      bool part = false;
      if (!full && options_.partial && p.distance > mean_len) {
        Vec3 around = Vec3::Zero(); // the faces around v, summed
        for (const Vec3& a : before) around += a;
        for (const double f : {0.5, 0.25}) {
          const Vec3 mid = old + f * (p.target - old);
          const ClosestPoint c = input_.query.closest_point_near(mid);
          if (!c.found() || (c.point - mid).norm() > 0.5 * f * (p.target - old).norm()) continue;
          if (!(input_.face_normals[c.triangle].dot(around) > 0)) continue;
          if ((part = try_move(c.point, 0.0, true))) break;
        }
      }
      if (!full && !part) {
        if (edge_pull) edge_tried[p.key] = 1;
        continue;
      }
      if (edge_pull) edge_moves.emplace_back(v, old);
      locked[v] = 1;
      if (full) movable[v] = 0; // it covers its target from now on
      for (int k = nb0; k < nb1; ++k) locked[adj.neighbours[k]] = 1;
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) face_dirty[adj.faces[k]] = 1;
      ++moved;
    }
    st.covered += moved;
    if (moved == 0) break;
  }
  // Pulls onto edge samples test only the edges from the moved vertex for crossings: where the
  // level now cuts itself at the faces around such a vertex, it goes back to where it was (on the
  // input too), latest moves first, unless that folds a face around it.
  // Measured on the faces within two rings of those vertices (a local copy of the level).
  std::vector<int> local_faces;
  if (!edge_moves.empty()) {
    std::vector<char> in_ring(m.n_faces(), 0), near_vertex(m.n_vertices(), 0);
    for (const auto& [v, from] : edge_moves)
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k)
        for (int u : m.face(adj.faces[k])) near_vertex[u] = 1;
    for (int v = 0; v < m.n_vertices(); ++v)
      if (near_vertex[v])
        for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) in_ring[adj.faces[k]] = 1;
    for (int f = 0; f < m.n_faces(); ++f)
      if (in_ring[f]) local_faces.push_back(f);
  }
  std::vector<char> cut_face(m.n_faces(), 0);
  for (int round = 0; round < 3 && !edge_moves.empty(); ++round) {
    PolyMesh local;
    local.positions = m.positions;
    for (int f : local_faces) local.add_face(m.face(f));
    const SelfIntersections si = count_self_intersections(local);
    if (si.faces == 0) break;
    for (std::size_t i = 0; i < local_faces.size(); ++i) cut_face[local_faces[i]] = si.intersecting[i];
    int reverted = 0;
    for (auto it = edge_moves.rbegin(); it != edge_moves.rend(); ++it) {
      const int v = it->first;
      bool cut = false;
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1] && !cut; ++k) cut = cut_face[adj.faces[k]] != 0;
      if (!cut || m.positions[v] == it->second) continue;
      std::vector<Vec3> now;
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) now.push_back(face_vector_area(m, m.positions, adj.faces[k]));
      const Vec3 moved_to = m.positions[v];
      m.positions[v] = it->second;
      bool ok = true;
      for (int k = adj.face_offsets[v], j = 0; k < adj.face_offsets[v + 1] && ok; ++k, ++j)
        ok = face_vector_area(m, m.positions, adj.faces[k]).dot(now[j]) > 0;
      if (!ok) {
        m.positions[v] = moved_to;
        continue;
      }
      ++reverted;
    }
    st.covered -= reverted;
    if (reverted == 0) break;
  }
}

// Points along the input's creased edges (dihedral angle at least cover_edge_angle_deg, at least
// cover_edge_min_length spacings long), one per spacing (the finest level's median edge; wider
// where they would outnumber max_samples, the level's vertices), for the finest level's
// cover(): where an input edge runs between level vertices, the level's faces cut under a convex
// edge and bridge a concave one (a coarse polyhedron loses volume so); its samples pull the
// nearest vertices onto the edge. Their normal is the mean of the two faces'.
void Coverage::add_edge_samples(double spacing, long long max_samples) {
  if (!(spacing > 0)) return;
  const double cos_min = std::cos(options_.edge_angle_deg * M_PI / 180.0);
  const double min_len = options_.edge_min_length * spacing;
  // the long edges first (few on a scan; the input's topology is not needed for the rest), each
  // by its two corners
  std::unordered_map<std::uint64_t, std::array<int, 2>> long_edges;
  const int n_tri = static_cast<int>(input_.mesh.triangles.size());
  for (int t = 0; t < n_tri; ++t) {
    const auto& tri = input_.mesh.triangles[t];
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = tri[i], b = tri[(i + 1) % 3];
      if (!((input_.mesh.positions[b] - input_.mesh.positions[a]).norm() >= min_len)) continue;
      const std::uint64_t key = edge_key(static_cast<int>(a), static_cast<int>(b));
      auto [it, added] = long_edges.try_emplace(key, std::array<int, 2>{3 * t + i, -1});
      if (!added) it->second[1] = it->second[1] == -1 ? 3 * t + i : -2; // a third face: not manifold
    }
  }
  std::vector<std::array<int, 2>> pairs;
  for (const auto& [key, c] : long_edges)
    if (c[1] >= 0) pairs.push_back({std::min(c[0], c[1]), std::max(c[0], c[1])});
  std::sort(pairs.begin(), pairs.end()); // the map's order is not deterministic
  // the creased ones among them, with their sample counts
  struct Edge {
    Vec3 a, b, normal;
    long long n = 0;
  };
  std::vector<Edge> edges;
  long long total = 0;
  for (const auto& [c, o] : pairs) {
    const int t = c / 3, u = o / 3;
    const Vec3& na = input_.face_normals[t];
    const Vec3& nb = input_.face_normals[u];
    if (!(na.dot(nb) <= cos_min)) continue;
    const auto& tri = input_.mesh.triangles[t];
    Edge e;
    e.a = input_.mesh.positions[tri[c % 3]]; // corner c starts the edge
    e.b = input_.mesh.positions[tri[(c + 1) % 3]];
    const double n = std::floor((e.b - e.a).norm() / spacing);
    if (!(n >= options_.edge_min_length)) continue;
    e.n = static_cast<long long>(std::min(n, 1e9));
    e.normal = na + nb;
    e.normal = e.normal.norm() > 0 ? Vec3(e.normal.normalized()) : na;
    edges.push_back(e);
    total += e.n - 1;
  }
  // at most max_samples in all (a level with many tiny edges has a tiny median edge): wider
  // spacing where there would be more
  const double widen = total > max_samples ? static_cast<double>(total) / max_samples : 1.0;
  const std::size_t n0 = cover_points_.size();
  for (const Edge& e : edges) {
    const long long n = widen > 1 ? static_cast<long long>(std::floor(e.n / widen)) : e.n;
    for (long long j = 1; j < n; ++j) {
      cover_points_.push_back(e.a + (e.b - e.a) * (static_cast<double>(j) / n));
      cover_normals_.push_back(e.normal);
    }
  }
  if (cover_points_.size() > n0) cover_order_ = internal::spatial_order(cover_points_);
}

} // namespace quadparam::hierarchy_detail
