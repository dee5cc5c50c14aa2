// The LOD chain: surface points of the levels (limit / projected), the kept levels, the coarse LOD
// simplified along chart seams (lod_chain.h).
#include "quadparam/export/lod_chain.h"

#include <tbb/parallel_for.h>

#ifdef QUADPARAM_HAS_MESHOPT
#include <meshoptimizer.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <queue>
#include <tuple>
#include <stdexcept>
#include <unordered_map>

namespace quadparam {

const char* to_string(LodGeometry geometry) {
  switch (geometry) {
  case LodGeometry::control: return "control";
  case LodGeometry::limit: return "limit";
  case LodGeometry::fitted: return "fitted";
  }
  return "?";
}

namespace {

// LodGeometry::fitted: the share of the control point's offset from its limit point added to the
// point on the input. Triangles between surface points cut inside convex parts (spot's M_H0 with its
// vertices on the input: 0.976 of the input's area, Hausdorff 1.36 % of the diagonal); the control
// cage lies outside (1.063, 2.53 %). 0.4 of the way: 1.006 and 0.96 % (decimation of the same count:
// 0.989, 1.01 %); bunny M_H0 1.012, 1.13 % (control points: 1.10, 1.76 %).
constexpr double kChordOffset = 0.4;

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

} // namespace

std::vector<Vec3> limit_positions(const PolyMesh& m) {
  const int nv = m.n_vertices();
  // Faces per edge, and which edges are sharp.
  std::unordered_map<std::uint64_t, int> edge_faces;
  edge_faces.reserve(m.face_vertices.size());
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) ++edge_faces[edge_key(fv[i], fv[(i + 1) % fv.size()])];
  }
  std::unordered_map<std::uint64_t, char> sharp;
  for (const auto& e : m.sharp_edges) sharp[edge_key(e[0], e[1])] = 1;
  std::vector<char> corner(nv, 0);
  for (int v : m.sharp_vertices)
    if (v >= 0 && v < nv) corner[v] = 1;
  // Per vertex: valence (faces), sums of edge neighbours (each edge once per incident face side),
  // opposite points, and the crease / boundary neighbours.
  std::vector<int> faces(nv, 0);
  std::vector<Vec3> sum_e(nv, Vec3::Zero()), sum_f(nv, Vec3::Zero());
  std::vector<int> n_crease(nv, 0);
  std::vector<Vec3> crease_sum(nv, Vec3::Zero());
  std::vector<char> bad(nv, 0);
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto fv = m.face(f);
    const std::size_t n = fv.size();
    Vec3 centroid = Vec3::Zero();
    for (int v : fv) centroid += m.positions[v];
    centroid /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int v = fv[i], next = fv[(i + 1) % n], prev = fv[(i + n - 1) % n];
      ++faces[v];
      sum_e[v] += 0.5 * (m.positions[next] + m.positions[prev]);
      sum_f[v] += n == 4 ? m.positions[fv[(i + 2) % 4]] : centroid;
      // The edge (v, next) seen from this face: a boundary edge (one face) or a sharp edge counts
      // once for each endpoint (sharp interior edges are seen from two faces: count on one side).
      const std::uint64_t key = edge_key(v, next);
      const int ef = edge_faces[key];
      if (ef > 2) bad[v] = bad[next] = 1;
      const bool crease = ef == 1 || (sharp.count(key) && v < next);
      if (crease) {
        ++n_crease[v];
        crease_sum[v] += m.positions[next];
        ++n_crease[next];
        crease_sum[next] += m.positions[v];
      }
    }
  }
  // A sharp interior edge was counted from both faces when both see it with v < next: never, as the
  // two faces traverse it in opposite directions; but a boundary edge is counted from its one face.
  std::vector<Vec3> out(m.positions);
  tbb::parallel_for(0, nv, [&](int v) {
    if (faces[v] == 0 || bad[v] || corner[v]) return;
    const Vec3& p = m.positions[v];
    if (n_crease[v] == 2) {
      out[v] = (crease_sum[v] + 4 * p) / 6.0;
    } else if (n_crease[v] > 2) {
      out[v] = p; // a corner where creases meet
    } else if (n_crease[v] == 1) {
      // A dart (one sharp edge): smooth rule, unless the vertex is on a boundary (then a corner).
      const double n = faces[v];
      out[v] = (n * n * p + 4 * sum_e[v] + sum_f[v]) / (n * (n + 5));
    } else {
      const double n = faces[v];
      out[v] = (n * n * p + 4 * sum_e[v] + sum_f[v]) / (n * (n + 5));
    }
  });
  // A boundary vertex with a single boundary edge cannot exist on a manifold; a boundary vertex with
  // one crease edge counted (a dart on a boundary) would take the smooth rule above: restore it.
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const int v = fv[i], next = fv[(i + 1) % fv.size()];
      if (edge_faces[edge_key(v, next)] == 1) {
        if (n_crease[v] != 2) out[v] = m.positions[v];
        if (n_crease[next] != 2) out[next] = m.positions[next];
      }
    }
  }
  return out;
}

