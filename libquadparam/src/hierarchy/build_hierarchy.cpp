// Progressive resampling, Alg. 3 (§4.2), with constrained resampling of feature and boundary curves
// by arc length (§5), followed by the multiresolution analysis of §4.3 (multires.cpp).
// Boier-Martin, Rushmeier & Jin, SGP 2004. project() is the normal-shooting / closest-point scheme
// of [31] (rays both ways, nearest hit within a bound that faces the same way and lies in the
// vertex's part of the domain, closest point as fallback; vertices of faces that end up against the
// input normal are untangled by moving them to the projected centroid of their neighbours, then
// one by one to the centre of their kernel in the tangent plane);
// regularize() is tangential Laplacian smoothing [37] with constraint vertices fixed.
#include "quadparam/hierarchy/build_hierarchy.h"

#include "quadparam/hierarchy/multires.h"
#include "quadparam/metrics/self_intersection.h"
#include "quadparam/metrics/surface_distance.h"

#include "hierarchy/multires_internal.h"
#include "hierarchy/poly_adjacency.h"
#include "internal/edge_key.h"
#include "internal/flip_rule.h"
#include "internal/spatial_order.h"
#include "internal/subdivision.h"
#include "internal/triangle_geometry.h"

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>

namespace quadparam {

namespace {

using hierarchy_detail::PolyAdjacency;
using hierarchy_detail::face_vector_area;
using hierarchy_detail::face_vector_areas;
using hierarchy_detail::LevelOperators;
using hierarchy_detail::vertex_area_normal;

using internal::edge_key;

// A constraint curve parameterized by normalized arc length.
struct Curve {
  std::vector<Vec3> points;
  std::vector<double> cumulative; // arc length at each point / total
  Vec3 at(double s) const {
    if (points.size() == 1 || cumulative.back() <= 0) return points.front();
    s = std::clamp(s, 0.0, 1.0);
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), s);
    std::size_t i = static_cast<std::size_t>(it - cumulative.begin());
    if (i == 0) return points.front();
    if (i >= points.size()) return points.back();
    const double s0 = cumulative[i - 1], s1 = cumulative[i];
    const double w = s1 > s0 ? (s - s0) / (s1 - s0) : 0.0;
    return (1 - w) * points[i - 1] + w * points[i];
  }
};

// A constraint edge of the current level and the stretch of its curve it covers.
struct CurveEdge {
  int a = -1, b = -1;    // vertices of the current level
  int curve = -1;        // -1: no curve (the edge point is projected)
  double sa = 0, sb = 1; // curve parameter at a and b
};

// A corner of a face around a vertex v, as an affine function of v's position in v's tangent plane:
// value(s, u) = a s + b u + c, scaled so that (a, b) is a unit vector (c is then the signed distance of
// the plane's origin from the line where the corner degenerates).
struct CornerLine {
  double a = 0, b = 0, c = 0;
};

// chebyshev_centre() tries every triple of lines: O(n^4). Its callers leave a vertex with more
// corner lines than this where it is (valence above ~32: the centre of a fan-triangulated cap can
// reach several hundred) and count it; the test scans' domains have at most 8 faces (16 lines).
constexpr std::size_t kMaxKernelLines = 64;

// The Chebyshev centre of the region where every line is positive, inside the box |s|, |u| <= box:
// (s, u) maximizing t = min_i value_i(s, u) (a linear programme in (s, u, t), solved exactly by
// enumerating the vertices of its feasible set: every optimum has three active constraints).
// Deterministic. Returns t, writes the centre.
double chebyshev_centre(std::vector<CornerLine> lines, double box, double& s_out, double& u_out) {
  lines.push_back({1, 0, box});
  lines.push_back({-1, 0, box});
  lines.push_back({0, 1, box});
  lines.push_back({0, -1, box});
  const std::size_t n = lines.size();
  double best = -std::numeric_limits<double>::infinity();
  s_out = u_out = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k) {
        // a s + b u + c = t on the three lines: the differences of lines i-j and i-k give (s, u)
        const CornerLine &li = lines[i], &lj = lines[j], &lk = lines[k];
        const double a1 = li.a - lj.a, b1 = li.b - lj.b, r1 = lj.c - li.c;
        const double a2 = li.a - lk.a, b2 = li.b - lk.b, r2 = lk.c - li.c;
        const double det = a1 * b2 - a2 * b1;
        if (!(std::abs(det) > 1e-12)) continue;
        const double xs = (r1 * b2 - r2 * b1) / det, xu = (a1 * r2 - a2 * r1) / det;
        const Eigen::Vector3d x(xs, xu, li.a * xs + li.b * xu + li.c);
        if (!(x(2) > best)) continue;
        bool feasible = true;
        for (const CornerLine& c : lines)
          if (c.a * x(0) + c.b * x(1) + c.c < x(2) - 1e-12 * box) {
            feasible = false;
            break;
          }
        if (!feasible) continue;
        best = x(2);
        s_out = x(0);
        u_out = x(1);
      }
  return best;
}

enum class Placement : std::uint8_t { ray, closest, kept, curve, fixed_projected };

class Resampler {
public:
  Resampler(const TriangleMesh& input, const SurfaceQuery& surface, const Domain& domain, const HierarchyOptions& o)
      : input_(input), surface_(surface), domain_(domain), options_(o) {}

  Hierarchy run(std::vector<ResamplingLevelStats>* stats);

private:
  void validate() const;
  void setup_level0();
  void setup_constraints(const PolyMesh& m);
  void apply_curves(PolyMesh& m, ResamplingLevelStats& st);
  //! patches: lay out the patches of faces still folded (off for a projection that another follows)
  void project(PolyMesh& m, const PolyAdjacency& adj, ResamplingLevelStats& st, bool patches = true);
  void untangle_patches(const PolyMesh& m, const PolyAdjacency& adj, std::vector<Vec3>& out, std::vector<Vec3>& n_in,
                        std::vector<Placement>& how, const std::function<bool(int)>& is_flipped,
                        std::vector<int>& flipped, ResamplingLevelStats& st) const;
  //! The input's interpolated vertex normal at barycentrics (u, v) of triangle t (not unit).
  Vec3 input_normal_at(int t, double u, double v) const {
    const auto& tri = input_.triangles[t];
    return (1 - u - v) * input_vertex_normals_[tri[0]] + u * input_vertex_normals_[tri[1]] + v * input_vertex_normals_[tri[2]];
  }
  void regularize(PolyMesh& m, const PolyAdjacency& adj);
  void cover(PolyMesh& m, const PolyAdjacency& adj, ResamplingLevelStats& st, double limit, bool final_level = false);
  void add_edge_samples(double spacing, long long max_samples);
  void refine_curve_edges(const internal::CatmullClarkStep& step);

