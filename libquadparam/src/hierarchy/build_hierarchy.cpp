// Progressive resampling, Alg. 3 (§4.2), with constrained resampling of feature and boundary curves
// by arc length (§5), followed by the multiresolution analysis of §4.3. Boier-Martin, Rushmeier &
// Jin, SGP 2004. The driver of the stages: per level, subdivideOnce, the constraint curves
// (projection.cpp), project() (normal shooting / closest point, projection.cpp, then the untangling
// of folded faces, untangling.cpp), regularize() (tangential Laplacian smoothing [37] with
// constraint vertices fixed, here) and the coverage pulls (coverage.cpp); the final projection of
// the finest level; then the analysis (analysis.cpp).
#include "quadparam/hierarchy/build_hierarchy.h"

#include "hierarchy/analysis.h"
#include "hierarchy/coverage.h"
#include "hierarchy/diagonals.h"
#include "hierarchy/multires_internal.h"
#include "hierarchy/offset_balance.h"
#include "hierarchy/poly_adjacency.h"
#include "hierarchy/projection.h"
#include "hierarchy/resampling.h"
#include "internal/subdivision.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace quadparam {

namespace {

using hierarchy_detail::ConstraintCurves;
using hierarchy_detail::Coverage;
using hierarchy_detail::CoverageOptions;
using hierarchy_detail::DomainRegions;
using hierarchy_detail::face_vector_areas;
using hierarchy_detail::InputSurface;
using hierarchy_detail::LevelConstraints;
using hierarchy_detail::LevelOperators;
using hierarchy_detail::PolyAdjacency;
using hierarchy_detail::ProjectionOptions;
using hierarchy_detail::vertex_area_normal;

ProjectionOptions projection_options(const HierarchyOptions& o) {
  ProjectionOptions p;
  p.bound = o.projection_bound;
  p.untangle.passes = o.untangle_passes;
  p.untangle.kernel_passes = o.untangle_kernel_passes;
  p.untangle.patch_rings = o.untangle_patch_rings;
  p.untangle.patch_sweeps = o.untangle_patch_sweeps;
  p.untangle.patch_budget = o.untangle_patch_budget;
  return p;
}

CoverageOptions coverage_options(const HierarchyOptions& o) {
  CoverageOptions c;
  c.passes = o.cover_passes;
  c.distance = o.cover_distance;
  c.partial = o.cover_partial;
  c.coarse_edges = o.cover_coarse_edges;
  c.edge_angle_deg = o.cover_edge_angle_deg;
  c.edge_distance = o.cover_edge_distance;
  c.edge_min_length = o.cover_edge_min_length;
  c.edge_reach = o.cover_edge_reach;
  c.min_face_fill = o.cover_min_face_fill;
  return c;
}

class Resampler {
public:
  Resampler(const TriangleMesh& input, const SurfaceQuery& surface, const Domain& domain, const HierarchyOptions& o)
      : input_{input, surface, {}, {}}, domain_(domain), options_(o), projection_(projection_options(o)) {}

  Hierarchy run(std::vector<ResamplingLevelStats>* stats);

private:
  void validate() const;
  //! The constraints of level m (adjacency adj), its curve vertices put on their curves.
  void setup_level(PolyMesh& m, const PolyAdjacency& adj, ResamplingLevelStats& st);
  //! patches: lay out the patches of faces still folded (off for a projection that another follows)
  void project(PolyMesh& m, const PolyAdjacency& adj, ResamplingLevelStats& st, bool patches = true) {
    hierarchy_detail::project({input_, *regions_, constraints_}, projection_, m, adj, st, patches);
  }
  void regularize(PolyMesh& m, const PolyAdjacency& adj);