Hierarchy surface_levels(const Hierarchy& hierarchy, LodGeometry geometry, const SurfaceQuery* input, int n_levels) {
  if (geometry == LodGeometry::fitted && !input)
    throw std::invalid_argument("surface_levels: fitted geometry needs the input's queries");
  const int n = n_levels < 0 || n_levels > hierarchy.n_levels() ? hierarchy.n_levels() : n_levels;
  Hierarchy out;
  out.levels.assign(hierarchy.levels.begin(), hierarchy.levels.begin() + n);
  out.face_base.assign(hierarchy.face_base.begin(), hierarchy.face_base.begin() + std::min<int>(n, static_cast<int>(hierarchy.face_base.size())));
  if (geometry == LodGeometry::control) return out;
  for (PolyMesh& level : out.levels) {
    if (level.n_faces() == 0) continue;
    const std::vector<Vec3> control = level.positions;
    level.positions = limit_positions(level);
    const std::vector<Vec3> limit = level.positions;
    if (geometry == LodGeometry::fitted)
      tbb::parallel_for(std::size_t{0}, level.positions.size(), [&](std::size_t v) {
        const ClosestPoint c = input->closest_point_near(level.positions[v]);
        if (c.found() && c.point.allFinite()) level.positions[v] = c.point;
        level.positions[v] += kChordOffset * (control[v] - limit[v]);
      });
  }
  return out;
}

long long triangulated_count(const PolyMesh& level) {
  long long n = 0;
  for (int f = 0; f < level.n_faces(); ++f) n += std::max(0, level.face_size(f) - 2);
  return n;
}

std::vector<int> choose_lod_levels(const Hierarchy& hierarchy, const LodChainOptions& options) {
  std::vector<int> kept;
  for (int k = 0; k < hierarchy.n_levels(); ++k) {
    if (triangulated_count(hierarchy.levels[k]) > options.max_triangles) break;
    kept.push_back(k);
  }
  return kept;
}

void compute_normals_and_tangents(LevelMesh& mesh) {
  const std::size_t nv = mesh.n_vertices(), nt = mesh.n_triangles();
  // Welded vertex ids: vertex_source where present, else exact positions.
  std::vector<int> weld(nv);
  if (mesh.vertex_source.size() == nv) {
    std::unordered_map<int, int> first;
    for (std::size_t v = 0; v < nv; ++v) weld[v] = first.emplace(mesh.vertex_source[v], static_cast<int>(v)).first->second;
  } else {
    std::unordered_map<std::uint64_t, int> first;
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec3f& p = mesh.positions[v];
      std::uint64_t h = 1469598103934665603ull;
      for (int i = 0; i < 3; ++i) {
        std::uint32_t bits;
        std::memcpy(&bits, &p[i], 4);
        h = (h ^ bits) * 1099511628211ull;
      }
      weld[v] = first.emplace(h, static_cast<int>(v)).first->second;
    }
  }
  std::vector<Vec3> nsum(nv, Vec3::Zero()), su(nv, Vec3::Zero()), sv(nv, Vec3::Zero());
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* id = &mesh.indices[3 * t];
    const Vec3 p0 = mesh.positions[id[0]].cast<double>();
    const Vec3 e1 = mesh.positions[id[1]].cast<double>() - p0, e2 = mesh.positions[id[2]].cast<double>() - p0;
    const Vec3 n = e1.cross(e2);
    for (int i = 0; i < 3; ++i) nsum[weld[id[i]]] += n;
    const Vec2 t0 = mesh.uvs[id[0]].cast<double>();
    const Vec2 d1 = mesh.uvs[id[1]].cast<double>() - t0, d2 = mesh.uvs[id[2]].cast<double>() - t0;
    const double det = d1.x() * d2.y() - d1.y() * d2.x();
    if (std::abs(det) < 1e-300) continue;
    const double r = 1.0 / det;
    const Vec3 dpdu = (e1 * d2.y() - e2 * d1.y()) * r;
    const Vec3 dpdv = (e2 * d1.x() - e1 * d2.x()) * r;
    const double w = 0.5 * n.norm();
    if (!(dpdu.norm() > 0) || !(dpdv.norm() > 0)) continue;
    for (int i = 0; i < 3; ++i) {
      su[id[i]] += w * dpdu.normalized();
      sv[id[i]] += w * dpdv.normalized();
    }
  }
  mesh.normals.resize(nv);
  mesh.tangents.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    Vec3 n = nsum[weld[v]];
    n = n.norm() > 0 && std::isfinite(n.norm()) ? Vec3(n.normalized()) : Vec3::UnitZ();
    mesh.normals[v] = n.cast<float>();
    Vec3 t = su[v] - n * n.dot(su[v]);
    if (!(t.norm() > 1e-20)) {
      const Vec3 a = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
      t = n.cross(a).cross(n);
    }
    t.normalize();
    const double w = n.cross(t).dot(-sv[v]) < 0 ? -1.0 : 1.0; // glTF: bitangent points up the image (-v)
    mesh.tangents[v] = Vec4f(static_cast<float>(t.x()), static_cast<float>(t.y()), static_cast<float>(t.z()),
                             static_cast<float>(w));
  }
}