  const TriangleMesh& input_;
  const SurfaceQuery& surface_;
  const Domain& domain_;
  const HierarchyOptions& options_;
  std::vector<Vec3> input_face_normals_;
  std::vector<Vec3> input_vertex_normals_;
  std::vector<Curve> curves_;
  std::vector<CurveEdge> curve_edges_; // constraint edges of the current level
  std::vector<char> fixed_;            // current level: constraint vertex (not smoothed)
  std::vector<char> on_curve_;         // current level: position comes from a curve
  std::vector<int> face_base_;         // current level: face -> base face
  // base face -> base faces sharing a vertex with it (itself included), CSR; empty when the domain
  // has no triangle_base_face map (then ray hits are not restricted)
  std::vector<int> base_nbr_offsets_, base_nbr_;
  bool restrict_hits_ = false;
  bool hit_allowed(const PolyMesh& m, const PolyAdjacency& adj, int v, int triangle) const;
  // cover()'s input samples (vertices, then triangle centroids), their normals and spatial order,
  // the same at every level: built by the first cover() call
  std::vector<Vec3> cover_points_, cover_normals_;
  std::vector<std::uint32_t> cover_order_;
  std::size_t cover_base_samples_ = 0; // vertices and centroids; after them, points on edges
  double input_diagonal_ = 0; // the input's bounding-box diagonal
  double cover_floor_ = 0;    // options_.cover_distance as a length
};

void Resampler::validate() const {
  const PolyMesh& b = domain_.base;
  if (options_.levels < 1 || options_.levels > 10)
    throw std::invalid_argument("build_hierarchy: levels must be in [1, 10]");
  if (options_.regularize_steps < 0) throw std::invalid_argument("build_hierarchy: regularize_steps must be >= 0");
  if (!(options_.regularize_weight > 0 && options_.regularize_weight <= 1))
    throw std::invalid_argument("build_hierarchy: regularize_weight must be in (0, 1]");
  if (!(options_.projection_bound > 0)) throw std::invalid_argument("build_hierarchy: projection_bound must be > 0");
  if (options_.cover_passes < 0 || !(options_.cover_distance >= 0) || !(options_.cover_coarse_edges >= 0))
    throw std::invalid_argument("build_hierarchy: cover_passes, cover_distance and cover_coarse_edges must be >= 0");
  if (!(options_.cover_edge_angle_deg >= 0) || !(options_.cover_edge_distance >= 0) || options_.cover_edge_min_length < 1 ||
      !(options_.cover_edge_reach >= 0))
    throw std::invalid_argument("build_hierarchy: cover_edge_angle_deg, cover_edge_distance and cover_edge_reach must be "
                                ">= 0, cover_edge_min_length >= 1");
  if (!(options_.cover_min_face_fill >= 0 && options_.cover_min_face_fill < 1))
    throw std::invalid_argument("build_hierarchy: cover_min_face_fill must be in [0, 1)");
  if (options_.untangle_passes < 0 || options_.untangle_kernel_passes < 0 || options_.untangle_patch_rings < 0 ||
      options_.untangle_patch_sweeps < 0 || !(options_.untangle_patch_budget >= 0))
    throw std::invalid_argument("build_hierarchy: untangle_passes, untangle_kernel_passes, untangle_patch_rings and "
                                "untangle_patch_sweeps, untangle_patch_budget must be >= 0");
  if (b.n_faces() <= 0) throw ProcessingError("build_hierarchy: the base domain has no faces");
  if (input_.triangles.empty()) throw std::invalid_argument("build_hierarchy: the input has no triangles");
  if (b.face_offsets.empty() || b.face_offsets.front() != 0 ||
      b.face_offsets.back() != static_cast<int>(b.face_vertices.size()))
    throw std::invalid_argument("build_hierarchy: malformed base face offsets");
  for (int f = 0; f < b.n_faces(); ++f)
    if (b.face_size(f) < 3) throw std::invalid_argument("build_hierarchy: a base face has fewer than 3 vertices");
  for (int v : b.face_vertices)
    if (v < 0 || v >= b.n_vertices()) throw std::invalid_argument("build_hierarchy: base face index out of range");
  for (const auto& e : b.sharp_edges)
    if (e[0] < 0 || e[1] < 0 || e[0] >= b.n_vertices() || e[1] >= b.n_vertices() || e[0] == e[1])
      throw std::invalid_argument("build_hierarchy: base sharp edge index out of range");
  for (int v : b.sharp_vertices)
    if (v < 0 || v >= b.n_vertices()) throw std::invalid_argument("build_hierarchy: base sharp vertex out of range");
  for (const auto& c : domain_.base_curves) {
    if (c.points.empty()) throw std::invalid_argument("build_hierarchy: a constraint curve has no points");
    if (c.ends[0] < 0 || c.ends[1] < 0 || c.ends[0] >= b.n_vertices() || c.ends[1] >= b.n_vertices())
      throw std::invalid_argument("build_hierarchy: constraint curve end out of range");
  }
}

bool Resampler::hit_allowed(const PolyMesh&, const PolyAdjacency& adj, int v, int triangle) const {
  if (!restrict_hits_) return true;
  const int bf = domain_.triangle_base_face[triangle];
  for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) {
    const int f = face_base_[adj.faces[k]];
    for (int j = base_nbr_offsets_[f]; j < base_nbr_offsets_[f + 1]; ++j)
      if (base_nbr_[j] == bf) return true;
  }
  return false;
}

