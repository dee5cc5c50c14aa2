// Untangling after a projection of the progressive resampling, Alg. 3 (§4.2), Boier-Martin,
// Rushmeier & Jin, SGP 2004: the normal-shooting / closest-point projection of [31] can leave faces
// that point against the input normal. Their free vertices move to the projected centroid of their
// neighbours (Jacobi passes), then one by one to the Chebyshev centre of their kernel in the tangent
// plane; the folds both leave are unfolded by laying out the patches around them anew in the plane
// of their input normals and casting them back onto the input. An addition to the paper's
// project(), which does not say what becomes of such faces.
#include "hierarchy/untangling.h"

#include "quadparam/metrics/self_intersection.h"

#include "internal/flip_rule.h"
#include "internal/triangle_geometry.h"

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <unordered_map>

namespace quadparam::hierarchy_detail {

namespace {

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
//
// The answer is the feasible vertex of largest t, the first in enumeration order among equals. Two
// things keep the enumeration cheap without changing it: a vertex is tested only when its t passes
// a lower bound of the optimum (t at s = u = 0, which is feasible by definition, less a margin of
// rounding; a vertex below it cannot be the answer), and the feasibility test tries first the line
// that last rejected a vertex (the test is the same whatever the order of its lines). Should no
// vertex pass the bound (rounding at a degenerate optimum), the plain enumeration runs.
double chebyshev_centre(std::vector<CornerLine> lines, double box, double& s_out, double& u_out) {
  lines.push_back({1, 0, box});
  lines.push_back({-1, 0, box});
  lines.push_back({0, 1, box});
  lines.push_back({0, -1, box});
  const std::size_t n = lines.size();
  double at_origin = std::numeric_limits<double>::infinity();
  for (const CornerLine& c : lines) at_origin = std::min(at_origin, c.c);
  const double bound = at_origin - 1e-9 * box;
  double best = std::isfinite(bound) ? bound : -std::numeric_limits<double>::infinity();
  const double floor = best;
  s_out = u_out = 0;
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  bool found = false;
  for (int attempt = 0; attempt < 2 && !found; ++attempt) {
    if (attempt == 1) {
      if (!std::isfinite(floor)) break; // the plain enumeration already ran
      best = -std::numeric_limits<double>::infinity();
    }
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
        for (std::size_t q = 0; q < n; ++q) {
          const CornerLine& c = lines[order[q]];
          if (c.a * x(0) + c.b * x(1) + c.c < x(2) - 1e-12 * box) {
            feasible = false;
            std::rotate(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(q), order.begin() + static_cast<std::ptrdiff_t>(q) + 1);
            break;
          }
        }
        if (!feasible) continue;
        best = x(2);
        s_out = x(0);
        u_out = x(1);
        found = true;
      }
  }
  return found ? best : -std::numeric_limits<double>::infinity();
}

// Folds the vertex moves in untangle() leave (vertices gathered at a convex input corner or along a
// hole's rim, a fold in a plane beside a fixed curve vertex, where no single vertex's kernel is
// open): for each such face, the patch of faces around its free vertices and those within
// rings - 1 rings of them (1 ring first, up to UntangleOptions::patch_rings) is laid out
// anew in the plane of the mean input normal of its vertices. Its free vertices move one after
// another, sweep after sweep, to the Chebyshev centre of their kernel in that plane (the point
// farthest inside every corner of their faces; the patch's outer vertices and curve vertices stay)
// until no face of the patch folds there, and are then cast along the plane's normal onto the
// nearest input sheet facing that way (the closest input point where the line passes off the
// input's edge). The layout is kept when fewer of the patch's faces point against the input by
// either rule (the vertices' input normals, and the metrics' at the centroid's closest point), more
// by neither, and the patch with the faces around it cuts itself no more than before; otherwise the
// next wider patch is tried. Sequential, hence deterministic.
void untangle_patches(const ResamplingContext& ctx, const UntangleOptions& options, const PolyMesh& m,
                      const PolyAdjacency& adj, std::vector<Vec3>& out, std::vector<Vec3>& n_in,
                      std::vector<Placement>& how, const std::function<bool(int)>& is_flipped,
                      std::vector<int>& flipped, ResamplingLevelStats& st) {
  const std::vector<char>& fixed = ctx.constraints.fixed;
  const std::vector<char>& on_curve = ctx.constraints.on_curve;
  const SurfaceQuery& surface = ctx.input.query;
  const int nv = m.n_vertices();
  auto against_at_centroid = [&](int f) {
    return internal::faces_against_input_at_centroid(m.face(f), out, surface, ctx.input.mesh, ctx.input.vertex_normals,
                                                     ctx.input.face_normals);
  };
  std::vector<int> mark(nv, -1), face_mark(m.n_faces(), -1);
  int stamp = 0;
  std::vector<int> inner, patch_faces, layer;
  std::vector<int> slot(nv, -1); // patch vertex -> its index in uv
  std::vector<int> slotted;
  // kernel evaluations in all: a level with many folds (a poor domain) gets no more than its
  // share, so the layout stays a small part of the projection
  long long evaluations = 0;
  const long long budget = std::max<long long>(4096, static_cast<long long>(options.patch_budget * nv));
  for (std::size_t i = 0; i < flipped.size(); ++i) {
    const int f0 = flipped[i];
    if (!is_flipped(f0)) continue; // unfolded by an earlier patch
    for (int rings = 1; rings <= options.patch_rings && evaluations < budget; ++rings) {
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
        if (!fixed[v] && !on_curve[v] && !adj.boundary[v]) inner.push_back(v);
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
      for (int sweep = 0; sweep < options.patch_sweeps; ++sweep) {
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
            const RayHit h = surface.intersect(base, d, tnear, 2 * diameter);
            if (!h.hit() || !(h.t >= 0 && h.t <= 2 * diameter) || (best.hit() && h.t >= best.t)) break;
            if (ctx.input.face_normals[h.triangle].dot(nrm) > 0 && ctx.regions.allows(adj, v, h.triangle)) {
              best = h;
              best_point = base + h.t * d;
              break;
            }
            tnear = h.t + 1e-9 * diameter;
          }
        }
        if (!best.hit()) {
          // off the input's edge along the line (a rim or a hole beside the patch): its closest point
          const ClosestPoint c = surface.closest_point_near(base);
          if (!c.found() || !ctx.regions.allows(adj, v, c.triangle)) {
            lifted = false;
            break;
          }
          best.triangle = c.triangle, best.u = c.u, best.v = c.v;
          best_point = c.point;
        }
        out[v] = best_point;
        n_in[v] = ctx.input.normal_at(best.triangle, best.u, best.v);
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

} // namespace

void untangle(const ResamplingContext& ctx, const UntangleOptions& options, const PolyMesh& m,
              const PolyAdjacency& adj, const std::vector<Vec3>& areas, Placements& placed,
              ResamplingLevelStats& st, bool patches) {
  std::vector<Vec3>& out = placed.positions;
  std::vector<Vec3>& n_in = placed.input_normals;
  std::vector<Placement>& how = placed.how;
  const std::vector<char>& fixed = ctx.constraints.fixed;
  const std::vector<char>& on_curve = ctx.constraints.on_curve;
  const SurfaceQuery& surface = ctx.input.query;
  // Faces whose normal points against the input's: move their free vertices to the closest input
  // point of their neighbours' centroid (Jacobi passes) until none is left.
  auto is_flipped = [&](int f) {
    Vec3 ref = Vec3::Zero();
    for (int v : m.face(f)) ref += how[v] == Placement::kept ? Vec3::Zero() : n_in[v];
    if (ref.squaredNorm() == 0) ref = areas[f];
    return !face_along(m, out, f, ref);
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
    // distinct before each ring (the same set; repeated vertices would multiply ring by ring)
    std::sort(movers.begin(), movers.end());
    movers.erase(std::unique(movers.begin(), movers.end()), movers.end());
    for (int ring = 0; ring < rings; ++ring) {
      const std::size_t n = movers.size();
      for (std::size_t i = 0; i < n; ++i)
        for (int k = adj.neighbour_offsets[movers[i]]; k < adj.neighbour_offsets[movers[i] + 1]; ++k)
          movers.push_back(adj.neighbours[k]);
      std::sort(movers.begin(), movers.end());
      movers.erase(std::unique(movers.begin(), movers.end()), movers.end());
    }
    movers.erase(std::remove_if(movers.begin(), movers.end(), [&](int v) { return fixed[v] || on_curve[v]; }),
                 movers.end());
    return movers;
  };
  // the flipped faces among those around the movers and the extra ones, in face order
  std::vector<int> face_seen; // face -> stamp of the last flipped_after() that listed it
  int face_stamp = 0;
  auto flipped_after = [&](const std::vector<int>& movers, const std::vector<int>& extra) {
    if (face_seen.empty()) face_seen.assign(m.n_faces(), 0);
    ++face_stamp;
    std::vector<int> check;
    auto list = [&](int f) {
      if (face_seen[f] != face_stamp) face_seen[f] = face_stamp, check.push_back(f);
    };
    for (int f : extra) list(f);
    for (int v : movers)
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) list(adj.faces[k]);
    std::sort(check.begin(), check.end());
    std::vector<int> out_faces;
    for (int f : check)
      if (is_flipped(f)) out_faces.push_back(f);
    return out_faces;
  };
  for (int pass = 0; pass < options.passes && !flipped.empty(); ++pass) {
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
        moved[i] = surface.closest_point_near(e > b ? Vec3(c / (e - b)) : cur[v]);
      }
    });
    for (std::size_t i = 0; i < movers.size(); ++i)
      if (moved[i].found()) {
        const int v = movers[i];
        out[v] = moved[i].point;
        n_in[v] = ctx.input.normal_at(moved[i].triangle, moved[i].u, moved[i].v);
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
  if (!flipped.empty() && options.kernel_passes > 0) {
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
    // A vertex's trial depends only on the positions and input normals of the vertices of its faces
    // (its own among them); a trial that moved nothing is not repeated while none of those moved
    // since (moved_at: the clock of a vertex's last accepted move; tried_at: of its last trial
    // that moved nothing). The passes give the same result, for less work.
    std::vector<long long> moved_at(m.n_vertices(), 0), tried_at(m.n_vertices(), -1);
    long long clock = 0;
    auto unchanged_since_trial = [&](int v) {
      if (tried_at[v] < 0) return false;
      for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k)
        for (int w : m.face(adj.faces[k]))
          if (moved_at[w] > tried_at[v]) return false;
      return true;
    };
    for (int pass = 0; pass < options.kernel_passes && !flipped.empty(); ++pass) {
      const int rings = pass >= 6 ? 2 : pass >= 3 ? 1 : 0;
      const std::vector<int> movers = free_movers(flipped, rings);
      int accepted = 0;
      for (const int v : movers) {
        if (unchanged_since_trial(v)) continue;
        tried_at[v] = ++clock; // an accepted move below overrides it through moved_at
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
        const ClosestPoint c = surface.closest_point_near(target);
        // onto the input near the centre, within the vertex's part of the domain
        if (!c.found() || (c.point - target).norm() > 0.5 * len || !ctx.regions.allows(adj, v, c.triangle))
          continue;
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
        n_in[v] = ctx.input.normal_at(c.triangle, c.u, c.v);
        how[v] = Placement::closest;
        const int flips_after = flipped_around(v);
        const double worst_after = worst_corner(v, nrm);
        if (flips_after < flips_before || (flips_after == flips_before && worst_after > worst_before)) {
          ++accepted;
          ++st.untangled;
          moved_at[v] = ++clock;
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
  if (patches && !flipped.empty() && options.patch_rings > 0)
    untangle_patches(ctx, options, m, adj, out, n_in, how, is_flipped, flipped, st);
  st.flipped_left = static_cast<int>(flipped.size());
}

} // namespace quadparam::hierarchy_detail
