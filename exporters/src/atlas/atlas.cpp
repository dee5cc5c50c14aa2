// Atlas construction, seed §6 "Texture mapping": per-patch orthographic cameras (view = area-weighted
// average normal of the patch's input faces; image axes from the patch's parallelogram or its
// minimum-area bounding rectangle), one texel density for the model, packing of the near-square
// charts with gutters, and every hierarchy level (§2.1, §4.2) triangulated with atlas UVs, smooth
// normals and glTF tangents. Charts are the quads of M_H0 (§4.1); R3 (§3.3) makes them height fields.
#include "quadparam/export/atlas.h"

#include "quadparam/export/pack.h"

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace quadparam {

const char* to_string(ChartProjection projection) {
  switch (projection) {
  case ChartProjection::skewed: return "skewed";
  case ChartProjection::rectangle: return "rectangle";
  case ChartProjection::projective: return "projective";
  case ChartProjection::patch_uv: return "patch_uv";
  }
  return "unknown";
}

namespace {

using Mat23 = Eigen::Matrix<double, 2, 3>;

// A level triangulated: control-vertex triangles, their faces, face -> triangle range, normals.
struct LevelTriangles {
  std::vector<std::array<int, 3>> tris;
  std::vector<int> tri_face;
  std::vector<int> face_first; // face f's triangles are [face_first[f], face_first[f+1])
  std::vector<Vec3> tri_normal; // unit (zero if degenerate)
  std::vector<double> tri_area;
  std::vector<Vec3> vertex_normal;
};

LevelTriangles triangulate(const PolyMesh& mesh) {
  LevelTriangles lt;
  lt.face_first.assign(static_cast<std::size_t>(mesh.n_faces()) + 1, 0);
  lt.tris.reserve(static_cast<std::size_t>(mesh.n_faces()) * 2);
  for (int f = 0; f < mesh.n_faces(); ++f) {
    lt.face_first[f] = static_cast<int>(lt.tris.size());
    const auto fv = mesh.face(f);
    if (fv.size() == 4) {
      const double d02 = (mesh.positions[fv[0]] - mesh.positions[fv[2]]).squaredNorm();
      const double d13 = (mesh.positions[fv[1]] - mesh.positions[fv[3]]).squaredNorm();
      if (d02 <= d13) {
        lt.tris.push_back({fv[0], fv[1], fv[2]});
        lt.tris.push_back({fv[0], fv[2], fv[3]});
      } else {
        lt.tris.push_back({fv[0], fv[1], fv[3]});
        lt.tris.push_back({fv[1], fv[2], fv[3]});
      }
      lt.tri_face.push_back(f);
      lt.tri_face.push_back(f);
    } else {
      for (std::size_t i = 1; i + 1 < fv.size(); ++i) {
        lt.tris.push_back({fv[0], fv[i], fv[i + 1]});
        lt.tri_face.push_back(f);
      }
    }
  }
  lt.face_first[mesh.n_faces()] = static_cast<int>(lt.tris.size());
  lt.tri_normal.resize(lt.tris.size());
  lt.tri_area.resize(lt.tris.size());
  lt.vertex_normal.assign(mesh.positions.size(), Vec3::Zero());
  for (std::size_t t = 0; t < lt.tris.size(); ++t) {
    const auto& tr = lt.tris[t];
    const Vec3 n = (mesh.positions[tr[1]] - mesh.positions[tr[0]]).cross(mesh.positions[tr[2]] - mesh.positions[tr[0]]);
    const double len = n.norm();
    lt.tri_area[t] = 0.5 * len;
    lt.tri_normal[t] = len > 0 ? Vec3(n / len) : Vec3::Zero();
    for (int i = 0; i < 3; ++i) lt.vertex_normal[tr[i]] += n;
  }
  for (Vec3& n : lt.vertex_normal) {
    const double len = n.norm();
    n = len > 0 && std::isfinite(len) ? Vec3(n / len) : Vec3::Zero();
  }
  // Vertices whose faces all vanish: take any incident unit face normal, else +Z.
  for (std::size_t t = 0; t < lt.tris.size(); ++t)
    for (int i = 0; i < 3; ++i)
      if (lt.vertex_normal[lt.tris[t][i]].squaredNorm() == 0 && lt.tri_normal[t].squaredNorm() > 0)
        lt.vertex_normal[lt.tris[t][i]] = lt.tri_normal[t];
  for (Vec3& n : lt.vertex_normal)
    if (n.squaredNorm() == 0) n = Vec3::UnitZ();
  return lt;
}

// Orthonormal e1, e2 with (e1, e2, n) right-handed.
void frame_of(const Vec3& n, Vec3& e1, Vec3& e2) {
  const Vec3 a = std::abs(n.x()) < 0.6 ? Vec3::UnitX() : (std::abs(n.y()) < 0.6 ? Vec3::UnitY() : Vec3::UnitZ());
  e1 = (a - n * n.dot(a)).normalized();
  e2 = n.cross(e1);
}

// World -> image plane of an orthographic camera looking along -view: rows e1, e2 of frame_of.
Mat23 image_frame(const Vec3& view) {
  Vec3 e1, e2;
  frame_of(view, e1, e2);
  Mat23 E;
  E.row(0) = e1.transpose();
  E.row(1) = e2.transpose();
  return E;
}

// Andrew's monotone chain; returns the hull counter-clockwise.
std::vector<Vec2> convex_hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Vec2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 1] - h[k - 2], p[i - 1] - h[k - 2]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// Rotation (rows = image axes) of the minimum-area bounding rectangle of points (rotating calipers on
// the hull, quadratic in the hull size, which is small).
Eigen::Matrix2d min_area_rectangle(const std::vector<Vec2>& points) {
  const std::vector<Vec2> hull = convex_hull(points);
  Eigen::Matrix2d best = Eigen::Matrix2d::Identity();
  double best_area = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    Vec2 d = hull[(i + 1) % hull.size()] - hull[i];
    const double len = d.norm();
    if (!(len > 0)) continue;
    d /= len;
    const Vec2 e(-d.y(), d.x());
    double lo0 = 1e300, hi0 = -1e300, lo1 = 1e300, hi1 = -1e300;
    for (const Vec2& q : hull) {
      lo0 = std::min(lo0, d.dot(q)); hi0 = std::max(hi0, d.dot(q));
      lo1 = std::min(lo1, e.dot(q)); hi1 = std::max(hi1, e.dot(q));
    }
    const double area = (hi0 - lo0) * (hi1 - lo1);
    if (area < best_area * (1 - 1e-12)) {
      best_area = area;
      // Longer side along x: charts are then landscape before packing decides.
      if (hi0 - lo0 >= hi1 - lo1) best << d.x(), d.y(), e.x(), e.y();
      else best << e.x(), e.y(), -d.x(), -d.y();
    }
  }
  return best;
}

struct ChartWork {
  ChartProjection projection = ChartProjection::skewed;
  Vec3 view = Vec3::UnitZ();
  Mat23 unit_map = Mat23::Zero();  // world -> unit-density texel-frame coordinates (y down)
  // projective: world -> image plane (y up), then the homography to unit-density coordinates (y down)
  Mat23 image = Mat23::Zero();
  Eigen::Matrix3d homography = Eigen::Matrix3d::Identity();
  Vec2 qmin = Vec2::Zero(), qmax = Vec2::Zero();
  // patch_uv: per level, control vertex -> unit-density coordinates
  std::vector<std::unordered_map<int, Vec2>> grid;
  bool one_to_one = true;
  double fill = 1; // finest projected area / bounding rectangle area (orthographic)
  int view_attempt = 0;
  double backfacing = 0;
  double input_area = 0;
  // placement
  int x = 0, y = 0, w = 0, h = 0; // w, h unrotated content + gutters
  bool rotated = false;
  Eigen::Matrix2d place_linear = Eigen::Matrix2d::Identity(); // unit coords -> atlas texels
  Vec2 place_offset = Vec2::Zero();
};