void Resampler::setup_level0() {
  const PolyMesh& b = domain_.base;
  face_base_.resize(b.n_faces());
  for (int f = 0; f < b.n_faces(); ++f) face_base_[f] = f;
  restrict_hits_ = domain_.triangle_base_face.size() == input_.triangles.size();
  for (int t : domain_.triangle_base_face)
    if (t < 0 || t >= b.n_faces()) restrict_hits_ = false;
  if (restrict_hits_) {
    const PolyAdjacency adj(b);
    base_nbr_offsets_.assign(1, 0);
    for (int f = 0; f < b.n_faces(); ++f) {
      std::vector<int> nb;
      for (int v : b.face(f))
        for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) nb.push_back(adj.faces[k]);
      std::sort(nb.begin(), nb.end());
      nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
      base_nbr_.insert(base_nbr_.end(), nb.begin(), nb.end());
      base_nbr_offsets_.push_back(static_cast<int>(base_nbr_.size()));
    }
  }
  std::unordered_map<std::uint64_t, int> sharp;
  for (std::size_t i = 0; i < b.sharp_edges.size(); ++i) sharp.emplace(edge_key(b.sharp_edges[i][0], b.sharp_edges[i][1]), static_cast<int>(i));
  curve_edges_.clear();
  std::vector<int> edge_curve(b.sharp_edges.size(), -1);
  for (const auto& c : domain_.base_curves) {
    const auto it = sharp.find(edge_key(c.ends[0], c.ends[1]));
    if (it == sharp.end())
      throw std::invalid_argument("build_hierarchy: a constraint curve does not follow a sharp edge of the base");
    Curve cv;
    cv.points = c.points;
    cv.cumulative.assign(cv.points.size(), 0.0);
    for (std::size_t i = 1; i < cv.points.size(); ++i)
      cv.cumulative[i] = cv.cumulative[i - 1] + (cv.points[i] - cv.points[i - 1]).norm();
    const double total = cv.cumulative.back();
    if (total > 0)
      for (double& s : cv.cumulative) s /= total;
    curves_.push_back(std::move(cv));
    edge_curve[it->second] = static_cast<int>(curves_.size()) - 1;
  }
  for (std::size_t i = 0; i < b.sharp_edges.size(); ++i) {
    CurveEdge ce;
    ce.curve = edge_curve[i];
    if (ce.curve >= 0) {
      // orient the record along the curve
      const auto& c = domain_.base_curves[ce.curve];
      ce.a = c.ends[0];
      ce.b = c.ends[1];
    } else {
      ce.a = b.sharp_edges[i][0];
      ce.b = b.sharp_edges[i][1];
    }
    ce.sa = 0;
    ce.sb = 1;
    curve_edges_.push_back(ce);
  }
}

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

void Resampler::setup_constraints(const PolyMesh& m) {
  fixed_.assign(m.n_vertices(), 0);
  on_curve_.assign(m.n_vertices(), 0);
  for (const auto& e : m.sharp_edges) fixed_[e[0]] = fixed_[e[1]] = 1;
  for (int v : m.sharp_vertices) fixed_[v] = 1;
  for (const CurveEdge& ce : curve_edges_)
    if (ce.curve >= 0) on_curve_[ce.a] = on_curve_[ce.b] = 1;
}

void Resampler::apply_curves(PolyMesh& m, ResamplingLevelStats& st) {
  std::vector<char> done(m.n_vertices(), 0);
  for (const CurveEdge& ce : curve_edges_) {
    if (ce.curve < 0) continue;
    const Curve& c = curves_[ce.curve];
    if (!done[ce.a]) m.positions[ce.a] = c.at(ce.sa), done[ce.a] = 1;
    if (!done[ce.b]) m.positions[ce.b] = c.at(ce.sb), done[ce.b] = 1;
  }
  st.on_curves = static_cast<int>(std::count(done.begin(), done.end(), 1));
}

void Resampler::refine_curve_edges(const internal::CatmullClarkStep& step) {
  const auto& origin = step.vertex_origin();
  const auto& cedges = step.coarse_edges();
  std::vector<int> vertex_child, edge_child(cedges.size(), -1);
  for (std::size_t v = 0; v < origin.size(); ++v) {
    if (origin[v][0] == 2) {
      if (static_cast<int>(vertex_child.size()) <= origin[v][1]) vertex_child.resize(origin[v][1] + 1, -1);
      vertex_child[origin[v][1]] = static_cast<int>(v);
    } else if (origin[v][0] == 1) {
      edge_child[origin[v][1]] = static_cast<int>(v);
    }
  }
  std::unordered_map<std::uint64_t, int> edge_index;
  edge_index.reserve(curve_edges_.size() * 2);
  std::vector<std::uint64_t> wanted;
  for (const CurveEdge& ce : curve_edges_) edge_index.emplace(edge_key(ce.a, ce.b), -1);
  for (std::size_t e = 0; e < cedges.size(); ++e) {
    auto it = edge_index.find(edge_key(cedges[e][0], cedges[e][1]));
    if (it != edge_index.end()) it->second = static_cast<int>(e);
  }
  std::vector<CurveEdge> next;
  next.reserve(curve_edges_.size() * 2);
  for (const CurveEdge& ce : curve_edges_) {
    const int e = edge_index[edge_key(ce.a, ce.b)];
    if (e < 0 || edge_child[e] < 0) continue; // not an edge of the mesh: dropped
    const int a = vertex_child[ce.a], b = vertex_child[ce.b], mid = edge_child[e];
    const double sm = 0.5 * (ce.sa + ce.sb);
    next.push_back({a, mid, ce.curve, ce.sa, sm});
    next.push_back({mid, b, ce.curve, sm, ce.sb});
  }
  curve_edges_ = std::move(next);
}