LevelMesh simplify_lod(const LevelMesh& source, long long target_triangles) {
  LevelMesh out;
#ifdef QUADPARAM_HAS_MESHOPT
  const std::size_t nv = source.n_vertices();
  std::vector<unsigned int> simplified(source.indices.size());
  const std::size_t target = static_cast<std::size_t>(std::max<long long>(1, target_triangles)) * 3;
  float error = 0;
  const std::size_t n = meshopt_simplify(simplified.data(), source.indices.data(), source.indices.size(),
                                         source.positions[0].data(), nv, sizeof(Vec3f), target, 1.0f, 0, &error);
  simplified.resize(n);
  // Compact the used vertices in first-use order.
  std::vector<int> remap(nv, -1);
  out.level = source.level;
  out.geometry = source.geometry;
  out.simplified = true;
  for (std::size_t t = 0; t + 2 < n; t += 3) {
    for (int i = 0; i < 3; ++i) {
      const unsigned v = simplified[t + i];
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(out.positions.size());
        out.positions.push_back(source.positions[v]);
        out.uvs.push_back(source.uvs[v]);
        if (!source.vertex_source.empty()) out.vertex_source.push_back(source.vertex_source[v]);
      }
      out.indices.push_back(static_cast<std::uint32_t>(remap[v]));
    }
  }
  // Every source vertex lies in one chart (vertices are split per chart): the chart of a simplified
  // triangle is its first vertex's.
  std::vector<int> vertex_chart(nv, -1);
  for (std::size_t t = 0; t < source.n_triangles(); ++t)
    for (int i = 0; i < 3; ++i) vertex_chart[source.indices[3 * t + i]] = source.triangle_chart[t];
  std::vector<int> vertex_face(nv, -1);
  if (source.triangle_face.size() == source.n_triangles())
    for (std::size_t t = 0; t < source.n_triangles(); ++t)
      for (int i = 0; i < 3; ++i) vertex_face[source.indices[3 * t + i]] = source.triangle_face[t];
  for (std::size_t t = 0; t + 2 < n; t += 3) {
    out.triangle_chart.push_back(vertex_chart[simplified[t]]);
    if (source.triangle_face.size() == source.n_triangles()) out.triangle_face.push_back(vertex_face[simplified[t]]);
  }
  compute_normals_and_tangents(out);
#else
  (void)source;
  (void)target_triangles;
#endif
  return out;
}

namespace {

// Ear clipping of a simple polygon (indices into uv) of either orientation; false when no ear is
// left (a self-intersecting polygon).
bool ear_clip(std::vector<int> poly, const std::vector<Vec2f>& uv, std::vector<std::array<int, 3>>& out) {
  auto cross = [&](int a, int b, int c) {
    const Vec2 u = (uv[b] - uv[a]).cast<double>(), w = (uv[c] - uv[a]).cast<double>();
    return u.x() * w.y() - u.y() * w.x();
  };
  double area = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = uv[poly[i]].cast<double>(), b = uv[poly[(i + 1) % poly.size()]].cast<double>();
    area += a.x() * b.y() - a.y() * b.x();
  }
  const double sign = area >= 0 ? 1.0 : -1.0;
  while (poly.size() > 3) {
    const std::size_t n = poly.size();
    bool clipped = false;
    for (std::size_t i = 0; i < n && !clipped; ++i) {
      const int a = poly[(i + n - 1) % n], b = poly[i], c = poly[(i + 1) % n];
      if (!(sign * cross(a, b, c) > 0)) continue;
      bool empty = true;
      for (std::size_t j = 0; j < n && empty; ++j) {
        const int p = poly[j];
        if (p == a || p == b || p == c) continue;
        if (sign * cross(a, b, p) >= 0 && sign * cross(b, c, p) >= 0 && sign * cross(c, a, p) >= 0) empty = false;
      }
      if (!empty) continue;
      out.push_back({a, b, c});
      poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) return false;
  }
  out.push_back({poly[0], poly[1], poly[2]});
  return true;
}

} // namespace