class AtlasBuilder {
public:
  AtlasBuilder(const TriangleMesh& input, const Domain& domain, const Hierarchy& hierarchy, const AtlasOptions& options)
      : input_(input), domain_(domain), hier_(hierarchy), opt_(options) {}

  AtlasLayout run() {
    validate();
    levels_.reserve(hier_.levels.size());
    for (const PolyMesh& m : hier_.levels) levels_.push_back(triangulate(m));
    form_charts();
    group_triangles();
    charts_.assign(chart_faces_.size(), ChartWork{});
    choose_cameras();
    // Blocks that fold along every view are dissolved into their quads.
    // Region charts first split into groups of quads facing one way, then any group that still
    // folds into its quads.
    dissolve_blocks([&](int c) { return !charts_[c].one_to_one; }, opt_.region_charts);
    dissolve_blocks([&](int c) { return !charts_[c].one_to_one; });
    double density = choose_density();
    // Few charts: equal blocks pack coarsely into a square (six squares fill at most 2/3 of one), so
    // the layout with every block dissolved into its quads is tried too and kept when it covers more.
    if (!opt_.region_charts && n_charts() <= opt_.small_layout_charts && has_blocks()) {
      Layout blocked = save_layout();
      const double covered = coverage_estimate(density);
      dissolve_blocks([](int) { return true; });
      bool better = false;
      try {
        const double d = choose_density();
        better = coverage_estimate(d) > covered * 1.001;
        if (better) density = d;
      } catch (const ProcessingError&) {
        better = false;
      }
      if (!better) restore_layout(std::move(blocked));
    }
    AtlasLayout layout;
    layout.width = atlas_w_;
    layout.height = atlas_h_;
    layout.gutter = opt_.gutter;
    layout.base_face_chart = base_chart_;
    fill_charts(layout, density);
    layout.levels.resize(levels_.size());
    tbb::parallel_for(0, static_cast<int>(levels_.size()), [&](int k) { layout.levels[k] = level_mesh(k); });
    layout.stats.texel_density = density;
    layout.stats.utilization = atlas_coverage(layout.levels.back(), atlas_w_, atlas_h_);
    double rect_area = 0;
    for (const ChartWork& cw : charts_) rect_area += static_cast<double>(cw.w) * cw.h;
    layout.stats.rectangle_fill = rect_area / (static_cast<double>(atlas_w_) * atlas_h_);
    return layout;
  }

private:
  // Replaces every block chart c with dissolve(c) by one chart per quad. A kept chart has the same
  // faces, triangles (in the same order) and so the same camera: only the new single-quad charts
  // choose theirs.
  // With `grow`, a region chart (no outer corners) is split into the few groups of its quads that
  // face one direction (grow_groups()) rather than into single quads.
  template <class Pred> void dissolve_blocks(Pred&& dissolve, bool grow = false) {
    bool dissolved = false;
    std::vector<std::vector<int>> faces;
    std::vector<std::array<int, 4>> corners;
    std::vector<int> kept_from; // new chart -> old chart it keeps, -1: a quad of a dissolved block
    for (int c = 0; c < n_charts(); ++c) {
      if (chart_faces_[c].size() > 1 && dissolve(c)) {
        dissolved = true;
        if (grow && chart_corners_[c][0] < 0) {
          for (std::vector<int>& g : grow_groups(c)) {
            corners.push_back(g.size() == 1 ? quad_corners(g[0]) : std::array<int, 4>{-1, -1, -1, -1});
            faces.push_back(std::move(g));
            kept_from.push_back(-1);
          }
          continue;
        }
        for (int b : chart_faces_[c]) {
          faces.push_back({b});
          corners.push_back(quad_corners(b));
          kept_from.push_back(-1);
        }
      } else {
        faces.push_back(chart_faces_[c]);
        corners.push_back(chart_corners_[c]);
        kept_from.push_back(c);
      }
    }
    if (!dissolved) return;
    chart_faces_ = std::move(faces);
    chart_corners_ = std::move(corners);
    index_charts();
    group_triangles();
    std::vector<ChartWork> old = std::move(charts_);
    charts_.assign(chart_faces_.size(), ChartWork{});
    tbb::parallel_for(0, n_charts(), [&](int c) {
      if (kept_from[c] >= 0) charts_[c] = std::move(old[kept_from[c]]);
      else choose_camera(c);
    });
  }

  // The quads of chart c in edge-connected groups grown greedily (quads in base-face order, each
  // group from its first free quad, a neighbour joining while every triangle of every level of the
  // group faces the group's mean normal by more than kGroupFacing): a region that folds along
  // every view becomes two or three charts rather than one per quad (fewer charts, fewer seams, and
  // a coarse LOD of fewer triangles).
  std::vector<std::vector<int>> grow_groups(int c) const {
    constexpr double kGroupFacing = 0.05;
    const std::vector<int>& faces = chart_faces_[c];
    const int n = static_cast<int>(faces.size());
    std::unordered_map<int, int> index;
    for (int i = 0; i < n; ++i) index.emplace(faces[i], i);
    // Each quad's level triangles (unit normals, areas) and its area-weighted normal.
    std::vector<std::vector<std::pair<Vec3, double>>> tris(static_cast<std::size_t>(n));
    std::vector<Vec3> sum(static_cast<std::size_t>(n), Vec3::Zero());
    for_chart_tris(c, [&](int k, int t) {
      const auto it = index.find(hier_.face_base[k][levels_[k].tri_face[t]]);
      if (it == index.end() || !(levels_[k].tri_area[t] > 0)) return;
      tris[it->second].emplace_back(levels_[k].tri_normal[t], levels_[k].tri_area[t]);
      sum[it->second] += levels_[k].tri_normal[t] * levels_[k].tri_area[t];
    });
    // Edge neighbours among the chart's quads (M_H0 edges).
    const PolyMesh& m0 = hier_.levels[0];
    std::unordered_map<std::uint64_t, std::vector<int>> edge_faces;
    for (int i = 0; i < n; ++i) {
      const auto fv = m0.face(faces[i]);
      for (std::size_t j = 0; j < fv.size(); ++j) {
        int a = fv[j], b = fv[(j + 1) % fv.size()];
        if (a > b) std::swap(a, b);
        edge_faces[(static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b)].push_back(i);
      }
    }
    std::vector<std::vector<int>> nb(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const auto fv = m0.face(faces[i]);
      for (std::size_t j = 0; j < fv.size(); ++j) {
        int a = fv[j], b = fv[(j + 1) % fv.size()];
        if (a > b) std::swap(a, b);
        for (int o : edge_faces[(static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b)])
          if (o != i && std::find(nb[i].begin(), nb[i].end(), o) == nb[i].end()) nb[i].push_back(o);
      }
      std::sort(nb[i].begin(), nb[i].end());
    }
    std::vector<int> group_of(static_cast<std::size_t>(n), -1);
    std::vector<std::vector<int>> groups;
    for (int s = 0; s < n; ++s) {
      if (group_of[s] >= 0) continue;
      const int g = static_cast<int>(groups.size());
      std::vector<int> members{s};
      group_of[s] = g;
      Vec3 total = sum[s];
      for (bool grew = true; grew;) {
        grew = false;
        std::vector<int> cand;
        for (int i : members)
          for (int o : nb[i])
            if (group_of[o] < 0) cand.push_back(o);
        std::sort(cand.begin(), cand.end());
        cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
        // Best first: the neighbour that keeps the group's worst-facing triangle the most upright.
        int best = -1;
        double best_facing = kGroupFacing;
        for (int o : cand) {
          const Vec3 t = total + sum[o];
          if (!(t.norm() > 0)) continue;
          const Vec3 dir = t.normalized();
          double facing = 1;
          for (int i : members)
            for (const auto& [nrm, area] : tris[i]) facing = std::min(facing, nrm.dot(dir));
          for (const auto& [nrm, area] : tris[o]) facing = std::min(facing, nrm.dot(dir));
          if (facing > best_facing) {
            best_facing = facing;
            best = o;
          }
        }
        if (best >= 0) {
          members.push_back(best);
          group_of[best] = g;
          total += sum[best];
          grew = true;
        }
      }
      groups.push_back(std::move(members));
    }
    std::vector<std::vector<int>> out;
    for (auto& g : groups) {
      std::sort(g.begin(), g.end());
      std::vector<int> b;
      for (int i : g) b.push_back(faces[i]);
      out.push_back(std::move(b));
    }
    return out;
  }