void Resampler::project(PolyMesh& m, const PolyAdjacency& adj, ResamplingLevelStats& st, bool patches) {
  const int nv = m.n_vertices();
  const std::vector<Vec3> p = m.positions;
  std::vector<Vec3> out = p;
  std::vector<Vec3> n_in(nv, Vec3::Zero()); // input normal at each vertex's new place
  std::vector<Placement> how(nv, Placement::kept);
  const std::vector<Vec3> areas = face_vector_areas(m, p);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 256), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v != r.end(); ++v) {
      if (on_curve_[v]) {
        how[v] = Placement::curve;
        continue;
      }
      Vec3 n = vertex_area_normal(adj, areas, v);
      double len = 0;
      const int nb = adj.neighbour_offsets[v + 1] - adj.neighbour_offsets[v];
      for (int k = adj.neighbour_offsets[v]; k < adj.neighbour_offsets[v + 1]; ++k) len += (p[adj.neighbours[k]] - p[v]).norm();
      len = nb > 0 ? len / nb : 0.0;
      const double nn = n.norm();
      if (nn > 0 && len > 0 && !fixed_[v]) {
        n /= nn;
        const double bound = options_.projection_bound * len;
        double best_t = std::numeric_limits<double>::infinity();
        for (int dir = 0; dir < 2; ++dir) {
          const Vec3 d = dir == 0 ? n : Vec3(-n);
          double tnear = 0;
          for (int attempt = 0; attempt < 4; ++attempt) {
            const RayHit h = surface_.intersect(p[v], d, tnear, std::min(bound, best_t));
            if (!h.hit() || h.t > bound || h.t >= best_t) break;
            // the sheet faces the same way and belongs to the vertex's part of the domain (§4.2:
            // input regions are height fields over their base faces)
            if (input_face_normals_[h.triangle].dot(n) > 0 && hit_allowed(m, adj, v, h.triangle)) {
              best_t = h.t;
              out[v] = p[v] + h.t * d;
              n_in[v] = input_normal_at(h.triangle, h.u, h.v);
              how[v] = Placement::ray;
              break;
            }
            tnear = h.t + 1e-9 * len; // back-facing sheet (e.g. the other side of a thin part)
          }
        }
      }
      if (how[v] != Placement::ray) {
        const ClosestPoint c = surface_.closest_point_near(p[v]);
        if (c.found()) {
          out[v] = c.point;
          n_in[v] = input_normal_at(c.triangle, c.u, c.v);
          how[v] = Placement::closest;
        }
      }
    }
  });
  // Faces whose normal points against the input's: move their free vertices to the closest input
  // point of their neighbours' centroid (Jacobi passes) until none is left.
  auto is_flipped = [&](int f) {
    Vec3 ref = Vec3::Zero();
    for (int v : m.face(f)) ref += how[v] == Placement::kept ? Vec3::Zero() : n_in[v];
    if (ref.squaredNorm() == 0) ref = areas[f];
    return !(face_vector_area(m, out, f).dot(ref) > 0);
  };
  std::vector<int> flipped;
  {
    std::vector<char> flag(m.n_faces(), 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, m.n_faces(), 2048), [&](const tbb::blocked_range<int>& r) {
      for (int f = r.begin(); f != r.end(); ++f) flag[f] = is_flipped(f) ? 1 : 0;
    });
    for (int f = 0; f < m.n_faces(); ++f)
      if (flag[f]) flipped.push_back(f);
  }
  // the free vertices of the faces, widened by rings of neighbours, sorted
  auto free_movers = [&](const std::vector<int>& faces, int rings) {
    std::vector<int> movers;
    for (int f : faces)
      for (int v : m.face(f)) movers.push_back(v);
    for (int ring = 0; ring < rings; ++ring) {
      const std::size_t n = movers.size();
      for (std::size_t i = 0; i < n; ++i)
        for (int k = adj.neighbour_offsets[movers[i]]; k < adj.neighbour_offsets[movers[i] + 1]; ++k)
          movers.push_back(adj.neighbours[k]);
    }
    std::sort(movers.begin(), movers.end());
    movers.erase(std::unique(movers.begin(), movers.end()), movers.end());
    movers.erase(std::remove_if(movers.begin(), movers.end(), [&](int v) { return fixed_[v] || on_curve_[v]; }),
                 movers.end());
    return movers;
  };
  // the flipped faces among those around the movers and the extra ones, in face order
  auto flipped_after = [&](const std::vector<int>& movers, const std::vector<int>& extra) {
    std::vector<int> check = extra;
    for (int v : movers)
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) check.push_back(adj.faces[k]);
    std::sort(check.begin(), check.end());
    check.erase(std::unique(check.begin(), check.end()), check.end());
    std::vector<int> out_faces;
    for (int f : check)
      if (is_flipped(f)) out_faces.push_back(f);
    return out_faces;
  };
  for (int pass = 0; pass < options_.untangle_passes && !flipped.empty(); ++pass) {
    // widen to the one-ring, then the two-ring, when the faces alone do not untangle
    const std::vector<int> movers = free_movers(flipped, pass >= 20 ? 2 : pass >= 5 ? 1 : 0);
    if (movers.empty()) break;
    const std::vector<Vec3> cur = out;
    std::vector<ClosestPoint> moved(movers.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, movers.size(), 64), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const int v = movers[i];
        Vec3 c = Vec3::Zero();
        const int b = adj.neighbour_offsets[v], e = adj.neighbour_offsets[v + 1];
        for (int k = b; k < e; ++k) c += cur[adj.neighbours[k]];
        moved[i] = surface_.closest_point_near(e > b ? Vec3(c / (e - b)) : cur[v]);
      }
    });
    for (std::size_t i = 0; i < movers.size(); ++i)
      if (moved[i].found()) {
        const int v = movers[i];
        out[v] = moved[i].point;
        n_in[v] = input_normal_at(moved[i].triangle, moved[i].u, moved[i].v);
        how[v] = Placement::closest;
        ++st.untangled;
      }
    // only faces around moved vertices can change
    flipped = flipped_after(movers, {});
  }
  // Folds the centroid moves leave (typically thin faces along a curved constraint curve, whose
  // vertices are fixed): each free vertex of a flipped face moves, one after another, to the
  // Chebyshev centre of its kernel in its tangent plane (the point farthest inside every corner of
  // its faces, measured against the faces' input normals), projected onto the input; a move is kept
  // when it leaves fewer flipped faces around the vertex, or as many with a larger worst corner.
  if (!flipped.empty() && options_.untangle_kernel_passes > 0) {
    auto face_ref = [&](int f) {
      Vec3 ref = Vec3::Zero();
      for (int v : m.face(f)) ref += how[v] == Placement::kept ? Vec3::Zero() : n_in[v];
      if (ref.squaredNorm() == 0) ref = areas[f];
      const double len = ref.norm();
      return len > 0 ? Vec3(ref / len) : ref;
    };
    // corners of v's faces that involve v, as affine functions g(x) = a . x + b of v's position x
    std::vector<std::pair<Vec3, double>> corners;
    auto corner_functions = [&](int v) {
      corners.clear();
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) {
        const int f = adj.faces[k];
        const auto fv = m.face(f);
        const Vec3 ref = face_ref(f);
        const int sz = static_cast<int>(fv.size());
        if (std::count(fv.begin(), fv.end(), v) != 1) continue;
        for (int i = 0; i < sz; ++i) {
          const int cur = fv[i], next = fv[(i + 1) % sz], prev = fv[(i + sz - 1) % sz];
          // corner value ref . ((next - cur) x (prev - cur)), positive for a convex corner
          if (cur == v) {
            const Vec3& pn = out[next];
            const Vec3& pp = out[prev];
            corners.push_back({(pn - pp).cross(ref), ref.dot(pn.cross(pp))});
          } else if (next == v) {
            const Vec3 e = out[prev] - out[cur];
            const Vec3 a = e.cross(ref);
            corners.push_back({a, -a.dot(out[cur])});
          } else if (prev == v) {
            const Vec3 e = out[next] - out[cur];
            const Vec3 a = ref.cross(e);
            corners.push_back({a, -a.dot(out[cur])});
          }
        }
      }
    };
    auto flipped_around = [&](int v) {
      int c = 0;
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) c += is_flipped(adj.faces[k]) ? 1 : 0;
      return c;
    };
    // worst corner at v's current place, in tangent-plane distance units along the normal nrm
    auto worst_corner = [&](int v, const Vec3& nrm) {
      corner_functions(v);
      double w = std::numeric_limits<double>::infinity();
      for (const auto& [a, b] : corners) {
        const Vec3 at = a - a.dot(nrm) * nrm;
        const double g = at.norm();
        if (g > 0) w = std::min(w, (a.dot(out[v]) + b) / g);
      }
      return w;
    };
    std::vector<CornerLine> lines;
    for (int pass = 0; pass < options_.untangle_kernel_passes && !flipped.empty(); ++pass) {
      const int rings = pass >= 6 ? 2 : pass >= 3 ? 1 : 0;
      const std::vector<int> movers = free_movers(flipped, rings);
      int accepted = 0;
      for (const int v : movers) {
        const int nb0 = adj.neighbour_offsets[v], nb1 = adj.neighbour_offsets[v + 1];
        if (nb1 == nb0) continue;
        double len = 0;
        for (int k = nb0; k < nb1; ++k) len += (out[adj.neighbours[k]] - out[v]).norm();
        len /= (nb1 - nb0);
        if (!(len > 0)) continue;
        Vec3 nrm = how[v] == Placement::kept ? Vec3::Zero() : n_in[v];
        if (nrm.squaredNorm() == 0) nrm = vertex_area_normal(adj, areas, v);
        if (!(nrm.norm() > 0)) continue;
        nrm.normalize();
        Vec3 t1, t2;
        internal::tangent_frame(nrm, t1, t2);
        const int flips_before = flipped_around(v);
        const double worst_before = worst_corner(v, nrm);
        lines.clear();
        const Vec3 x0 = out[v];
        for (const auto& [a, b] : corners) {
          const double ca = a.dot(t1), cb = a.dot(t2), g = std::hypot(ca, cb);
          if (g > 0) lines.push_back({ca / g, cb / g, (a.dot(x0) + b) / g});
        }
        if (lines.empty()) continue;
        if (lines.size() > kMaxKernelLines) {
          ++st.kernel_skipped;
          continue;
        }
        double su = 0, uu = 0;
        const double t = chebyshev_centre(lines, len, su, uu);
        if (!(t > worst_before) || (su == 0 && uu == 0)) continue;
        const Vec3 target = x0 + su * t1 + uu * t2;
        const ClosestPoint c = surface_.closest_point_near(target);
        // onto the input near the centre, within the vertex's part of the domain
        if (!c.found() || (c.point - target).norm() > 0.5 * len || !hit_allowed(m, adj, v, c.triangle)) continue;
        // not onto (or next to) another vertex of its faces: closest points gather at the input's
        // convex corners
        bool crowded = false;
        for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1] && !crowded; ++k)
          for (int w : m.face(adj.faces[k]))
            if (w != v && (out[w] - c.point).norm() < 0.01 * len) crowded = true;
        if (crowded) continue;
        const Vec3 old_n = n_in[v];
        const Placement old_how = how[v];
        out[v] = c.point;
        n_in[v] = input_normal_at(c.triangle, c.u, c.v);
        how[v] = Placement::closest;
        const int flips_after = flipped_around(v);
        const double worst_after = worst_corner(v, nrm);
        if (flips_after < flips_before || (flips_after == flips_before && worst_after > worst_before)) {
          ++accepted;
          ++st.untangled;
        } else {
          out[v] = x0;
          n_in[v] = old_n;
          how[v] = old_how;
        }
      }
      flipped = flipped_after(movers, flipped);
      if (accepted == 0 && rings == 2) break;
    }
  }
  // Folds left after both: the patches around them are laid out anew.
  if (patches && !flipped.empty() && options_.untangle_patch_rings > 0)
    untangle_patches(m, adj, out, n_in, how, is_flipped, flipped, st);
  st.flipped_left = static_cast<int>(flipped.size());
  for (int v = 0; v < nv; ++v) {
    switch (how[v]) {
    case Placement::ray: ++st.ray_hits; break;
    case Placement::closest: ++st.closest_points; break;
    case Placement::kept: ++st.kept; break;
    default: break;
    }
  }
  m.positions = std::move(out);
}