LevelMesh region_polygon_lod(const LevelMesh& level) {
  LevelMesh out;
  const std::size_t nt = level.n_triangles(), nv = level.n_vertices();
  if (nt == 0 || level.triangle_chart.size() != nt || level.vertex_source.size() != nv) return out;
  int n_charts = 0;
  for (int c : level.triangle_chart) n_charts = std::max(n_charts, c + 1);
  // Charts of each source edge (its two sides), and charts touching each source vertex.
  std::unordered_map<std::uint64_t, std::array<int, 2>> edge_charts;
  std::unordered_map<int, std::vector<int>> vertex_charts;
  for (std::size_t t = 0; t < nt; ++t) {
    const int c = level.triangle_chart[t];
    for (int i = 0; i < 3; ++i) {
      const int a = level.vertex_source[level.indices[3 * t + i]], b = level.vertex_source[level.indices[3 * t + (i + 1) % 3]];
      auto [it, fresh] = edge_charts.try_emplace(edge_key(a, b), std::array<int, 2>{c, -1});
      if (!fresh && it->second[0] != c) it->second[1] = c;
      auto& vc = vertex_charts[a];
      if (std::find(vc.begin(), vc.end(), c) == vc.end()) vc.push_back(c);
    }
  }
  std::vector<std::vector<int>> chart_tris(static_cast<std::size_t>(n_charts));
  for (std::size_t t = 0; t < nt; ++t) chart_tris[level.triangle_chart[t]].push_back(static_cast<int>(t));
  std::vector<std::array<int, 3>> tris; // level vertex ids
  std::vector<int> tri_chart;
  for (int c = 0; c < n_charts; ++c) {
    const auto& ct = chart_tris[c];
    auto keep_all = [&] {
      for (int t : ct) {
        tris.push_back({static_cast<int>(level.indices[3 * t]), static_cast<int>(level.indices[3 * t + 1]),
                        static_cast<int>(level.indices[3 * t + 2])});
        tri_chart.push_back(c);
      }
    };
    // Border of the chart: directed edges whose reverse is not in the chart.
    std::unordered_map<std::uint64_t, char> directed;
    for (int t : ct)
      for (int i = 0; i < 3; ++i) {
        const std::uint64_t a = level.indices[3 * t + i], b = level.indices[3 * t + (i + 1) % 3];
        directed[(a << 32) | b] = 1;
      }
    std::unordered_map<int, int> next;
    bool ok = true;
    for (const auto& [key, unused] : directed) {
      const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
      if (directed.count((static_cast<std::uint64_t>(b) << 32) | static_cast<std::uint32_t>(a))) continue;
      if (!next.emplace(a, b).second) ok = false;
    }
    if (!ok || next.size() < 3) { keep_all(); continue; }
    // One loop through every border vertex (a disk), from the smallest vertex id (determinism).
    int start = next.begin()->first;
    for (const auto& [a, b] : next) start = std::min(start, a);
    std::vector<int> loop{start};
    for (int v = next[start]; v != start && loop.size() <= next.size(); v = next.count(v) ? next[v] : start) loop.push_back(v);
    if (loop.size() != next.size()) { keep_all(); continue; }
    // Corners: where the chart across the border changes, or three or more charts meet.
    auto across = [&](int a, int b) {
      const auto& e = edge_charts[edge_key(level.vertex_source[a], level.vertex_source[b])];
      return e[0] == c ? e[1] : e[0];
    };
    std::vector<int> corners;
    const std::size_t n = loop.size();
    for (std::size_t i = 0; i < n; ++i) {
      const int prev = loop[(i + n - 1) % n], v = loop[i], nxt = loop[(i + 1) % n];
      if (vertex_charts[level.vertex_source[v]].size() >= 3 || across(prev, v) != across(v, nxt)) corners.push_back(v);
    }
    std::vector<std::array<int, 3>> clipped;
    if (corners.size() < 3 || !ear_clip(corners, level.uvs, clipped)) { keep_all(); continue; }
    for (const auto& tr : clipped) {
      tris.push_back(tr);
      tri_chart.push_back(c);
    }
  }
  std::vector<int> remap(nv, -1);
  out.level = level.level;
  out.geometry = level.geometry;
  out.simplified = true;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    for (int v : tris[t]) {
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(out.positions.size());
        out.positions.push_back(level.positions[v]);
        out.uvs.push_back(level.uvs[v]);
        out.vertex_source.push_back(level.vertex_source[v]);
      }
      out.indices.push_back(static_cast<std::uint32_t>(remap[v]));
    }
    out.triangle_chart.push_back(tri_chart[t]);
  }
  compute_normals_and_tangents(out);
  return out;
}

} // namespace quadparam