  bool has_blocks() const {
    for (const auto& f : chart_faces_)
      if (f.size() > 1) return true;
    return false;
  }

  // Expected covered texels / atlas texels at a density: each chart's content rectangle times the
  // fraction of it its finest level covers (1 for the patch grid, which fills its rectangle).
  double coverage_estimate(double density) const {
    double covered = 0;
    for (const ChartWork& cw : charts_) {
      const double fill = cw.projection == ChartProjection::patch_uv ? 1.0 : cw.fill;
      covered += fill * std::max((cw.qmax - cw.qmin).prod(), 0.0);
    }
    return covered * density * density / (static_cast<double>(atlas_w_) * atlas_h_);
  }

  // The chart layout state, to try an alternative and go back.
  struct Layout {
    std::vector<std::vector<int>> chart_faces;
    std::vector<std::array<int, 4>> chart_corners;
    std::vector<ChartWork> charts;
    PackResult pack;
    int w = 0, h = 0;
  };
  Layout save_layout() const { return {chart_faces_, chart_corners_, charts_, pack_, atlas_w_, atlas_h_}; }
  void restore_layout(Layout&& l) {
    chart_faces_ = std::move(l.chart_faces);
    chart_corners_ = std::move(l.chart_corners);
    charts_ = std::move(l.charts);
    pack_ = std::move(l.pack);
    atlas_w_ = l.w;
    atlas_h_ = l.h;
    index_charts();
    group_triangles();
  }

  void validate() {
    if (hier_.levels.empty()) throw std::invalid_argument("build_atlas: the hierarchy has no levels");
    if (opt_.gutter < 0 || opt_.gutter > 64) throw std::invalid_argument("build_atlas: gutter must be in [0, 64]");
    if (opt_.align < 1 || opt_.align > 64 || (opt_.align & (opt_.align - 1)) != 0)
      throw std::invalid_argument("build_atlas: align must be a power of two in [1, 64]");
    if (!(opt_.texel_density > 0) && (opt_.atlas_size < 16 || opt_.atlas_size > opt_.max_atlas_size))
      throw std::invalid_argument("build_atlas: atlas_size must be in [16, max_atlas_size]");
    if (!std::isfinite(opt_.texel_density) || opt_.texel_density < 0)
      throw std::invalid_argument("build_atlas: texel_density must be finite and >= 0");
    n_base_ = domain_.base.n_faces();
    if (n_base_ <= 0) n_base_ = hier_.levels[0].n_faces();
    if (hier_.face_base.size() != hier_.levels.size())
      throw std::invalid_argument("build_atlas: face_base needs one entry per level");
    for (std::size_t k = 0; k < hier_.levels.size(); ++k) {
      if (static_cast<int>(hier_.face_base[k].size()) != hier_.levels[k].n_faces())
        throw std::invalid_argument("build_atlas: face_base[" + std::to_string(k) + "] size differs from the level's faces");
      for (int b : hier_.face_base[k])
        if (b < 0 || b >= n_base_) throw std::invalid_argument("build_atlas: face_base entry out of range");
      for (int v : hier_.levels[k].face_vertices)
        if (v < 0 || v >= hier_.levels[k].n_vertices()) throw std::invalid_argument("build_atlas: level vertex index out of range");
    }
    if (hier_.levels[0].n_faces() != n_base_)
      throw std::invalid_argument("build_atlas: level 0 must have one face per face of M_H0");
    if (!domain_.triangle_base_face.empty() && domain_.triangle_base_face.size() != input_.triangles.size())
      throw std::invalid_argument("build_atlas: triangle_base_face must be empty or one entry per input triangle");
  }

  int n_charts() const { return static_cast<int>(chart_faces_.size()); }

  std::array<int, 4> quad_corners(int b) const {
    const auto fv = hier_.levels[0].face(b);
    if (fv.size() != 4) return {-1, -1, -1, -1};
    return {fv[0], fv[1], fv[2], fv[3]};
  }

  void index_charts() {
    base_chart_.assign(static_cast<std::size_t>(n_base_), -1);
    for (int c = 0; c < n_charts(); ++c)
      for (int b : chart_faces_[c]) base_chart_[b] = c;
  }