// Folds the vertex moves of project() leave (vertices gathered at a convex input corner or along a
// hole's rim, a fold in a plane beside a fixed curve vertex, where no single vertex's kernel is
// open): for each such face, the patch of faces around its free vertices and those within
// rings - 1 rings of them (1 ring first, up to HierarchyOptions::untangle_patch_rings) is laid out
// anew in the plane of the mean input normal of its vertices. Its free vertices move one after
// another, sweep after sweep, to the Chebyshev centre of their kernel in that plane (the point
// farthest inside every corner of their faces; the patch's outer vertices and curve vertices stay)
// until no face of the patch folds there, and are then cast along the plane's normal onto the
// nearest input sheet facing that way (the closest input point where the line passes off the
// input's edge). The layout is kept when fewer of the patch's faces point against the input by
// either rule (the vertices' input normals, and the metrics' at the centroid's closest point), more
// by neither, and the patch with the faces around it cuts itself no more than before; otherwise the
// next wider patch is tried. Sequential, hence deterministic.
void Resampler::untangle_patches(const PolyMesh& m, const PolyAdjacency& adj, std::vector<Vec3>& out,
                                 std::vector<Vec3>& n_in, std::vector<Placement>& how,
                                 const std::function<bool(int)>& is_flipped, std::vector<int>& flipped,
                                 ResamplingLevelStats& st) const {
  const int nv = m.n_vertices();
  auto against_at_centroid = [&](int f) {
    const auto fv = m.face(f);
    Vec3 c = Vec3::Zero();
    for (int u : fv) c += out[u];
    const ClosestPoint q = surface_.closest_point_near(c / static_cast<double>(fv.size()));
    return q.found() && internal::faces_against_input(face_vector_area(m, out, f), input_, input_vertex_normals_,
                                                      input_face_normals_, q);
  };
  std::vector<int> mark(nv, -1), face_mark(m.n_faces(), -1);
  int stamp = 0;
  std::vector<int> inner, patch_faces, layer;
  std::vector<int> slot(nv, -1); // patch vertex -> its index in uv
  std::vector<int> slotted;
  // kernel evaluations in all: a level with many folds (a poor domain) gets no more than its
  // share, so the layout stays a small part of the projection
  long long evaluations = 0;
  const long long budget = std::max<long long>(4096, static_cast<long long>(options_.untangle_patch_budget * nv));
  for (std::size_t i = 0; i < flipped.size(); ++i) {
    const int f0 = flipped[i];
    if (!is_flipped(f0)) continue; // unfolded by an earlier patch
    for (int rings = 1; rings <= options_.untangle_patch_rings && evaluations < budget; ++rings) {
      ++stamp;
      // free vertices within rings - 1 rings of f0's vertices
      inner.clear();
      layer.assign(m.face(f0).begin(), m.face(f0).end());
      for (int v : layer) mark[v] = stamp;
      std::vector<int> all = layer;
      for (int r = 1; r < rings; ++r) {
        std::vector<int> next;
        for (int v : layer)
          for (int k = adj.neighbour_offsets[v]; k < adj.neighbour_offsets[v + 1]; ++k) {
            const int u = adj.neighbours[k];
            if (mark[u] != stamp) mark[u] = stamp, next.push_back(u), all.push_back(u);
          }
        layer = std::move(next);
      }
      std::sort(all.begin(), all.end());
      for (int v : all)
        if (!fixed_[v] && !on_curve_[v] && !adj.boundary[v]) inner.push_back(v);
      if (inner.empty()) continue;
      evaluations += static_cast<long long>(inner.size()); // the lift and the checks, at least
      patch_faces.clear();
      for (int v : inner)
        for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k)
          if (face_mark[adj.faces[k]] != stamp) face_mark[adj.faces[k]] = stamp, patch_faces.push_back(adj.faces[k]);
      std::sort(patch_faces.begin(), patch_faces.end());
      // the plane: mean input normal of the patch's vertices
      Vec3 nrm = Vec3::Zero(), centre = Vec3::Zero();
      int count = 0;
      for (int u : slotted) slot[u] = -1;
      slotted.clear();
      for (int f : patch_faces)
        for (int u : m.face(f))
          if (slot[u] < 0) {
            slot[u] = count++;
            slotted.push_back(u);
            nrm += how[u] == Placement::kept ? Vec3::Zero() : Vec3(n_in[u].normalized());
            centre += out[u];
          }
      if (!(nrm.norm() > 0.5 * count)) continue; // the patch's normals spread too wide for one plane
      nrm.normalize();
      centre /= count;
      Vec3 t1, t2;
      internal::tangent_frame(nrm, t1, t2);
      std::vector<Vec2> uv(count);
      double diameter = 0;
      for (int u : slotted) uv[slot[u]] = Vec2((out[u] - centre).dot(t1), (out[u] - centre).dot(t2));
      for (int f : patch_faces)
        for (int u : m.face(f)) diameter = std::max(diameter, (out[u] - centre).norm());
      if (!(diameter > 0)) continue;
      // Gauss-Seidel sweeps in the plane: each free vertex to the Chebyshev centre of its kernel
      // (the point farthest inside every corner of its faces), until no face of the patch folds
      std::vector<CornerLine> plane_lines;
      auto face_folds = [&](int f) {
        const auto fv = m.face(f);
        double a2 = 0;
        for (std::size_t i2 = 0; i2 < fv.size(); ++i2) a2 += cross2(uv[slot[fv[i2]]], uv[slot[fv[(i2 + 1) % fv.size()]]]);
        return !(a2 > 0);
      };
      for (int sweep = 0; sweep < options_.untangle_patch_sweeps; ++sweep) {
        int folds = 0;
        for (int f : patch_faces) folds += face_folds(f) ? 1 : 0;
        if (folds == 0) break;
        for (int v : inner) {
          const Vec2 x0 = uv[slot[v]];
          plane_lines.clear();
          double len = 0;
          const int b = adj.neighbour_offsets[v], e = adj.neighbour_offsets[v + 1];
          for (int k = b; k < e; ++k) len += (uv[slot[adj.neighbours[k]]] - x0).norm();
          len = e > b ? len / (e - b) : 0.0;
          if (!(len > 0)) continue;
          double worst = std::numeric_limits<double>::infinity();
          for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) {
            const auto fv = m.face(adj.faces[k]);
            const int sz = static_cast<int>(fv.size());
            if (std::count(fv.begin(), fv.end(), v) != 1) continue;
            for (int i2 = 0; i2 < sz; ++i2) {
              const int cur = fv[i2], next = fv[(i2 + 1) % sz], prev = fv[(i2 + sz - 1) % sz];
              Vec2 a;
              double c;
              if (cur == v) {
                const Vec2 &pn = uv[slot[next]], &pp = uv[slot[prev]];
                a = Vec2(pn.y() - pp.y(), pp.x() - pn.x()), c = cross2(pn, pp);
              } else if (next == v) {
                const Vec2 &pc = uv[slot[cur]], ed = uv[slot[prev]] - pc;
                a = Vec2(ed.y(), -ed.x()), c = -cross2(pc, ed);
              } else if (prev == v) {
                const Vec2 &pc = uv[slot[cur]], ed = uv[slot[next]] - pc;
                a = Vec2(-ed.y(), ed.x()), c = -cross2(ed, pc);
              } else {
                continue;
              }
              const double g = a.norm();
              if (!(g > 0)) continue;
              const double at = (a.dot(x0) + c) / g;
              worst = std::min(worst, at);
              plane_lines.push_back({a.x() / g, a.y() / g, at});
            }
          }
          if (plane_lines.empty()) continue;
          if (plane_lines.size() > kMaxKernelLines) {
            ++st.kernel_skipped;
            continue;
          }
          double su = 0, uu = 0;
          const double t = chebyshev_centre(plane_lines, len, su, uu);
          ++evaluations;
          if (t > worst) uv[slot[v]] = x0 + Vec2(su, uu);
        }
      }
      // the patch's faces and those around them, as a small mesh at the current positions: its
      // self-intersections before and after
      std::vector<int> ring_faces;
      for (int f : patch_faces)
        for (int u : m.face(f))
          for (int k = adj.face_offsets[u]; k < adj.face_offsets[u + 1]; ++k) ring_faces.push_back(adj.faces[k]);
      std::sort(ring_faces.begin(), ring_faces.end());
      ring_faces.erase(std::unique(ring_faces.begin(), ring_faces.end()), ring_faces.end());
      auto ring_cuts = [&] {
        PolyMesh local;
        std::unordered_map<int, int> index;
        std::vector<int> face;
        for (int f : ring_faces) {
          face.clear();
          for (int u : m.face(f)) {
            const auto [it, added] = index.emplace(u, static_cast<int>(local.positions.size()));
            if (added) local.positions.push_back(out[u]);
            face.push_back(it->second);
          }
          local.add_face(face);
        }
        return count_self_intersections(local).faces;
      };
      const long long cuts_before = ring_cuts();
      int before_a = 0, before_b = 0;
      for (int f : patch_faces) before_a += is_flipped(f) ? 1 : 0, before_b += against_at_centroid(f) ? 1 : 0;
      std::vector<Vec3> keep_out(inner.size()), keep_n(inner.size());
      std::vector<Placement> keep_how(inner.size());
      for (std::size_t j = 0; j < inner.size(); ++j)
        keep_out[j] = out[inner[j]], keep_n[j] = n_in[inner[j]], keep_how[j] = how[inner[j]];
      bool lifted = true;
      for (std::size_t j = 0; j < inner.size() && lifted; ++j) {
        const int v = inner[j];
        const Vec2 q = uv[slot[v]];
        const Vec3 base = centre + q.x() * t1 + q.y() * t2;
        if (!base.allFinite()) {
          lifted = false;
          break;
        }
        // the nearest input sheet facing nrm along the line through base, within the patch's size
        RayHit best;
        Vec3 best_point = Vec3::Zero();
        for (const Vec3& d : {Vec3(nrm), Vec3(-nrm)}) {
          double tnear = 0;
          for (int attempt = 0; attempt < 4 && tnear < 2 * diameter; ++attempt) {
            const RayHit h = surface_.intersect(base, d, tnear, 2 * diameter);
            if (!h.hit() || !(h.t >= 0 && h.t <= 2 * diameter) || (best.hit() && h.t >= best.t)) break;
            if (input_face_normals_[h.triangle].dot(nrm) > 0 && hit_allowed(m, adj, v, h.triangle)) {
              best = h;
              best_point = base + h.t * d;
              break;
            }
            tnear = h.t + 1e-9 * diameter;
          }
        }
        if (!best.hit()) {
          // off the input's edge along the line (a rim or a hole beside the patch): its closest point
          const ClosestPoint c = surface_.closest_point_near(base);
          if (!c.found() || !hit_allowed(m, adj, v, c.triangle)) {
            lifted = false;
            break;
          }
          best.triangle = c.triangle, best.u = c.u, best.v = c.v;
          best_point = c.point;
        }
        out[v] = best_point;
        n_in[v] = input_normal_at(best.triangle, best.u, best.v);
        how[v] = Placement::closest;
      }
      int after_a = 0, after_b = 0;
      if (lifted)
        for (int f : patch_faces) after_a += is_flipped(f) ? 1 : 0, after_b += against_at_centroid(f) ? 1 : 0;
      if (lifted && after_a <= before_a && after_b <= before_b && after_a + after_b < before_a + before_b &&
          ring_cuts() <= cuts_before) {
        st.untangled += static_cast<int>(inner.size());
        break;
      }
      for (std::size_t j = 0; j < inner.size(); ++j)
        out[inner[j]] = keep_out[j], n_in[inner[j]] = keep_n[j], how[inner[j]] = keep_how[j];
    }
  }
  std::vector<int> still;
  for (int f : flipped)
    if (is_flipped(f)) still.push_back(f);
  flipped = std::move(still);
}