  InputSurface input_;
  const Domain& domain_;
  const HierarchyOptions& options_;
  const ProjectionOptions projection_;
  std::optional<ConstraintCurves> curves_;
  LevelConstraints constraints_;       // current level
  std::optional<DomainRegions> regions_;
  std::optional<Coverage> coverage_;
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
  if (options_.finest_fold_passes < 0 || !(options_.finest_fold_gap >= 0))
    throw std::invalid_argument("build_hierarchy: finest_fold_passes and finest_fold_gap must be >= 0");
  if (options_.untangle_passes < 0 || options_.untangle_kernel_passes < 0 || options_.untangle_patch_rings < 0 ||
      options_.untangle_patch_sweeps < 0 || !(options_.untangle_patch_budget >= 0))
    throw std::invalid_argument("build_hierarchy: untangle_passes, untangle_kernel_passes, untangle_patch_rings and "
                                "untangle_patch_sweeps, untangle_patch_budget must be >= 0");
  if (b.n_faces() <= 0) throw ProcessingError("build_hierarchy: the base domain has no faces");
  if (input_.mesh.triangles.empty())
    throw std::invalid_argument("build_hierarchy: the input has no triangles");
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

void Resampler::setup_level(PolyMesh& m, const PolyAdjacency& adj, ResamplingLevelStats& st) {
  constraints_ = curves_->constraints_of(m);
  st.on_curves = curves_->apply(m);
  for (int v = 0; v < m.n_vertices(); ++v)
    if (adj.boundary[v]) constraints_.fixed[v] = 1;
}

void Resampler::regularize(PolyMesh& m, const PolyAdjacency& adj) {
  const int nv = m.n_vertices();
  const double w = options_.regularize_weight;
  for (int step = 0; step < options_.regularize_steps; ++step) {
    const std::vector<Vec3> p = m.positions;
    const std::vector<Vec3> areas = face_vector_areas(m, p);
    tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const tbb::blocked_range<int>& r) {
      for (int v = r.begin(); v != r.end(); ++v) {
        if (constraints_.fixed[v] || constraints_.on_curve[v] || adj.boundary[v]) continue;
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

Hierarchy Resampler::run(std::vector<ResamplingLevelStats>* stats) {
  const auto t_start = std::chrono::steady_clock::now();
  validate();
  input_.face_normals = face_normals(input_.mesh);
  input_.vertex_normals = vertex_normals(input_.mesh);
  coverage_.emplace(input_, coverage_options(options_));
  regions_.emplace(domain_, input_.mesh.triangles.size());
  curves_.emplace(domain_);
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
    setup_level(m, adj, st[0]);
    project(m, adj, st[0]);
    if (L > 1 && options_.regularize_from_level <= 0) regularize(m, adj);
  }
  for (int l = 0; l + 1 < L; ++l) {
    ops.push(levels[l]); // subdivideOnce
    regions_->refine(ops.steps.back()->face_parent());
    const internal::CatmullClarkStep& step = *ops.steps.back();
    curves_->refine(step);
    levels.push_back(step.refined());
    PolyMesh& m = levels.back();
    const PolyAdjacency& adj = *ops.adjacency.back();
    setup_level(m, adj, st[l + 1]);
    // the finest level's first projection: the final one below lays out folded patches
    project(m, adj, st[l + 1], l + 2 < L);
    if (l + 1 >= options_.regularize_from_level) regularize(m, adj);
    if (l + 2 < L) coverage_->cover_coarse(constraints_, m, adj, st[l + 1]);
    if (l + 2 == L) {
      // Alg. 3 step 7: the final projection puts the finest level on the input.
      ResamplingLevelStats final_stats;
      project(m, adj, final_stats);
      st[l + 1].ray_hits = final_stats.ray_hits;
      st[l + 1].closest_points = final_stats.closest_points;
      st[l + 1].kept = final_stats.kept;
      st[l + 1].untangled += final_stats.untangled;
      st[l + 1].flipped_left = final_stats.flipped_left;
      coverage_->cover_final(constraints_, m, adj, st[l + 1]);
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
  Hierarchy h = hierarchy_detail::analyze_levels(std::move(levels), ops, options_.log, t_start);
  // The finest level as written (diagonals.cpp): its last folds, judged per fan triangle as the
  // flipped-face count of §6 judges them, are moved out where a vertex move can (details updated,
  // the levels stay the synthesis of levels[0]); then each quad is written from the corner whose
  // diagonal splits it into halves facing the input. The coarser levels are subdivided again by
  // their readers and stay as they are.
  if (L > 1 && (options_.finest_fold_passes > 0 || options_.finest_offset_passes > 0 || options_.finest_diagonals)) {
    const PolyAdjacency& adj = *ops.adjacency.back();
    const internal::FlipJudge judge(input_.query, input_.mesh, input_.face_normals);
    const auto free_vertex = [&](int v) { return !constraints_.fixed[v] && !constraints_.on_curve[v] && !adj.boundary[v]; };
    hierarchy_detail::FoldRepair fix;
    if (options_.finest_fold_passes > 0) {
      fix = hierarchy_detail::repair_fan_folds(
          judge, h.levels.back(), adj, free_vertex,
          [&](int v, int t) { return regions_->allows(adj, v, t); }, options_.finest_fold_passes,
          options_.finest_fold_gap, options_.finest_fold_patches);
      if (!fix.vertices.empty()) hierarchy_detail::move_control_points_with(h, ops, L - 1, fix.vertices, fix.positions);
    }
    hierarchy_detail::OffsetBalance centred;
    if (options_.finest_offset_passes > 0) {
      centred = hierarchy_detail::balance_offsets(
          input_.query, input_.face_normals, judge, h.levels.back(), adj, free_vertex, options_.finest_offset_passes, options_.finest_offset_step, fix.against);
      if (!centred.vertices.empty())
        hierarchy_detail::move_control_points_with(h, ops, L - 1, centred.vertices, centred.positions);
    }
    std::vector<std::uint8_t> start;
    if (options_.finest_diagonals)
      start = hierarchy_detail::choose_fan_starts(judge, h.levels.back());
    if (std::find(start.begin(), start.end(), std::uint8_t{1}) != start.end()) {
      hierarchy_detail::apply_fan_starts(h.levels.back(), start);
      h.finest_fan_start = std::move(start);
    }
    st[L - 1].folds_repaired = static_cast<int>(fix.vertices.size());
    const auto turned = std::count(h.finest_fan_start.begin(), h.finest_fan_start.end(), std::uint8_t{1});
    log_message(options_.log, LogLevel::debug,
                "hierarchy: finest level as written: " + std::to_string(fix.folded_before) + " faces folded along both diagonals, " +
                    std::to_string(fix.vertices.size()) + " vertices moved, " + std::to_string(fix.folded_after) + " left; " +
                    std::to_string(centred.vertices.size()) + " vertices centred on the input (largest step " +
                    std::to_string(centred.max_offset) + " of an edge, " + std::to_string(centred.samples_skipped) + " of " +
                    std::to_string(centred.samples) + " samples unmeasured, " + std::to_string(centred.undone) +
                    " put back); " +
                    std::to_string(turned) + " faces turned to their other diagonal, " +
                    std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count()) + " s");
  }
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