  // Charts: 2 x 2 blocks of M_H0 quads around interior valence-4 vertices whose four quads lie in one
  // region (the quads of one quadrangulated M_B face, §4.1), chosen greedily, flattest first; the
  // remaining quads are charts of their own.
  void form_charts() {
    if (opt_.region_charts && domain_.base_face_region.size() == static_cast<std::size_t>(n_base_)) {
      // One chart per region of M_B (a disk, a height field along its normal by the shape test):
      // charts in base-face order of their first face; no outer corners (not a quad patch).
      chart_faces_.clear();
      chart_corners_.clear();
      std::unordered_map<int, int> region_chart;
      for (int b = 0; b < n_base_; ++b) {
        const int r = domain_.base_face_region[b];
        const auto it = r >= 0 ? region_chart.find(r) : region_chart.end();
        if (it != region_chart.end()) {
          chart_faces_[it->second].push_back(b);
          continue;
        }
        if (r >= 0) region_chart.emplace(r, static_cast<int>(chart_faces_.size()));
        chart_faces_.push_back({b});
        chart_corners_.push_back(r >= 0 ? std::array<int, 4>{-1, -1, -1, -1} : quad_corners(b));
      }
      // A region of one quad keeps its corners (the projective basis and the grid apply to it).
      for (std::size_t c = 0; c < chart_faces_.size(); ++c)
        if (chart_faces_[c].size() == 1) chart_corners_[c] = quad_corners(chart_faces_[c][0]);
      index_charts();
      return;
    }
    const PolyMesh& m0 = hier_.levels[0];
    const bool blocks = opt_.block_charts;
    std::vector<std::vector<int>> vf(static_cast<std::size_t>(m0.n_vertices()));
    for (int f = 0; f < m0.n_faces(); ++f)
      for (int v : m0.face(f)) vf[v].push_back(f);
    struct Candidate {
      double score;
      int v;
      std::array<int, 4> faces, corners;
    };
    std::vector<Candidate> cand;
    const bool regions = domain_.base_face_region.size() == static_cast<std::size_t>(n_base_);
    for (int v = 0; blocks && v < m0.n_vertices(); ++v) {
      if (vf[v].size() != 4) continue;
      bool ok = true;
      for (int f : vf[v]) ok = ok && m0.face_size(f) == 4;
      if (!ok) continue;
      if (regions)
        for (int f : vf[v]) ok = ok && domain_.base_face_region[f] == domain_.base_face_region[vf[v][0]];
      if (!ok) continue;
      // Walk the fan: face [v, a, c, b] is followed by the face starting [v, b, ...].
      auto rot = [&](int f) {
        const auto fv = m0.face(f);
        int r = 0;
        while (fv[r] != v) ++r;
        return std::array<int, 4>{fv[r], fv[(r + 1) % 4], fv[(r + 2) % 4], fv[(r + 3) % 4]};
      };
      Candidate cd{0, v, {}, {}};
      int f = vf[v][0];
      for (int i = 0; i < 4 && ok; ++i) {
        const auto q = rot(f);
        cd.faces[i] = f;
        cd.corners[i] = q[2];
        int next = -1;
        for (int g : vf[v])
          if (rot(g)[1] == q[3]) next = g;
        if (next < 0) ok = false;
        f = next;
      }
      if (!ok || f != cd.faces[0]) continue;
      std::array<int, 4> sorted = cd.faces;
      std::sort(sorted.begin(), sorted.end());
      if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) continue;
      // Flatness: smallest cosine between the four quad normals and their mean.
      Vec3 n[4], mean = Vec3::Zero();
      for (int i = 0; i < 4; ++i) {
        const auto fv = m0.face(cd.faces[i]);
        n[i] = (m0.positions[fv[2]] - m0.positions[fv[0]]).cross(m0.positions[fv[3]] - m0.positions[fv[1]]);
        n[i] = n[i].norm() > 0 ? Vec3(n[i].normalized()) : Vec3::Zero();
        mean += n[i];
      }
      if (!(mean.norm() > 0)) continue;
      mean.normalize();
      cd.score = 1;
      for (int i = 0; i < 4; ++i) cd.score = std::min(cd.score, n[i].dot(mean));
      if (cd.score < opt_.block_min_cosine) continue;
      cand.push_back(cd);
    }
    std::sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) {
      return a.score > b.score || (a.score == b.score && a.v < b.v);
    });
    std::vector<char> used(static_cast<std::size_t>(n_base_), 0);
    std::vector<int> block_of(static_cast<std::size_t>(n_base_), -1);
    std::vector<Candidate> chosen;
    for (const Candidate& cd : cand) {
      bool free = true;
      for (int f : cd.faces) free = free && !used[f];
      if (!free) continue;
      for (int f : cd.faces) {
        used[f] = 1;
        block_of[f] = static_cast<int>(chosen.size());
      }
      chosen.push_back(cd);
    }
    // Charts in base-face order of their first face.
    chart_faces_.clear();
    chart_corners_.clear();
    std::vector<char> emitted(chosen.size(), 0);
    for (int b = 0; b < n_base_; ++b) {
      if (block_of[b] < 0) {
        chart_faces_.push_back({b});
        chart_corners_.push_back(quad_corners(b));
      } else if (!emitted[block_of[b]]) {
        emitted[block_of[b]] = 1;
        const Candidate& cd = chosen[block_of[b]];
        chart_faces_.push_back({cd.faces.begin(), cd.faces.end()});
        chart_corners_.push_back(cd.corners);
      }
    }
    index_charts();
  }

  void group_triangles() {
    // Per level: base face -> triangles (CSR, in triangle order).
    chart_tris_.resize(levels_.size());
    chart_first_.resize(levels_.size());
    for (std::size_t k = 0; k < levels_.size(); ++k) {
      auto& first = chart_first_[k];
      first.assign(static_cast<std::size_t>(n_charts()) + 1, 0);
      const auto& lt = levels_[k];
      for (std::size_t t = 0; t < lt.tris.size(); ++t) ++first[chart_of(k, lt.tri_face[t]) + 1];
      for (int c = 0; c < n_charts(); ++c) first[c + 1] += first[c];
      auto& list = chart_tris_[k];
      list.resize(lt.tris.size());
      std::vector<int> fill(first.begin(), first.end() - 1);
      for (std::size_t t = 0; t < lt.tris.size(); ++t) list[fill[chart_of(k, lt.tri_face[t])]++] = static_cast<int>(t);
    }
    // Input triangles per base face: summed area vectors.
    input_normal_sum_.assign(static_cast<std::size_t>(n_charts()), Vec3::Zero());
    input_tris_.assign(static_cast<std::size_t>(n_charts()), {});
    if (!domain_.triangle_base_face.empty()) {
      for (std::size_t t = 0; t < input_.triangles.size(); ++t) {
        const int b = domain_.triangle_base_face[t];
        if (b < 0 || b >= n_base_) continue;
        const int c = base_chart_[b];
        const auto& tr = input_.triangles[t];
        const Vec3 n = (input_.positions[tr[1]] - input_.positions[tr[0]]).cross(input_.positions[tr[2]] - input_.positions[tr[0]]);
        if (!n.allFinite()) continue;
        input_normal_sum_[c] += n;
        input_tris_[c].push_back(static_cast<int>(t));
      }
    }
  }

  int chart_of(std::size_t k, int f) const { return base_chart_[hier_.face_base[k][f]]; }

  template <class F> void for_chart_tris(int c, F&& f) const {
    for (std::size_t k = 0; k < levels_.size(); ++k)
      for (int i = chart_first_[k][c]; i < chart_first_[k][c + 1]; ++i) f(static_cast<int>(k), chart_tris_[k][i]);
  }

  // Smallest cosine between view and the chart's level triangle normals (area-weighted tolerance).
  double min_facing(int c, const Vec3& view) const {
    double worst = 1;
    for_chart_tris(c, [&](int k, int t) {
      if (levels_[k].tri_area[t] <= 0) return;
      worst = std::min(worst, levels_[k].tri_normal[t].dot(view));
    });
    return worst;
  }

  // Every chart's camera, in parallel: choose_camera(c) writes charts_[c] only.
  void choose_cameras() {
    tbb::parallel_for(0, n_charts(), [&](int c) { choose_camera(c); });
  }

  void choose_camera(int c) {
    ChartWork& cw = charts_[c];
    std::vector<Vec3> candidates;
    if (input_normal_sum_[c].norm() > 0) candidates.push_back(input_normal_sum_[c].normalized());
    Vec3 level_sum = Vec3::Zero();
    {
      const int k = static_cast<int>(levels_.size()) - 1;
      for (int i = chart_first_[k][c]; i < chart_first_[k][c + 1]; ++i) {
        const int t = chart_tris_[k][i];
        level_sum += levels_[k].tri_normal[t] * levels_[k].tri_area[t];
      }
    }
    if (level_sum.norm() > 0) candidates.push_back(level_sum.normalized());
    {
      const auto fv = chart_corners_[c];
      const auto& P = hier_.levels[0].positions;
      if (fv[0] >= 0) {
        const Vec3 n = (P[fv[2]] - P[fv[0]]).cross(P[fv[3]] - P[fv[1]]);
        if (n.norm() > 0) candidates.push_back(n.normalized());
      }
    }
    if (candidates.empty()) candidates.push_back(Vec3::UnitZ());
    // Max-min search for the last candidate: tilt towards the worst-facing triangle.
    {
      Vec3 n = candidates.size() > 1 ? candidates[1] : candidates[0];
      double step = 0.5;
      for (int it = 0; it < 40; ++it) {
        Vec3 worst_n = n;
        double worst = 2;
        for_chart_tris(c, [&](int k, int t) {
          if (levels_[k].tri_area[t] <= 0) return;
          const double d = levels_[k].tri_normal[t].dot(n);
          if (d < worst) { worst = d; worst_n = levels_[k].tri_normal[t]; }
        });
        if (worst > 0.05) break;
        n = (n + step * worst_n).normalized();
        step *= 0.9;
      }
      candidates.push_back(n);
    }
    cw.one_to_one = false;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (min_facing(c, candidates[i]) > 1e-6) {
        cw.view = candidates[i];
        cw.view_attempt = static_cast<int>(i);
        cw.one_to_one = true;
        break;
      }
    }
    if (!cw.one_to_one) cw.view = candidates[0];
    // Occlusion measure on the input.
    double back = 0, total = 0;
    for (int t : input_tris_[c]) {
      const auto& tr = input_.triangles[t];
      const Vec3 n = (input_.positions[tr[1]] - input_.positions[tr[0]]).cross(input_.positions[tr[2]] - input_.positions[tr[0]]);
      total += 0.5 * n.norm();
      if (n.dot(cw.view) < 0) back += 0.5 * n.norm();
    }
    cw.input_area = total;
    cw.backfacing = total > 0 ? back / total : 0;

    if (!cw.one_to_one && patch_grid(c)) {
      cw.projection = ChartProjection::patch_uv;
      extents(c);
      return;
    }
    orthographic_basis(c);
    extents(c);
    // Patches that cover too little of their rectangle: the projective basis, when it is one-to-one
    // and fills more; below the threshold still, their own grid when that is allowed.
    const double thr = opt_.min_orthographic_fill;
    if (cw.one_to_one && cw.fill < thr && opt_.projective_basis) {
      const ChartWork affine = cw;
      if (!projective_basis(c) || !(cw.fill > affine.fill * 1.001)) cw = affine;
    }
    if (cw.one_to_one && cw.fill < thr && patch_grid(c)) {
      cw.projection = ChartProjection::patch_uv;
      extents(c);
    }
  }

  void orthographic_basis(int c) {
    ChartWork& cw = charts_[c];
    const Mat23 E = image_frame(cw.view);
    // Projected points of every level (y up, (e1, e2) frame).
    // Each vertex once (a vertex is a corner of up to six triangles): the same point set, so the
    // same hull, rectangle and extents, with a fraction of the sorting.
    std::vector<Vec2> pts;
    std::vector<int> ids;
    for (std::size_t k = 0; k < levels_.size(); ++k) {
      const auto& P = hier_.levels[k].positions;
      ids.clear();
      for (int i = chart_first_[k][c]; i < chart_first_[k][c + 1]; ++i)
        for (int v : levels_[k].tris[chart_tris_[k][i]]) ids.push_back(v);
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      for (int v : ids) pts.push_back(E * P[v]);
    }
    const Eigen::Matrix2d F = Eigen::Vector2d(1, -1).asDiagonal();
    auto fill_of = [&](const Eigen::Matrix2d& L) {
      // projected finest area (unit coords) / bounding box area
      const int k = static_cast<int>(levels_.size()) - 1;
      const auto& P = hier_.levels[k].positions;
      double area = 0;
      for (int i = chart_first_[k][c]; i < chart_first_[k][c + 1]; ++i) {
        const auto& tr = levels_[k].tris[chart_tris_[k][i]];
        const Vec2 a = L * (E * P[tr[0]]), b = L * (E * P[tr[1]]), d = L * (E * P[tr[2]]);
        area += 0.5 * std::abs(cross2(b - a, d - a));
      }
      Vec2 lo = Vec2::Constant(1e300), hi = Vec2::Constant(-1e300);
      for (const Vec2& p : pts) {
        const Vec2 q = L * p;
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
      const double box = (hi - lo).prod();
      return box > 0 ? area / box : 0.0;
    };
    const Eigen::Matrix2d R = min_area_rectangle(pts);
    Eigen::Matrix2d L = R;
    cw.projection = ChartProjection::rectangle;
    if (opt_.skewed_basis) {
      // Minimum-area enclosing parallelogram with both side pairs along hull edges (angle between
      // the sides kept above asin(min_skew_sine)); the affine map sends it to a rectangle.
      const std::vector<Vec2> hull = convex_hull(pts);
      const std::size_t h = hull.size();
      std::vector<Vec2> dir;
      std::vector<double> width;
      for (std::size_t i = 0; i < h && h >= 3; ++i) {
        Vec2 d = hull[(i + 1) % h] - hull[i];
        if (!(d.norm() > 0)) continue;
        d.normalize();
        const Vec2 n(-d.y(), d.x());
        double lo = 1e300, hi = -1e300;
        for (const Vec2& q : hull) {
          lo = std::min(lo, n.dot(q));
          hi = std::max(hi, n.dot(q));
        }
        dir.push_back(d);
        width.push_back(hi - lo);
      }
      double best = std::numeric_limits<double>::infinity();
      Eigen::Matrix2d bestL = R;
      for (std::size_t i = 0; i < dir.size(); ++i)
        for (std::size_t j = i + 1; j < dir.size(); ++j) {
          const double sn = std::abs(cross2(dir[i], dir[j]));
          if (sn < opt_.min_skew_sine) continue;
          const double area = width[i] * width[j] / sn;
          if (area < best * (1 - 1e-12)) {
            best = area;
            Eigen::Matrix2d B;
            B.col(0) = dir[i];
            B.col(1) = cross2(dir[i], dir[j]) > 0 ? dir[j] : Vec2(-dir[j]);
            bestL = B.inverse();
          }
        }
      if (std::isfinite(best) && fill_of(bestL) > fill_of(R) * 1.001) {
        L = bestL;
        cw.projection = ChartProjection::skewed;
      }
    }
    cw.unit_map = F * L * E;
    cw.fill = fill_of(L);
  }

  // The projective image basis (ChartProjection::projective): the homography of the image plane that
  // sends the projections of the patch's four outer corners (level 0) onto a rectangle with the
  // patch's mean side lengths. Every level's vertices of the chart must lie where the homography
  // keeps orientation (h.z > 0 with det > 0: triangles keep their orientation, so a one-to-one view
  // stays one-to-one) and the local area scale may vary by at most max_projective_scale. Sets the
  // chart's map, extents and fill; false (chart unchanged) when not applicable.
  bool projective_basis(int c) {
    ChartWork& cw = charts_[c];
    const auto fv = chart_corners_[c];
    if (fv[0] < 0) return false;
    const Mat23 E = image_frame(cw.view);
    const auto& P0 = hier_.levels[0].positions;
    Vec2 a[4];
    for (int i = 0; i < 4; ++i) a[i] = E * P0[fv[i]];
    const double len_u = 0.5 * ((a[1] - a[0]).norm() + (a[2] - a[3]).norm());
    const double len_v = 0.5 * ((a[3] - a[0]).norm() + (a[2] - a[1]).norm());
    if (!(len_u > 0 && len_v > 0)) return false;
    // a convex, counter-clockwise quadrilateral in the view
    for (int i = 0; i < 4; ++i)
      if (!(cross2(a[(i + 1) % 4] - a[i], a[(i + 2) % 4] - a[(i + 1) % 4]) > 0)) return false;
    // corners -> (0, 0), (len_u, 0), (len_u, len_v), (0, len_v), in coordinates centred on the
    // quad and scaled to unit size for the conditioning of the 8 x 8 system (h33 = 1)
    const Vec2 centre = 0.25 * (a[0] + a[1] + a[2] + a[3]);
    const double scale = std::max(len_u, len_v);
    const Vec2 b[4] = {Vec2(0, 0), Vec2(len_u, 0), Vec2(len_u, len_v), Vec2(0, len_v)};
    Eigen::Matrix<double, 8, 8> M;
    Eigen::Matrix<double, 8, 1> r;
    for (int i = 0; i < 4; ++i) {
      const Vec2 x = (a[i] - centre) / scale, y = b[i] / scale;
      M.row(2 * i) << x.x(), x.y(), 1, 0, 0, 0, -y.x() * x.x(), -y.x() * x.y();
      M.row(2 * i + 1) << 0, 0, 0, x.x(), x.y(), 1, -y.y() * x.x(), -y.y() * x.y();
      r(2 * i) = y.x();
      r(2 * i + 1) = y.y();
    }
    const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(M);
    if (!lu.isInvertible()) return false;
    const Eigen::Matrix<double, 8, 1> h = lu.solve(r);
    Eigen::Matrix3d Hn;
    Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1;
    if (!Hn.allFinite() || !(Hn.determinant() > 0)) return false;
    Eigen::Matrix3d S_in = Eigen::Matrix3d::Identity(), S_out = Eigen::Matrix3d::Identity();
    S_in.topLeftCorner<2, 2>() /= scale;
    S_in.topRightCorner<2, 1>() = -centre / scale;
    S_out.topLeftCorner<2, 2>() *= scale;
    const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, 1).asDiagonal(); // y down, as the affine bases
    const Eigen::Matrix3d H = flip * S_out * Hn * S_in;
    // every vertex of the chart on the positive side of the horizon, with bounded area scale
    // (det of the homography over h.z^3)
    double wmin = std::numeric_limits<double>::infinity(), wmax = 0;
    bool ok = true;
    for_chart_tris(c, [&](int k, int t) {
      for (int v : levels_[k].tris[t]) {
        const double w = H.row(2).dot((E * hier_.levels[k].positions[v]).homogeneous());
        if (!(w > 0)) ok = false;
        wmin = std::min(wmin, w);
        wmax = std::max(wmax, w);
      }
    });
    if (!ok || !(std::pow(wmax / wmin, 3) <= opt_.max_projective_scale)) return false;
    cw.projection = ChartProjection::projective;
    cw.image = E;
    cw.homography = H;
    // fill: finest projected area / bounding box of every level, in unit coordinates
    extents(c);
    const int kf = static_cast<int>(levels_.size()) - 1;
    double area = 0;
    for (int i = chart_first_[kf][c]; i < chart_first_[kf][c + 1]; ++i) {
      const auto& tr = levels_[kf].tris[chart_tris_[kf][i]];
      const Vec2 p = unit_coords(c, kf, tr[0]), q = unit_coords(c, kf, tr[1]), u = unit_coords(c, kf, tr[2]);
      area += 0.5 * std::abs(cross2(q - p, u - p));
    }
    const double box = (cw.qmax - cw.qmin).prod();
    cw.fill = box > 0 ? area / box : 0.0;
    return true;
  }

  void extents(int c) {
    ChartWork& cw = charts_[c];
    Vec2 lo = Vec2::Constant(1e300), hi = Vec2::Constant(-1e300);
    for (std::size_t k = 0; k < levels_.size(); ++k)
      for (int i = chart_first_[k][c]; i < chart_first_[k][c + 1]; ++i)
        for (int v : levels_[k].tris[chart_tris_[k][i]]) {
          const Vec2 q = unit_coords(c, static_cast<int>(k), v);
          lo = lo.cwiseMin(q);
          hi = hi.cwiseMax(q);
        }
    if (!(lo.x() <= hi.x())) lo = hi = Vec2::Zero();
    cw.qmin = lo;
    cw.qmax = hi;
  }

  Vec2 unit_coords(int c, int k, int v) const {
    const ChartWork& cw = charts_[c];
    if (cw.projection == ChartProjection::patch_uv) return cw.grid[k].at(v);
    if (cw.projection == ChartProjection::projective) {
      const Eigen::Vector3d h = cw.homography * (cw.image * hier_.levels[k].positions[v]).homogeneous();
      return h.head<2>() / h.z();
    }
    return cw.unit_map * hier_.levels[k].positions[v];
  }

  // Fallback: lays the patch's faces of every level on their regular grid. False if some level is not
  // a regular 2^k x 2^k quad grid inside the patch.
  bool patch_grid(int c) {
    ChartWork& cw = charts_[c];
    const int n0 = chart_faces_[c].size() == 1 ? 1 : (chart_faces_[c].size() == 4 ? 2 : 0);
    const auto fv0 = chart_corners_[c];
    if (n0 == 0 || fv0[0] < 0) return false;
    const auto& P0 = hier_.levels[0].positions;
    const double len_u = 0.5 * ((P0[fv0[1]] - P0[fv0[0]]).norm() + (P0[fv0[2]] - P0[fv0[3]]).norm());
    const double len_v = 0.5 * ((P0[fv0[3]] - P0[fv0[0]]).norm() + (P0[fv0[2]] - P0[fv0[1]]).norm());
    cw.grid.assign(levels_.size(), {});
    for (std::size_t k = 0; k < levels_.size(); ++k) {
      const PolyMesh& mesh = hier_.levels[k];
      std::vector<int> faces;
      for (int i = chart_first_[k][c]; i < chart_first_[k][c + 1]; ++i) {
        const int f = levels_[k].tri_face[chart_tris_[k][i]];
        if (faces.empty() || faces.back() != f) faces.push_back(f);
      }
      const long long n = static_cast<long long>(n0) << k;
      if (static_cast<long long>(faces.size()) != n * n) return false;
      std::unordered_map<std::uint64_t, int> edge_face;
      std::unordered_map<int, int> uses;
      for (int f : faces) {
        if (mesh.face_size(f) != 4) return false;
        const auto fv = mesh.face(f);
        for (int i = 0; i < 4; ++i) {
          edge_face[(static_cast<std::uint64_t>(fv[i]) << 32) | static_cast<std::uint32_t>(fv[(i + 1) % 4])] = f;
          ++uses[fv[i]];
        }
      }
      // The grid corner nearest to M_H0 corner 0 starts the walk.
      int start_v = -1;
      double best = 1e300;
      for (int f : faces)
        for (int v : mesh.face(f))
          if (uses[v] == 1) {
            const double d = (mesh.positions[v] - P0[fv0[0]]).squaredNorm();
            if (d < best || (d == best && v < start_v)) { best = d; start_v = v; }
          }
      if (start_v < 0) return false;
      auto owner = [&](int a, int b) {
        const auto it = edge_face.find((static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b));
        return it == edge_face.end() ? -1 : it->second;
      };
      auto rotated = [&](int f, int first) {
        const auto fv = mesh.face(f);
        std::array<int, 4> q{};
        int r = -1;
        for (int i = 0; i < 4; ++i) if (fv[i] == first) r = i;
        if (r < 0) return std::array<int, 4>{-1, -1, -1, -1};
        for (int i = 0; i < 4; ++i) q[i] = fv[(r + i) % 4];
        return q;
      };
      int start_f = -1;
      for (int f : faces)
        for (int v : mesh.face(f)) if (v == start_v) start_f = f;
      auto& grid = cw.grid[k];
      std::unordered_map<int, int> visited;
      std::vector<std::tuple<int, int, int, int>> queue{{start_f, start_v, 0, 0}};
      const double inv = 1.0 / static_cast<double>(n);
      for (std::size_t qi = 0; qi < queue.size(); ++qi) {
        const auto [f, first, i, j] = queue[qi];
        if (visited.count(f)) continue;
        visited[f] = 1;
        const auto q = rotated(f, first);
        if (q[0] < 0 || i >= n || j >= n) return false;
        const int ii[4] = {i, i + 1, i + 1, i}, jj[4] = {j, j, j + 1, j + 1};
        for (int m = 0; m < 4; ++m) {
          const Vec2 uv(ii[m] * inv * len_u, -jj[m] * inv * len_v);
          const auto it = grid.find(q[m]);
          if (it == grid.end()) grid.emplace(q[m], uv);
          else if ((it->second - uv).norm() > 1e-9 * (len_u + len_v)) return false;
        }
        const int fu = owner(q[2], q[1]);
        if (fu >= 0 && i + 1 < n) queue.emplace_back(fu, q[1], i + 1, j);
        const int fvn = owner(q[3], q[2]);
        if (fvn >= 0 && j + 1 < n) queue.emplace_back(fvn, q[3], i, j + 1);
      }
      if (static_cast<long long>(visited.size()) != n * n) return false;
    }
    return true;
  }

  // Chart rectangles (content + gutters, unrotated) at a density.
  std::vector<PackRect> rects_at(double density) const {
    std::vector<PackRect> rects(charts_.size());
    for (std::size_t c = 0; c < charts_.size(); ++c) {
      const Vec2 ext = (charts_[c].qmax - charts_[c].qmin) * density;
      const int a = std::max(1, opt_.align);
      rects[c].width = (std::max(1, static_cast<int>(std::ceil(ext.x()))) + 2 * opt_.gutter + a - 1) / a * a;
      rects[c].height = (std::max(1, static_cast<int>(std::ceil(ext.y()))) + 2 * opt_.gutter + a - 1) / a * a;
    }
    return rects;
  }

  // pack_rectangles() on the AtlasOptions::align grid: sizes (multiples of align) and the bin in
  // align units, placements back in texels.
  PackResult pack(const std::vector<PackRect>& rects, int width, int height) const {
    const int a = std::max(1, opt_.align);
    if (a == 1) return pack_rectangles(rects, width, height);
    std::vector<PackRect> units(rects.size());
    for (std::size_t i = 0; i < rects.size(); ++i) units[i] = {rects[i].width / a, rects[i].height / a};
    PackResult p = pack_rectangles(units, width / a, height / a);
    for (PackPlacement& pl : p.placements) {
      pl.x *= a;
      pl.y *= a;
    }
    p.used_width *= a;
    p.used_height *= a;
    return p;
  }

  double choose_density() {
    double area = 0;
    for (const ChartWork& cw : charts_) area += std::max((cw.qmax - cw.qmin).prod(), 0.0);
    if (!(area > 0)) area = 1;
    if (opt_.texel_density > 0) {
      const double d = opt_.texel_density;
      const auto rects = rects_at(d);
      double rect_area = 0;
      for (const PackRect& r : rects) rect_area += static_cast<double>(r.width) * r.height;
      int size = std::max(16, static_cast<int>(std::ceil(std::sqrt(rect_area))));
      for (;;) {
        size = (size + 3) / 4 * 4;
        if (size > opt_.max_atlas_size)
          throw ProcessingError("atlas: charts at texel density " + std::to_string(d) + " do not fit in " +
                                std::to_string(opt_.max_atlas_size) + " texels");
        pack_ = pack(rects, size, size);
        if (pack_.success) break;
        size = static_cast<int>(std::ceil(size * 1.02)) + 4;
      }
      atlas_w_ = atlas_h_ = size;
      return d;
    }
    const int S = opt_.atlas_size;
    atlas_w_ = atlas_h_ = S;
    double hi = S / std::sqrt(area);
    double lo = hi;
    PackResult lo_pack;
    for (int it = 0; it < 60; ++it) {
      lo *= 0.7;
      lo_pack = pack(rects_at(lo), S, S);
      if (lo_pack.success) break;
    }
    if (!lo_pack.success)
      throw ProcessingError("atlas: " + std::to_string(charts_.size()) + " charts with gutter " +
                            std::to_string(opt_.gutter) + " do not fit in " + std::to_string(S) + " texels");
    for (int it = 0; it < 32 && hi - lo > 2e-3 * lo; ++it) {
      const double mid = 0.5 * (lo + hi);
      PackResult p = pack(rects_at(mid), S, S);
      if (p.success) { lo = mid; lo_pack = std::move(p); }
      else hi = mid;
    }
    pack_ = std::move(lo_pack);
    return lo;
  }

  void fill_charts(AtlasLayout& layout, double density) {
    const auto rects = rects_at(density);
    const int G = opt_.gutter;
    for (std::size_t c = 0; c < charts_.size(); ++c) {
      ChartWork& cw = charts_[c];
      cw.w = rects[c].width;
      cw.h = rects[c].height;
      cw.x = pack_.placements[c].x;
      cw.y = pack_.placements[c].y;
      cw.rotated = pack_.placements[c].rotated;
      // content: centred in the ceil'd box
      const Vec2 ext = (cw.qmax - cw.qmin) * density;
      const Vec2 pad(0.5 * ((cw.w - 2 * G) - ext.x()), 0.5 * ((cw.h - 2 * G) - ext.y()));
      // local = density * (q - qmin) + G + pad
      Eigen::Matrix2d A = density * Eigen::Matrix2d::Identity();
      Vec2 b = -density * cw.qmin + Vec2(G + pad.x(), G + pad.y());
      if (cw.rotated) { // (lx, ly) -> (h - ly, lx)
        Eigen::Matrix2d Rq;
        Rq << 0, -1, 1, 0;
        A = Rq * A;
        b = Rq * b + Vec2(cw.h, 0);
      }
      cw.place_linear = A;
      cw.place_offset = b + Vec2(cw.x, cw.y);
      Chart ch;
      ch.base_face = chart_faces_[c][0];
      ch.base_faces = chart_faces_[c];
      ch.region = static_cast<std::size_t>(ch.base_face) < domain_.base_face_region.size() ? domain_.base_face_region[ch.base_face] : -1;
      ch.projection = cw.projection;
      ch.view = cw.view;
      if (cw.projection == ChartProjection::projective) {
        Eigen::Matrix3d place = Eigen::Matrix3d::Identity();
        place.topLeftCorner<2, 2>() = cw.place_linear;
        place.topRightCorner<2, 1>() = cw.place_offset;
        ch.to_image = cw.image;
        ch.homography = place * cw.homography;
      } else if (cw.projection != ChartProjection::patch_uv) {
        ch.to_texel = cw.place_linear * cw.unit_map;
        ch.offset = cw.place_offset;
      }
      ch.x = cw.x;
      ch.y = cw.y;
      ch.width = cw.rotated ? cw.h : cw.w;
      ch.height = cw.rotated ? cw.w : cw.h;
      ch.rotated = cw.rotated;
      ch.one_to_one = cw.one_to_one || cw.projection == ChartProjection::patch_uv;
      ch.view_attempt = cw.view_attempt;
      ch.backfacing_fraction = cw.backfacing;
      ch.input_area = cw.input_area;
      layout.charts.push_back(ch);
      AtlasStats& st = layout.stats;
      ++st.charts;
      if (cw.projection == ChartProjection::skewed) ++st.skewed_charts;
      if (cw.projection == ChartProjection::rectangle) ++st.rectangle_charts;
      if (cw.projection == ChartProjection::projective) ++st.projective_charts;
      if (cw.projection == ChartProjection::patch_uv) (cw.one_to_one ? ++st.grid_charts : ++st.fallback_charts);
      if (cw.view_attempt > 0 || !cw.one_to_one) ++st.retried_charts;
      if (cw.backfacing > 0.01) ++st.occluded_charts;
    }
    if (layout.stats.fallback_charts > 0)
      log_message(opt_.log, LogLevel::info, "atlas: " + std::to_string(layout.stats.fallback_charts) +
                                                " charts fold along every view; they use the patch (u, v)");
    int folded = 0;
    for (const ChartWork& cw : charts_) folded += !cw.one_to_one && cw.projection != ChartProjection::patch_uv;
    if (folded > 0)
      log_message(opt_.log, LogLevel::warning, "atlas: " + std::to_string(folded) + " charts fold and are not regular grids");
  }

  Vec2 texel_of(int c, int k, int v) const {
    const ChartWork& cw = charts_[c];
    return cw.place_linear * unit_coords(c, k, v) + cw.place_offset;
  }

  LevelMesh level_mesh(int k) const {
    const PolyMesh& mesh = hier_.levels[k];
    const LevelTriangles& lt = levels_[k];
    LevelMesh out;
    out.level = k;
    const std::size_t nt = lt.tris.size();
    out.indices.reserve(nt * 3);
    out.triangle_face.reserve(nt);
    out.triangle_chart.reserve(nt);
    std::vector<int> first_chart(mesh.positions.size(), -1), first_out(mesh.positions.size(), -1);
    std::unordered_map<std::uint64_t, int> extra;
    const double sx = 1.0 / atlas_w_, sy = 1.0 / atlas_h_;
    auto vertex_for = [&](int v, int c) {
      if (first_chart[v] == c) return first_out[v];
      if (first_chart[v] >= 0) {
        const std::uint64_t key = (static_cast<std::uint64_t>(v) << 32) | static_cast<std::uint32_t>(c);
        const auto it = extra.find(key);
        if (it != extra.end()) return it->second;
      }
      const int id = static_cast<int>(out.positions.size());
      out.positions.push_back(mesh.positions[v].cast<float>());
      out.normals.push_back(lt.vertex_normal[v].cast<float>());
      const Vec2 t = texel_of(c, k, v);
      out.uvs.emplace_back(static_cast<float>(t.x() * sx), static_cast<float>(t.y() * sy));
      out.vertex_source.push_back(v);
      if (first_chart[v] < 0) { first_chart[v] = c; first_out[v] = id; }
      else extra.emplace((static_cast<std::uint64_t>(v) << 32) | static_cast<std::uint32_t>(c), id);
      return id;
    };
    for (std::size_t t = 0; t < nt; ++t) {
      const int f = lt.tri_face[t];
      const int c = chart_of(static_cast<std::size_t>(k), f);
      for (int i = 0; i < 3; ++i) out.indices.push_back(static_cast<std::uint32_t>(vertex_for(lt.tris[t][i], c)));
      out.triangle_face.push_back(f);
      out.triangle_chart.push_back(c);
    }
    // Tangents (Lengyel): accumulate dP/du and dP/dv per vertex, in triangle order.
    const std::size_t nv = out.positions.size();
    std::vector<Vec3> su(nv, Vec3::Zero()), sv(nv, Vec3::Zero());
    for (std::size_t t = 0; t < nt; ++t) {
      const std::uint32_t* id = &out.indices[3 * t];
      const Vec3 p0 = mesh.positions[out.vertex_source[id[0]]];
      const Vec3 e1 = mesh.positions[out.vertex_source[id[1]]] - p0, e2 = mesh.positions[out.vertex_source[id[2]]] - p0;
      const Vec2 t0 = texel_of(out.triangle_chart[t], k, out.vertex_source[id[0]]);
      const Vec2 d1 = texel_of(out.triangle_chart[t], k, out.vertex_source[id[1]]) - t0;
      const Vec2 d2 = texel_of(out.triangle_chart[t], k, out.vertex_source[id[2]]) - t0;
      const double det = cross2(d1, d2);
      if (std::abs(det) < 1e-300) continue;
      const double r = 1.0 / det;
      const Vec3 dpdu = (e1 * d2.y() - e2 * d1.y()) * r;
      const Vec3 dpdv = (e2 * d1.x() - e1 * d2.x()) * r;
      const double w = 0.5 * e1.cross(e2).norm(); // area weight
      for (int i = 0; i < 3; ++i) {
        su[id[i]] += w * dpdu.normalized();
        sv[id[i]] += w * dpdv.normalized();
      }
    }
    out.tangents.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      const Vec3 n = out.normals[v].cast<double>();
      Vec3 t = su[v] - n * n.dot(su[v]);
      if (!(t.norm() > 1e-20)) {
        Vec3 e1, e2;
        frame_of(n, e1, e2);
        t = e1;
      }
      t.normalize();
      // glTF: bitangent = cross(N, T) * w points to +Y = up in the image = -dP/dv.
      const double w = n.cross(t).dot(-sv[v]) < 0 ? -1.0 : 1.0;
      out.tangents[v] = Vec4f(static_cast<float>(t.x()), static_cast<float>(t.y()), static_cast<float>(t.z()), static_cast<float>(w));
    }
    return out;
  }

  const TriangleMesh& input_;
  const Domain& domain_;
  const Hierarchy& hier_;
  const AtlasOptions& opt_;
  int n_base_ = 0;
  std::vector<LevelTriangles> levels_;
  std::vector<std::vector<int>> chart_tris_, chart_first_;
  std::vector<std::vector<int>> chart_faces_;     // chart -> faces of M_H0
  std::vector<std::array<int, 4>> chart_corners_; // chart -> outer corners (level-0 vertices, ccw) or -1
  std::vector<int> base_chart_;                   // face of M_H0 -> chart
  std::vector<Vec3> input_normal_sum_;
  std::vector<std::vector<int>> input_tris_;
  std::vector<ChartWork> charts_;
  PackResult pack_;
  int atlas_w_ = 0, atlas_h_ = 0;
};

} // namespace