namespace quadparam {

namespace {

double orient2(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// > 0 when d lies inside the circle through a, b, c (counter-clockwise), in coordinates scaled to
// the four points' extent (a size-free threshold).
double incircle2(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  double s = 0;
  for (const Vec2* p : {&b, &c, &d}) s = std::max(s, (*p - a).cwiseAbs().maxCoeff());
  if (!(s > 0)) return 0;
  const Vec2 A = (a - d) / s, B = (b - d) / s, C = (c - d) / s;
  return (A.squaredNorm()) * (B.x() * C.y() - B.y() * C.x()) - (B.squaredNorm()) * (A.x() * C.y() - A.y() * C.x()) +
         (C.squaredNorm()) * (A.x() * B.y() - A.y() * B.x());
}

// One chart of the refined coarse LOD: its border loop, the loop vertices kept in its polygon, and
// the triangulation of that polygon with the interior points inserted so far.
struct RefineChart {
  std::vector<int> loop;                 // border vertices in the triangles' orientation
  std::unordered_map<int, int> loop_pos; // vertex -> position in loop
  std::vector<char> kept;                // per loop position: a vertex of the polygon
  std::vector<std::array<int, 3>> tris;  // level vertex ids
  std::vector<int> points;               // every level vertex of the chart (ascending)
  std::unordered_map<int, char> used;    // vertices of the triangulation
  double sign = 1;                       // orientation of the triangles in UV
  std::vector<std::pair<double, int>> candidates; // (error, vertex), largest first
  int version = 0;
  bool ok = false;
};

constexpr double kInsideEps = 1e-9;

class CoarseRefiner {
public:
  explicit CoarseRefiner(const LevelMesh& level) : m_(level) {}

  LevelMesh run(long long target) {
    LevelMesh out;
    const std::size_t nt = m_.n_triangles(), nv = m_.n_vertices();
    if (nt == 0 || m_.triangle_chart.size() != nt || m_.vertex_source.size() != nv) return out;
    int n_charts = 0;
    for (int c : m_.triangle_chart) n_charts = std::max(n_charts, c + 1);
    charts_.assign(static_cast<std::size_t>(n_charts), RefineChart{});
    // Charts of each welded edge, charts at each welded vertex, and each chart's copy of a vertex.
    std::unordered_map<int, std::vector<int>> vertex_charts;
    for (std::size_t t = 0; t < nt; ++t) {
      const int c = m_.triangle_chart[t];
      for (int i = 0; i < 3; ++i) {
        const int v = static_cast<int>(m_.indices[3 * t + i]), w = static_cast<int>(m_.indices[3 * t + (i + 1) % 3]);
        const int a = m_.vertex_source[v], b = m_.vertex_source[w];
        auto [it, fresh] = edge_charts_.try_emplace(edge_key(a, b), std::array<int, 2>{c, -1});
        if (!fresh && it->second[0] != c) it->second[1] = c;
        auto& vc = vertex_charts[a];
        if (std::find(vc.begin(), vc.end(), c) == vc.end()) vc.push_back(c);
        copy_.emplace(copy_key(c, a), v);
      }
    }
    std::vector<std::vector<int>> chart_tris(static_cast<std::size_t>(n_charts));
    for (std::size_t t = 0; t < nt; ++t) chart_tris[m_.triangle_chart[t]].push_back(static_cast<int>(t));
    // A chart that is not a disk, or whose polygon has fewer than three corners or cannot be
    // clipped, keeps its triangles ("fixed"); its border vertices are then kept in the polygons of
    // the charts across (repeated until no further chart fails).
    std::vector<char> fixed(static_cast<std::size_t>(n_charts), 0);
    std::vector<std::vector<char>> base_corner(static_cast<std::size_t>(n_charts));
    for (int c = 0; c < n_charts; ++c) {
      RefineChart& ch = charts_[c];
      if (chart_tris[c].empty()) continue;
      std::unordered_map<std::uint64_t, char> directed;
      for (int t : chart_tris[c])
        for (int i = 0; i < 3; ++i) {
          const std::uint64_t a = m_.indices[3 * t + i], b = m_.indices[3 * t + (i + 1) % 3];
          directed[(a << 32) | b] = 1;
          ch.points.push_back(static_cast<int>(a));
        }
      std::sort(ch.points.begin(), ch.points.end());
      ch.points.erase(std::unique(ch.points.begin(), ch.points.end()), ch.points.end());
      std::unordered_map<int, int> next;
      bool ok = true;
      for (const auto& [key, unused] : directed) {
        const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
        if (directed.count((static_cast<std::uint64_t>(b) << 32) | static_cast<std::uint32_t>(a))) continue;
        if (!next.emplace(a, b).second) ok = false;
      }
      if (!ok || next.size() < 3) {
        fixed[c] = 1;
        continue;
      }
      int start = next.begin()->first;
      for (const auto& [a, b] : next) start = std::min(start, a);
      ch.loop = {start};
      for (int v = next[start]; v != start && ch.loop.size() <= next.size(); v = next.count(v) ? next[v] : start) ch.loop.push_back(v);
      if (ch.loop.size() != next.size()) { // not a disk
        fixed[c] = 1;
        ch.loop.clear();
        continue;
      }
      const std::size_t n = ch.loop.size();
      for (std::size_t i = 0; i < n; ++i) ch.loop_pos[ch.loop[i]] = static_cast<int>(i);
      double area = 0;
      for (std::size_t i = 0; i < n; ++i) area += orient2(Vec2::Zero(), uv(ch.loop[i]), uv(ch.loop[(i + 1) % n]));
      ch.sign = area >= 0 ? 1.0 : -1.0;
      // Corners: where the chart across the border changes, or three or more charts meet.
      base_corner[c].assign(n, 0);
      for (std::size_t i = 0; i < n; ++i) {
        const int prev = ch.loop[(i + n - 1) % n], v = ch.loop[i], nxt = ch.loop[(i + 1) % n];
        if (vertex_charts[m_.vertex_source[v]].size() >= 3 || across(c, prev, v) != across(c, v, nxt)) base_corner[c][i] = 1;
      }
    }
    for (bool again = true; again;) {
      again = false;
      for (int c = 0; c < n_charts; ++c) {
        RefineChart& ch = charts_[c];
        if (chart_tris[c].empty() || fixed[c]) continue;
        const std::size_t n = ch.loop.size();
        ch.kept.assign(n, 0);
        std::vector<int> corners;
        for (std::size_t i = 0; i < n; ++i) {
          const int prev = ch.loop[(i + n - 1) % n], v = ch.loop[i], nxt = ch.loop[(i + 1) % n];
          const int a = across(c, prev, v), b = across(c, v, nxt);
          if (base_corner[c][i] || (a >= 0 && fixed[a]) || (b >= 0 && fixed[b])) {
            corners.push_back(v);
            ch.kept[i] = 1;
          }
        }
        std::vector<std::array<int, 3>> clipped;
        if (corners.size() < 3 || !ear_clip(corners, m_.uvs, clipped)) {
          fixed[c] = 1;
          again = true;
          continue;
        }
        ch.tris = std::move(clipped);
      }
    }
    for (int c = 0; c < n_charts; ++c) {
      RefineChart& ch = charts_[c];
      ch.used.clear();
      if (chart_tris[c].empty()) continue;
      if (fixed[c]) {
        ch.tris.clear();
        for (int t : chart_tris[c])
          ch.tris.push_back({static_cast<int>(m_.indices[3 * t]), static_cast<int>(m_.indices[3 * t + 1]), static_cast<int>(m_.indices[3 * t + 2])});
        for (int v : ch.points) ch.used[v] = 1;
        ch.loop_pos.clear(); // no insertions
        continue;
      }
      for (std::size_t i = 0; i < ch.loop.size(); ++i)
        if (ch.kept[i]) ch.used[ch.loop[i]] = 1;
      legalize(ch);
      ch.ok = true;
    }
    // Greedy insertion: the point farthest from the LOD's surface (over the same UV) goes in, in
    // its chart's interior or on its border (then in the chart across as well), until the target.
    long long total = 0;
    for (const RefineChart& ch : charts_) total += static_cast<long long>(ch.tris.size());
    using Entry = std::tuple<double, int, int>; // error, -chart, version
    std::priority_queue<Entry> queue;
    for (int c = 0; c < n_charts; ++c) {
      evaluate(charts_[c]);
      if (!charts_[c].candidates.empty()) queue.emplace(charts_[c].candidates.front().first, -c, charts_[c].version);
    }
    double diag = 0;
    {
      Vec3f lo = Vec3f::Constant(1e30f), hi = Vec3f::Constant(-1e30f);
      for (const Vec3f& p : m_.positions) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      diag = static_cast<double>((hi - lo).norm());
    }
    const double tol = 1e-6 * diag;
    while (total + 2 <= target && !queue.empty()) {
      const auto [err, negc, version] = queue.top();
      queue.pop();
      const int c = -negc;
      RefineChart& ch = charts_[c];
      if (version != ch.version) continue;
      if (!(err > tol)) break;
      int changed = -1;
      bool inserted = false;
      for (const auto& [e, v] : ch.candidates) {
        if (!(e > tol)) break;
        const int added = insert(c, v, changed);
        if (added > 0) {
          total += added;
          inserted = true;
          break;
        }
      }
      if (!inserted) {
        ++ch.version; // nothing insertable: the chart stays as it is
        continue;
      }
      for (int k : {c, changed}) {
        if (k < 0) continue;
        evaluate(charts_[k]);
        ++charts_[k].version;
        if (!charts_[k].candidates.empty()) queue.emplace(charts_[k].candidates.front().first, -k, charts_[k].version);
      }
    }
    // The chords' sag: flat triangles between surface points lie inside a convex surface (and
    // outside a concave one). Every vertex (welded) moves along its normal by the mean signed offset
    // of the chart points over its triangles (barycentric weights; its own point counts zero): the
    // LOD then passes through the points' mean rather than under them (area, and the largest
    // distance, about halved on a convex cap).
    const std::vector<Vec3f> moved = sag_offsets(n_charts);
    // The mesh: charts in order, vertices in first-use order.
    std::vector<int> remap(nv, -1);
    out.level = m_.level;
    out.geometry = m_.geometry;
    out.simplified = true;
    for (int c = 0; c < n_charts; ++c)
      for (const auto& tr : charts_[c].tris) {
        for (int v : tr) {
          if (remap[v] < 0) {
            remap[v] = static_cast<int>(out.positions.size());
            out.positions.push_back(moved[v]);
            out.uvs.push_back(m_.uvs[v]);
            out.vertex_source.push_back(m_.vertex_source[v]);
          }
          out.indices.push_back(static_cast<std::uint32_t>(remap[v]));
        }
        out.triangle_chart.push_back(c);
      }
    compute_normals_and_tangents(out);
    return out;
  }

private:
  // Positions of every level vertex after the sag offset (see run()).
  std::vector<Vec3f> sag_offsets(int n_charts) const {
    std::unordered_map<int, Vec3> normal;               // welded vertex -> area-weighted normal
    std::unordered_map<int, std::array<double, 2>> acc; // welded vertex -> (sum of offsets, weight)
    for (int c = 0; c < n_charts; ++c)
      for (const auto& tr : charts_[c].tris) {
        const Vec3 n = (pos(tr[1]) - pos(tr[0])).cross(pos(tr[2]) - pos(tr[0]));
        for (int v : tr) normal.try_emplace(m_.vertex_source[v], Vec3::Zero()).first->second += n;
      }
    for (int c = 0; c < n_charts; ++c) {
      const RefineChart& ch = charts_[c];
      if (!ch.ok || ch.tris.empty()) continue;
      for (int v : ch.points) {
        if (ch.used.count(v)) {
          acc[m_.vertex_source[v]][1] += 1;
          continue;
        }
        Vec3 b;
        const int t = locate(ch, uv(v), b);
        if (t < 0) continue;
        for (int i = 0; i < 3; ++i) b[i] = std::max(b[i], 0.0);
        if (!(b.sum() > 0)) continue;
        b /= b.sum();
        const auto& tr = ch.tris[t];
        const Vec3 n = (pos(tr[1]) - pos(tr[0])).cross(pos(tr[2]) - pos(tr[0]));
        if (!(n.norm() > 0)) continue;
        const Vec3 q = b[0] * pos(tr[0]) + b[1] * pos(tr[1]) + b[2] * pos(tr[2]);
        const double off = (pos(v) - q).dot(n.normalized());
        for (int i = 0; i < 3; ++i) {
          auto& a = acc[m_.vertex_source[tr[i]]];
          a[0] += b[i] * off;
          a[1] += b[i];
        }
      }
    }
    std::vector<Vec3f> out(m_.positions);
    for (std::size_t v = 0; v < out.size(); ++v) {
      const int w = m_.vertex_source[v];
      const auto it = acc.find(w);
      const auto nt = normal.find(w);
      if (it == acc.end() || nt == normal.end() || !(it->second[1] > 0) || !(nt->second.norm() > 0)) continue;
      out[v] = (pos(static_cast<int>(v)) + (it->second[0] / it->second[1]) * nt->second.normalized()).cast<float>();
    }
    return out;
  }

  static std::uint64_t copy_key(int chart, int source) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(chart)) << 32) | static_cast<std::uint32_t>(source);
  }
  Vec2 uv(int v) const { return m_.uvs[v].cast<double>(); }
  Vec3 pos(int v) const { return m_.positions[v].cast<double>(); }
  int across(int c, int a, int b) const {
    const auto it = edge_charts_.find(edge_key(m_.vertex_source[a], m_.vertex_source[b]));
    if (it == edge_charts_.end()) return -1;
    return it->second[0] == c ? it->second[1] : it->second[0];
  }