void Resampler::regularize(PolyMesh& m, const PolyAdjacency& adj) {
  const int nv = m.n_vertices();
  const double w = options_.regularize_weight;
  for (int step = 0; step < options_.regularize_steps; ++step) {
    const std::vector<Vec3> p = m.positions;
    const std::vector<Vec3> areas = face_vector_areas(m, p);
    tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const tbb::blocked_range<int>& r) {
      for (int v = r.begin(); v != r.end(); ++v) {
        if (fixed_[v] || on_curve_[v] || adj.boundary[v]) continue;
        const int b = adj.neighbour_offsets[v], e = adj.neighbour_offsets[v + 1];
        if (e == b) continue;
        Vec3 c = Vec3::Zero();
        for (int k = b; k < e; ++k) c += p[adj.neighbours[k]];
        Vec3 lap = c / (e - b) - p[v];
        Vec3 n = vertex_area_normal(adj, areas, v);
        const double nn = n.norm();
        if (nn > 0) n /= nn;
        lap -= lap.dot(n) * n;
        m.positions[v] = p[v] + w * lap;
      }
    });
  }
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
void Resampler::cover(PolyMesh& m, const PolyAdjacency& adj, ResamplingLevelStats& st, double limit, bool final_level) {
  if (cover_points_.empty()) {
    cover_points_ = input_.positions;
    cover_normals_ = input_vertex_normals_;
    for (std::size_t t = 0; t < input_.triangles.size(); ++t) {
      const auto& tri = input_.triangles[t];
      cover_points_.push_back((input_.positions[tri[0]] + input_.positions[tri[1]] + input_.positions[tri[2]]) / 3.0);
      cover_normals_.push_back(input_face_normals_[t]);
    }
    cover_base_samples_ = cover_points_.size();
    cover_order_ = internal::spatial_order(cover_points_);
  }
  if (final_level && options_.cover_edge_angle_deg > 0 && cover_points_.size() == cover_base_samples_)
    add_edge_samples(median_edge_length(m), m.n_vertices());
  const std::vector<Vec3>& sample_point = cover_points_;
  const std::vector<Vec3>& sample_normal = cover_normals_;
  const std::vector<std::uint32_t>& sample_order = cover_order_;
  const int n_in = static_cast<int>(final_level ? sample_point.size() : cover_base_samples_);
  const int n_base = static_cast<int>(cover_base_samples_);
  const double edge_limit = std::min(limit, options_.cover_edge_distance * input_diagonal_);
  auto limit_of = [&](int i) { return i < n_base ? limit : edge_limit; };
  const int n_f = m.n_faces();
  std::vector<char> movable(m.n_vertices(), 0);
  for (int v = 0; v < m.n_vertices(); ++v) movable[v] = !fixed_[v] && !on_curve_[v] && !adj.boundary[v];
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
      Vec3 centroid = Vec3::Zero();
      for (int u : fv) centroid += m.positions[u];
      const ClosestPoint q0 = surface_.closest_point_near(centroid / static_cast<double>(fv.size()));
      if (q0.found() && internal::faces_against_input(face_vector_area(m, m.positions, f), input_,
                                                      input_vertex_normals_, input_face_normals_, q0)) {
        ++b.flipped;
        if (k - adj.face_offsets[v] < 64) b.flipped_mask |= std::uint64_t{1} << (k - adj.face_offsets[v]);
      }
      for (std::size_t j = 1; j + 1 < fv.size(); ++j) {
        const ClosestPoint q = surface_.closest_point_near(fan_centroid(fv, j));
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
  for (int pass = 0; pass < options_.cover_passes; ++pass) {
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
          if (surface_.closest_point(c, limit).found()) continue; // covered
          const ClosestPoint q = surface_.closest_point_near(c, limit);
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
        if (edge_pull && (target - old).norm() > options_.cover_edge_reach * mean_len) return false;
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
            // folded, or shrunk to a sliver (options_.cover_min_face_fill)
            const Vec3 a_now = face_vector_area(m, m.positions, adj.faces[k]);
            if (!(a_now.dot(before[j]) > 0)) {
              ok = false;
            } else if (options_.cover_min_face_fill > 0 && a_now.squaredNorm() < before[j].squaredNorm()) {
              const auto fv = m.face(adj.faces[k]);
              double quarter = 0; // a quarter of the perimeter: the side of the square with that perimeter
              for (std::size_t i = 0; i < fv.size(); ++i) quarter += (m.positions[fv[i]] - m.positions[fv[(i + 1) % fv.size()]]).norm();
              quarter /= 4;
              if (a_now.norm() < options_.cover_min_face_fill * quarter * quarter) ok = false;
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
      if (!full && options_.cover_partial && p.distance > mean_len) {
        Vec3 around = Vec3::Zero(); // the faces around v, summed
        for (const Vec3& a : before) around += a;
        for (const double f : {0.5, 0.25}) {
          const Vec3 mid = old + f * (p.target - old);
          const ClosestPoint c = surface_.closest_point_near(mid);
          if (!c.found() || (c.point - mid).norm() > 0.5 * f * (p.target - old).norm()) continue;
          if (!(input_face_normals_[c.triangle].dot(around) > 0)) continue;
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
void Resampler::add_edge_samples(double spacing, long long max_samples) {
  if (!(spacing > 0)) return;
  const double cos_min = std::cos(options_.cover_edge_angle_deg * M_PI / 180.0);
  const double min_len = options_.cover_edge_min_length * spacing;
  // the long edges first (few on a scan; the input's topology is not needed for the rest), each
  // by its two corners
  std::unordered_map<std::uint64_t, std::array<int, 2>> long_edges;
  const int n_tri = static_cast<int>(input_.triangles.size());
  for (int t = 0; t < n_tri; ++t) {
    const auto& tri = input_.triangles[t];
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = tri[i], b = tri[(i + 1) % 3];
      if (!((input_.positions[b] - input_.positions[a]).norm() >= min_len)) continue;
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
    const Vec3& na = input_face_normals_[t];
    const Vec3& nb = input_face_normals_[u];
    if (!(na.dot(nb) <= cos_min)) continue;
    const auto& tri = input_.triangles[t];
    Edge e;
    e.a = input_.positions[tri[c % 3]]; // corner c starts the edge
    e.b = input_.positions[tri[(c + 1) % 3]];
    const double n = std::floor((e.b - e.a).norm() / spacing);
    if (!(n >= options_.cover_edge_min_length)) continue;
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

Hierarchy Resampler::run(std::vector<ResamplingLevelStats>* stats) {
  const auto t_start = std::chrono::steady_clock::now();
  validate();
  input_face_normals_ = face_normals(input_);
  input_vertex_normals_ = vertex_normals(input_);
  input_diagonal_ = bounding_box_diagonal(input_.positions);
  cover_floor_ = options_.cover_distance * input_diagonal_;
  setup_level0();
  const int L = options_.levels;
  std::vector<ResamplingLevelStats> st(L);
  std::vector<PolyMesh> levels;
  levels.reserve(L);
  levels.push_back(domain_.base);
  LevelOperators ops;
  ops.adjacency.push_back(std::make_unique<PolyAdjacency>(levels[0]));
  // Alg. 3 steps 1-2 on M_H0.
  {
    PolyMesh& m = levels.back();
    const PolyAdjacency& adj = *ops.adjacency[0];
    setup_constraints(m);
    apply_curves(m, st[0]);
    for (int v = 0; v < m.n_vertices(); ++v)
      if (adj.boundary[v]) fixed_[v] = 1;
    project(m, adj, st[0]);
    if (L > 1 && options_.regularize_from_level <= 0) regularize(m, adj);
  }
  for (int l = 0; l + 1 < L; ++l) {
    ops.push(levels[l]); // subdivideOnce
    {
      const std::vector<int>& parent = ops.steps.back()->face_parent();
      std::vector<int> fb(parent.size());
      for (std::size_t f = 0; f < fb.size(); ++f) fb[f] = face_base_[parent[f]];
      face_base_ = std::move(fb);
    }
    const internal::CatmullClarkStep& step = *ops.steps.back();
    refine_curve_edges(step);
    levels.push_back(step.refined());
    PolyMesh& m = levels.back();
    const PolyAdjacency& adj = *ops.adjacency.back();
    setup_constraints(m);
    apply_curves(m, st[l + 1]);
    for (int v = 0; v < m.n_vertices(); ++v)
      if (adj.boundary[v]) fixed_[v] = 1;
    // the finest level's first projection: the final one below lays out folded patches
    project(m, adj, st[l + 1], l + 2 < L);
    if (l + 1 >= options_.regularize_from_level) regularize(m, adj);
    if (l + 2 < L && options_.cover_coarse_edges > 0) {
      // coverage of a coarser level, against its own edge length: a protrusion the levels above
      // cut under is reached while it is an edge or two away, not many finest-level edges
      cover(m, adj, st[l + 1], std::max(cover_floor_, options_.cover_coarse_edges * median_edge_length(m)));
    }
    if (l + 2 == L) {
      // Alg. 3 step 7: the final projection puts the finest level on the input.
      ResamplingLevelStats final_stats;
      project(m, adj, final_stats);
      st[l + 1].ray_hits = final_stats.ray_hits;
      st[l + 1].closest_points = final_stats.closest_points;
      st[l + 1].kept = final_stats.kept;
      st[l + 1].untangled += final_stats.untangled;
      st[l + 1].flipped_left = final_stats.flipped_left;
      cover(m, adj, st[l + 1], cover_floor_, true);
    }
    log_message(options_.log, LogLevel::debug,
                "hierarchy: level " + std::to_string(l + 1) + ": " + std::to_string(m.n_faces()) + " faces, " +
                    std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count()) + " s, " +
                    std::to_string(st[l + 1].ray_hits) + " ray hits, " + std::to_string(st[l + 1].closest_points) +
                    " closest points, " + std::to_string(st[l + 1].kept) + " kept, " + std::to_string(st[l + 1].untangled) + " untangled, " +
                    std::to_string(st[l + 1].flipped_left) + " flipped left, " +
                    std::to_string(st[l + 1].on_curves) + " on curves, " + std::to_string(st[l + 1].covered) + " covered");
  }
  // §4.3: analysis from the finest level down, then the synthesis the levels are stored as.
  Hierarchy h;
  h.levels = std::move(levels);
  h.face_base.emplace_back(h.levels[0].n_faces());
  for (int f = 0; f < h.levels[0].n_faces(); ++f) h.face_base[0][f] = f;
  h.face_parent.emplace_back();
  for (int k = 1; k < L; ++k) {
    const std::vector<int>& parent = ops.steps[k - 1]->face_parent();
    h.face_parent.push_back(parent);
    std::vector<int> fb(parent.size());
    for (std::size_t f = 0; f < fb.size(); ++f) fb[f] = h.face_base[k - 1][parent[f]];
    h.face_base.push_back(std::move(fb));
  }
  hierarchy_detail::analyze_with(h, ops);
  log_message(options_.log, LogLevel::debug, "hierarchy: analysis done at " +
              std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count()) + " s");
  hierarchy_detail::synthesize_with(h, ops, 1);
  log_message(options_.log, LogLevel::debug, "hierarchy: synthesis done at " +
              std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count()) + " s");
  if (stats) *stats = std::move(st);
  return h;
}

} // namespace

Hierarchy build_hierarchy(const TriangleMesh& input, const SurfaceQuery& surface, const Domain& domain,
                          const HierarchyOptions& options, std::vector<ResamplingLevelStats>* stats) {
  Resampler r(input, surface, domain, options);
  return r.run(stats);
}

} // namespace quadparam