AtlasLayout build_atlas(const TriangleMesh& input, const Domain& domain, const Hierarchy& hierarchy,
                        const AtlasOptions& options) {
  return AtlasBuilder(input, domain, hierarchy, options).run();
}

double atlas_coverage(const LevelMesh& mesh, int width, int height, long long* overlap_texels) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("atlas_coverage: size must be positive");
  // Per texel: 0, 1 or 2 (= two or more) triangles containing its centre. Triangles in parallel;
  // the saturating count is order-independent, so the result does not depend on the schedule.
  std::vector<std::uint8_t> count(static_cast<std::size_t>(width) * height, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.n_triangles(), 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t t = range.begin(); t < range.end(); ++t) {
      Vec2 p[3];
      for (int i = 0; i < 3; ++i) {
        const Vec2f& uv = mesh.uvs[mesh.indices[3 * t + i]];
        p[i] = Vec2(uv.x() * static_cast<double>(width), uv.y() * static_cast<double>(height));
      }
      const double d = cross2(p[1] - p[0], p[2] - p[0]);
      if (std::abs(d) < 1e-14) continue;
      const double inv_d = 1 / d;
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}) - 0.5)));
      const int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}) - 0.5)));
      const int y0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}) - 0.5)));
      const int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}) - 0.5)));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const Vec2 q(x + 0.5, y + 0.5);
          const double w1 = cross2(q - p[0], p[2] - p[0]) * inv_d;
          const double w2 = cross2(p[1] - p[0], q - p[0]) * inv_d;
          const double w0 = 1 - w1 - w2;
          const double eps = 1e-6; // strictly inside: texel centres on shared edges count once at most
          if (w0 > eps && w1 > eps && w2 > eps) {
            std::atomic_ref<std::uint8_t> c(count[static_cast<std::size_t>(y) * width + x]);
            std::uint8_t v = c.load(std::memory_order_relaxed);
            while (v < 2 && !c.compare_exchange_weak(v, static_cast<std::uint8_t>(v + 1), std::memory_order_relaxed)) {
            }
          }
        }
    }
  });
  long long covered = 0, overlap = 0;
  for (std::uint8_t c : count) {
    covered += c > 0;
    overlap += c > 1;
  }
  if (overlap_texels) *overlap_texels = overlap;
  return static_cast<double>(covered) / (static_cast<double>(width) * height);
}

} // namespace quadparam