  // Barycentrics of q in triangle t (unclamped).
  Vec3 bary(const std::array<int, 3>& t, const Vec2& q) const {
    const Vec2 a = uv(t[0]), b = uv(t[1]), c = uv(t[2]);
    const double d = orient2(a, b, c);
    if (!(std::abs(d) > 0)) return Vec3::Constant(-1);
    const double w1 = orient2(a, q, c) / d, w2 = orient2(a, b, q) / d;
    return Vec3(1 - w1 - w2, w1, w2);
  }

  // The triangle of ch containing q (largest smallest barycentric) and its barycentrics.
  int locate(const RefineChart& ch, const Vec2& q, Vec3& b) const {
    int best = -1;
    double best_min = -1e300;
    for (std::size_t t = 0; t < ch.tris.size(); ++t) {
      const Vec3 w = bary(ch.tris[t], q);
      if (w.minCoeff() > best_min) {
        best_min = w.minCoeff();
        best = static_cast<int>(t);
        b = w;
        if (best_min >= 0) break;
      }
    }
    return best;
  }

  // Errors of every point not yet in the triangulation: the distance between the point and the
  // LOD's surface at its UV (barycentrics clamped to the triangle); the largest few are kept.
  void evaluate(RefineChart& ch) const {
    ch.candidates.clear();
    if (ch.tris.empty()) return;
    std::vector<std::pair<double, int>> all;
    for (int v : ch.points) {
      if (ch.used.count(v)) continue;
      Vec3 b;
      const int t = locate(ch, uv(v), b);
      if (t < 0) continue;
      for (int i = 0; i < 3; ++i) b[i] = std::max(b[i], 0.0);
      const double s = b.sum();
      if (!(s > 0)) continue;
      b /= s;
      const auto& tr = ch.tris[t];
      const Vec3 p = b[0] * pos(tr[0]) + b[1] * pos(tr[1]) + b[2] * pos(tr[2]);
      all.emplace_back((pos(v) - p).norm(), v);
    }
    const std::size_t keep = std::min<std::size_t>(all.size(), 12);
    std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(keep), all.end(), [](const auto& x, const auto& y) {
      return x.first > y.first || (x.first == y.first && x.second < y.second);
    });
    all.resize(keep);
    ch.candidates = std::move(all);
  }

  // Border point v of chart c: the polygon edge (a, b) it lies on and the triangle (a, b, x) of
  // that edge, when splitting it at v keeps both halves oriented.
  bool border_split(const RefineChart& ch, int v, int& tri, int& a, int& b) const {
    const auto it = ch.loop_pos.find(v);
    if (it == ch.loop_pos.end() || ch.used.count(v)) return false;
    const int n = static_cast<int>(ch.loop.size()), i = it->second;
    int pa = (i + n - 1) % n, pb = (i + 1) % n;
    while (!ch.kept[pa]) pa = (pa + n - 1) % n;
    while (!ch.kept[pb]) pb = (pb + 1) % n;
    a = ch.loop[pa];
    b = ch.loop[pb];
    tri = -1;
    for (std::size_t t = 0; t < ch.tris.size() && tri < 0; ++t)
      for (int j = 0; j < 3; ++j)
        if (ch.tris[t][j] == a && ch.tris[t][(j + 1) % 3] == b) tri = static_cast<int>(t);
    if (tri < 0) return false;
    const auto& tr = ch.tris[tri];
    const int x = tr[0] != a && tr[0] != b ? tr[0] : (tr[1] != a && tr[1] != b ? tr[1] : tr[2]);
    const Vec2 p = uv(v);
    return ch.sign * orient2(uv(a), p, uv(x)) > 0 && ch.sign * orient2(p, uv(b), uv(x)) > 0;
  }

  void apply_border_split(RefineChart& ch, int v, int tri, int a, int b) {
    const auto tr = ch.tris[tri];
    const int x = tr[0] != a && tr[0] != b ? tr[0] : (tr[1] != a && tr[1] != b ? tr[1] : tr[2]);
    ch.tris[tri] = {a, v, x};
    ch.tris.push_back({v, b, x});
    ch.kept[ch.loop_pos[v]] = 1;
    ch.used[v] = 1;
    legalize(ch);
  }

  // Inserts point v into chart c (and into the chart across when v is on the border); returns the
  // triangles added (0: not insertable), `other` the other chart changed (-1: none).
  int insert(int c, int v, int& other) {
    RefineChart& ch = charts_[c];
    other = -1;
    if (ch.loop_pos.count(v)) {
      int tri, a, b;
      if (!border_split(ch, v, tri, a, b)) return 0;
      const int i = ch.loop_pos[v], n = static_cast<int>(ch.loop.size());
      const int c2 = across(c, v, ch.loop[(i + 1) % n]);
      if (c2 == c) return 0;
      int added = 1;
      if (c2 >= 0) {
        RefineChart& ch2 = charts_[c2];
        const auto cp = copy_.find(copy_key(c2, m_.vertex_source[v]));
        if (!ch2.ok || cp == copy_.end()) return 0;
        int tri2, a2, b2;
        if (!border_split(ch2, cp->second, tri2, a2, b2)) return 0;
        apply_border_split(ch2, cp->second, tri2, a2, b2);
        other = c2;
        ++added;
      }
      apply_border_split(ch, v, tri, a, b);
      return added;
    }
    Vec3 w;
    const int t = locate(ch, uv(v), w);
    if (t < 0 || !(w.minCoeff() > kInsideEps)) return 0;
    const auto tr = ch.tris[t];
    ch.tris[t] = {tr[0], tr[1], v};
    ch.tris.push_back({tr[1], tr[2], v});
    ch.tris.push_back({tr[2], tr[0], v});
    for (int j = 0; j < 3; ++j) {
      const auto& nt = ch.tris[j == 0 ? t : ch.tris.size() - 3 + j];
      if (!(ch.sign * orient2(uv(nt[0]), uv(nt[1]), uv(nt[2])) > 0)) {
        // numerically on an edge: undo
        ch.tris.resize(ch.tris.size() - 2);
        ch.tris[t] = tr;
        return 0;
      }
    }
    ch.used[v] = 1;
    legalize(ch);
    return 2;
  }

  // Lawson flips to the Delaunay triangulation (in UV) of the chart's points, its polygon edges kept.
  void legalize(RefineChart& ch) const {
    const std::size_t limit = 50 * (ch.tris.size() + 4) * (ch.tris.size() + 4);
    for (std::size_t iter = 0; iter < limit; ++iter) {
      std::unordered_map<std::uint64_t, std::pair<int, int>> edge; // directed (u, v) -> (triangle, corner)
      for (std::size_t t = 0; t < ch.tris.size(); ++t)
        for (int j = 0; j < 3; ++j) {
          const std::uint64_t u = static_cast<std::uint32_t>(ch.tris[t][j]), w = static_cast<std::uint32_t>(ch.tris[t][(j + 1) % 3]);
          edge[(u << 32) | w] = {static_cast<int>(t), j};
        }
      bool flipped = false;
      for (std::size_t t = 0; t < ch.tris.size() && !flipped; ++t)
        for (int j = 0; j < 3 && !flipped; ++j) {
          const int u = ch.tris[t][j], w = ch.tris[t][(j + 1) % 3], x = ch.tris[t][(j + 2) % 3];
          const auto it = edge.find((static_cast<std::uint64_t>(static_cast<std::uint32_t>(w)) << 32) | static_cast<std::uint32_t>(u));
          if (it == edge.end()) continue; // a polygon edge
          const int t2 = it->second.first;
          const int y = ch.tris[t2][(it->second.second + 2) % 3];
          Vec2 A = uv(u), B = uv(w), C = uv(x), D = uv(y);
          if (ch.sign < 0) std::swap(A, B);
          if (!(incircle2(A, B, C, D) > 1e-12)) continue;
          if (!(ch.sign * orient2(uv(x), uv(u), uv(y)) > 0) || !(ch.sign * orient2(uv(y), uv(w), uv(x)) > 0)) continue;
          ch.tris[t] = {x, u, y};
          ch.tris[t2] = {y, w, x};
          flipped = true;
        }
      if (!flipped) return;
    }
  }

  const LevelMesh& m_;
  std::vector<RefineChart> charts_;
  std::unordered_map<std::uint64_t, std::array<int, 2>> edge_charts_;
  std::unordered_map<std::uint64_t, int> copy_; // (chart, welded vertex) -> level vertex
};

} // namespace

LevelMesh refined_region_lod(const LevelMesh& level, long long target_triangles) {
  return CoarseRefiner(level).run(target_triangles);
}

} // namespace quadparam
