// The loop from the fit back to the domain. The paper fits the hierarchy to the domain it extracted
// (§4.2-§4.3) and leaves the domain as it is; where a region is too large for the surface under it
// (a thin part narrower than a coarse face, a tip a coarse face cuts under, creases closer together
// than a region), the finest level folds or stays far from the input however it is resampled. Here
// the regions under such defects are located through the hierarchy's face -> base face -> region
// maps, given area limits for the cleanup (§3.3, CleanupOptions::area_limit), which splits them,
// and the domain is rebuilt and the hierarchy fitted again; the best round is kept.
#include "quadparam/hierarchy/fit_refinement.h"

#include "quadparam/metrics/quad_quality.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <tuple>

namespace quadparam {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool has_miss(const std::vector<MissedTarget>& misses, const char* figure) {
  return std::any_of(misses.begin(), misses.end(), [&](const MissedTarget& m) { return m.figure == figure; });
}

// Per region of the domain: 1 where a defect of the fit lies (see fit_with_refinement()).
std::vector<std::uint8_t> locate_defects(const TriangleMesh& mesh, const SurfaceQuery& surface, const Domain& domain,
                                         const Hierarchy& hierarchy, const SurfaceDistance& distance,
                                         const SelfIntersections& self_intersections,
                                         const InheritedIntersections& inherited,
                                         const std::vector<MissedTarget>& misses, const FitTargets& targets) {
  const int n_regions = domain.coarse.n_faces();
  std::vector<std::uint8_t> bad(n_regions, 0);
  const PolyMesh& finest = hierarchy.finest();
  const int n_faces = finest.n_faces();
  if (hierarchy.face_base.empty() || static_cast<int>(hierarchy.face_base.back().size()) != n_faces) return bad;
  const std::vector<int>& face_base = hierarchy.face_base.back();
  auto region_of_face = [&](int f) {
    const int b = face_base[f];
    return b >= 0 && b < static_cast<int>(domain.base_face_region.size()) ? domain.base_face_region[b] : -1;
  };
  std::vector<std::uint8_t> face_bad(n_faces, 0);
  // faces pointing against the input, as the measure counted them
  if (has_miss(misses, "flipped_faces") && static_cast<int>(distance.flipped.size()) == n_faces)
    for (int f = 0; f < n_faces; ++f)
      if (distance.flipped[f]) face_bad[f] = 1;
  if (has_miss(misses, "self_intersections") &&
      static_cast<int>(self_intersections.intersecting.size()) == n_faces)
    for (int f = 0; f < n_faces; ++f)
      if (self_intersections.intersecting[f] &&
          !(f < static_cast<int>(inherited.inherited.size()) && inherited.inherited[f]))
        face_bad[f] = 1; // not where the input crosses itself: smaller regions cannot mend that
  // far from the input, both ways, beyond 0.9 of the Hausdorff target (the measure's random samples
  // fall between the points tested here; half of it where only RMS or the volume misses)
  const bool far_miss = has_miss(misses, "hausdorff");
  if (far_miss || has_miss(misses, "rms") || has_miss(misses, "volume_ratio")) {
    const double diagonal = bounding_box_diagonal(mesh.positions);
    const double limit =
        targets.hausdorff_for(static_cast<long long>(mesh.triangles.size())) * diagonal * (far_miss ? 0.9 : 0.5);
    std::vector<std::uint8_t> vertex_far(finest.positions.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, finest.positions.size(), 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t v = r.begin(); v != r.end(); ++v) {
                          const ClosestPoint c = surface.closest_point(finest.positions[v], limit);
                          vertex_far[v] = c.found() ? 0 : 1;
                        }
                      });
    tbb::parallel_for(tbb::blocked_range<int>(0, n_faces, 512), [&](const tbb::blocked_range<int>& r) {
      for (int f = r.begin(); f != r.end(); ++f) {
        const auto fv = finest.face(f);
        Vec3 centroid = Vec3::Zero();
        for (int v : fv) {
          if (vertex_far[v]) face_bad[f] = 1;
          centroid += finest.positions[v];
        }
        centroid /= static_cast<double>(fv.size());
        if (!face_bad[f] && !surface.closest_point(centroid, limit).found()) face_bad[f] = 1;
      }
    });
    const SurfaceQuery level(triangulate(finest), SurfaceQuery::Build::fast);
    std::vector<std::uint8_t> input_far(mesh.positions.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.positions.size(), 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t v = r.begin(); v != r.end(); ++v)
                          input_far[v] = level.closest_point(mesh.positions[v], limit).found() ? 0 : 1;
                      });
    // the measure samples triangle interiors too: a triangle counts when a corner, its centroid or
    // an edge midpoint is far
    const std::size_t n_tri = std::min(mesh.triangles.size(), domain.triangle_region.size());
    std::vector<std::uint8_t> triangle_far(n_tri, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_tri, 512), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t t = r.begin(); t != r.end(); ++t) {
        const auto& tri = mesh.triangles[t];
        if (input_far[tri[0]] || input_far[tri[1]] || input_far[tri[2]]) {
          triangle_far[t] = 1;
          continue;
        }
        const Vec3 &a = mesh.positions[tri[0]], &b = mesh.positions[tri[1]], &c = mesh.positions[tri[2]];
        for (const Vec3& p : {Vec3((a + b + c) / 3.0), Vec3(0.5 * (a + b)), Vec3(0.5 * (b + c)), Vec3(0.5 * (c + a))})
          if (!level.closest_point(p, limit).found()) {
            triangle_far[t] = 1;
            break;
          }
      }
    });
    for (std::size_t t = 0; t < n_tri; ++t) {
      const int r = domain.triangle_region[t];
      if (triangle_far[t] && r >= 0 && r < n_regions) bad[r] = 1;
    }
  }
  for (int f = 0; f < n_faces; ++f)
    if (face_bad[f]) {
      const int r = region_of_face(f);
      if (r >= 0 && r < n_regions) bad[r] = 1;
    }
  // degenerate quads of M_H0
  if (has_miss(misses, "shape_max")) {
    const QuadQuality q = measure_quad_quality(domain.base);
    for (int b = 0; b < domain.base.n_faces() && b < static_cast<int>(domain.base_face_region.size()); ++b)
      if (q.shape_numbers[b] > targets.shape_max) {
        const int r = domain.base_face_region[b];
        if (r >= 0 && r < n_regions) bad[r] = 1;
      }
  }
  return bad;
}

// One log line for a round: what was done, then its figures.
void log_round(const LogCallback& log, const char* what, const FitRound& r) {
  if (!log) return;
  char buf[320];
  const FitFigures& f = r.figures;
  std::snprintf(buf, sizeof buf,
                "%s -> %d coarse faces, Hausdorff %.5f, %d flipped, %lld self-intersecting, %d targets missed", what,
                f.coarse_faces, f.hausdorff, f.flipped_faces, f.self_intersections, r.missed);
  log_message(log, LogLevel::info, buf);
}

// Ordering of rounds: fewer missed targets, then fewer flipped and self-intersecting faces, then
// the lower Hausdorff distance.
auto round_key(const FitRound& r) {
  return std::make_tuple(r.missed, r.figures.flipped_faces,
                         r.figures.self_intersections - r.figures.self_intersections_inherited, r.figures.hausdorff);
}

// Self-intersecting faces the target allows on a fit's finest level.
double self_intersection_limit(const FitFigures& f, const FitTargets& t) {
  return t.self_intersection_fraction * static_cast<double>(f.finest_faces);
}

} // namespace

int automatic_levels(const Domain& domain, int max_levels, long long max_finest_faces) {
  const long long quads = std::max(1, domain.base.n_faces());
  int levels = std::max(1, max_levels);
  while (levels > 2 && max_finest_faces > 0 && quads * (1LL << (2 * (levels - 1))) > max_finest_faces) --levels;
  return levels;
}

FitFigures fit_figures(const Domain& domain, const Hierarchy& hierarchy, const SurfaceDistance& distance,
                       const SelfIntersections& self_intersections) {
  FitFigures f;
  f.hausdorff = distance.hausdorff;
  f.rms = distance.rms;
  f.mean = distance.mean;
  f.volume_ratio = distance.volume_ratio;
  f.flipped_faces = std::max(0, distance.flipped_faces);
  f.self_intersections = self_intersections.faces;
  f.finest_faces = hierarchy.n_levels() > 0 ? hierarchy.finest().n_faces() : 0;
  f.coarse_faces = domain.coarse.n_faces();
  f.quads = domain.base.n_faces();
  const QuadQuality q = measure_quad_quality(domain.base);
  f.shape_max = q.shape_max;
  f.shape_mean = q.shape_mean;
  f.regular_fraction = q.regular_fraction;
  return f;
}

std::vector<MissedTarget> missed_targets(const FitFigures& f, long long input_triangles, const FitTargets& t) {
  std::vector<MissedTarget> out;
  auto miss = [&](const char* figure, const char* stage, double value, double target) {
    out.push_back({figure, stage, value, target});
  };
  if (f.flipped_faces > 0) miss("flipped_faces", "hierarchy", f.flipped_faces, 0);
  const double si_limit = self_intersection_limit(f, t);
  const long long own = f.self_intersections - f.self_intersections_inherited;
  if (static_cast<double>(own) > si_limit) miss("self_intersections", "hierarchy", static_cast<double>(own), si_limit);
  const double hd = t.hausdorff_for(input_triangles);
  if (f.hausdorff > hd) miss("hausdorff", "hierarchy", f.hausdorff, hd);
  if (f.rms > t.rms) miss("rms", "hierarchy", f.rms, t.rms);
  if (std::isfinite(f.volume_ratio) && std::abs(1 - f.volume_ratio) > t.volume)
    miss("volume_ratio", "hierarchy", f.volume_ratio, t.volume);
  if (f.shape_max > t.shape_max) miss("shape_max", "domain", f.shape_max, t.shape_max);
  if (f.shape_mean > t.shape_mean) miss("shape_mean", "domain", f.shape_mean, t.shape_mean);
  if (f.regular_fraction < t.regular_fraction) miss("regular_fraction", "domain", f.regular_fraction, t.regular_fraction);
  return out;
}

FittedHierarchy fit_with_refinement(const TriangleMesh& mesh, const SurfaceQuery& surface, Domain domain,
                                    const DomainOptions& domain_options, const HierarchyOptions& hierarchy_options,
                                    const FitRefinementOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  const long long n_tri = static_cast<long long>(mesh.triangles.size());
  // the input's own crossings, measured once and only when a fit crosses itself beyond its target
  std::optional<SelfIntersections> input_crossing;
  auto fit = [&](Domain d, int regions_split, double feature_angle) {
    const auto t0 = std::chrono::steady_clock::now();
    FittedHierarchy r;
    HierarchyOptions hopt = hierarchy_options;
    if (options.automatic_levels) hopt.levels = automatic_levels(d, hierarchy_options.levels, options.max_finest_faces);
    r.hierarchy = build_hierarchy(mesh, surface, d, hopt);
    r.distance = measure_surface_distance(mesh, surface, r.hierarchy.finest(), options.distance);
    r.self_intersections = count_self_intersections(r.hierarchy.finest());
    r.domain = std::move(d);
    FitRound round;
    round.regions_split = regions_split;
    round.feature_angle_deg = feature_angle;
    round.figures = fit_figures(r.domain, r.hierarchy, r.distance, r.self_intersections);
    if (static_cast<double>(round.figures.self_intersections) > self_intersection_limit(round.figures, options.targets)) {
      if (!input_crossing) input_crossing = count_self_intersections(mesh);
      r.inherited = inherited_intersections(r.hierarchy.finest(), r.self_intersections, mesh, *input_crossing);
      round.figures.self_intersections_inherited = r.inherited.faces;
    }
    for (const MissedTarget& m : missed_targets(round.figures, n_tri, options.targets))
      round.missed_figures.push_back(m.figure);
    round.missed = static_cast<int>(round.missed_figures.size());
    round.seconds = seconds_since(t0);
    r.rounds.push_back(round);
    return r;
  };
  FittedHierarchy best = fit(std::move(domain), 0, domain_options.feature_angle_deg);
  std::vector<FitRound> rounds = best.rounds;
  // the current round's domain, hierarchy and measures (best holds the kept one)
  const FittedHierarchy* current = &best;
  FittedHierarchy latest;
  const bool decimated = best.domain.stats.extraction_faces > 0 && best.domain.stats.extraction_faces < n_tri;
  // a machined part's sharp edges as constraints (options.auto_features)
  bool machined_tested = false;
  MachinedEdges machined;
  if (options.auto_features && options.max_rounds > 0 && !decimated && !(domain_options.feature_angle_deg > 0) &&
      !missed_targets(best.rounds.back().figures, n_tri, options.targets).empty()) {
    machined_tested = true;
    machined = detect_machined_edges(mesh, build_topology(mesh), options.machined);
    if (machined.machined) {
      DomainOptions dopt = domain_options;
      dopt.feature_angle_deg = machined.feature_angle_deg;
      std::optional<Domain> with_features;
      try {
        with_features = build_domain(mesh, surface, dopt);
      } catch (const ProcessingError&) {
        // no domain with these constraints: the round without stands
      }
      if (with_features) {
        latest = fit(std::move(*with_features), 0, dopt.feature_angle_deg);
        rounds.push_back(latest.rounds.back());
        char what[120];
        std::snprintf(what, sizeof what, "fit refinement: machined part, sharp edges above %.0f degrees as constraints",
                      dopt.feature_angle_deg);
        log_round(options.log, what, latest.rounds.back());
        if (round_key(latest.rounds.back()) < round_key(best.rounds.back())) {
          best = std::move(latest);
          best.kept = static_cast<int>(rounds.size()) - 1;
        }
      }
    }
  }
  std::vector<double> area_limit;
  const std::vector<double> tri_area = options.max_rounds > 0 && !decimated ? face_areas(mesh) : std::vector<double>{};
  int extra_patches = 0;
  for (int round = 1; round <= options.max_rounds && !decimated; ++round) {
    const std::vector<MissedTarget> misses = missed_targets(current->rounds.back().figures, n_tri, options.targets);
    if (misses.empty()) break;
    if (options.max_seconds > 0 && seconds_since(t_start) > options.max_seconds) break;
    const Domain& d = current->domain;
    const std::vector<std::uint8_t> bad =
        locate_defects(mesh, surface, d, current->hierarchy, current->distance, current->self_intersections,
                       current->inherited, misses, options.targets);
    const int n_bad = static_cast<int>(std::count(bad.begin(), bad.end(), 1));
    if (n_bad == 0 || d.triangle_region.size() != mesh.triangles.size()) {
      log_message(options.log, LogLevel::info, "fit refinement: no region located under the missed targets");
      break;
    }
    // defects under most of the domain: the input, not the regions' size, is what the fit misses
    // (a triangle soup, a crumpled part); splitting every region would only double the work
    if (n_bad > options.max_split_fraction * static_cast<double>(bad.size())) {
      log_message(options.log, LogLevel::info,
                  "fit refinement: defects under " + std::to_string(n_bad) + " of " + std::to_string(bad.size()) +
                      " regions; the domain is not rebuilt");
      break;
    }
    std::vector<double> region_area(bad.size(), 0.0);
    for (std::size_t t = 0; t < tri_area.size(); ++t) region_area[d.triangle_region[t]] += tri_area[t];
    if (area_limit.empty()) area_limit.assign(mesh.triangles.size(), 0.0);
    for (std::size_t t = 0; t < area_limit.size(); ++t) {
      const int r = d.triangle_region[t];
      if (!bad[r]) continue;
      const double lim = options.split_fraction * region_area[r];
      area_limit[t] = area_limit[t] > 0 ? std::min(area_limit[t], lim) : lim;
    }
    extra_patches += n_bad * options.extra_patches_per_split;
    DomainOptions dopt = domain_options;
    dopt.feature_angle_deg = current->rounds.back().feature_angle_deg; // the refined domain's constraints
    dopt.cleanup.area_limit = area_limit;
    if (dopt.target_patches > 0) dopt.target_patches += extra_patches;
    else if (dopt.max_auto_patches > 0) dopt.max_auto_patches += extra_patches;
    Domain rebuilt;
    try {
      rebuilt = build_domain(mesh, surface, dopt);
    } catch (const ProcessingError&) {
      break; // the rounds so far stand
    }
    latest = fit(std::move(rebuilt), n_bad, dopt.feature_angle_deg);
    rounds.push_back(latest.rounds.back());
    {
      char what[120];
      std::snprintf(what, sizeof what, "fit refinement round %d: %d regions split", round, n_bad);
      log_round(options.log, what, latest.rounds.back());
    }
    if (round_key(latest.rounds.back()) < round_key(best.rounds.back())) {
      best = std::move(latest);
      best.kept = static_cast<int>(rounds.size()) - 1;
      current = &best;
    } else {
      current = &latest; // the next round refines this one's domain further
    }
  }
  best.rounds = std::move(rounds);
  best.machined_tested = machined_tested;
  best.machined = machined;
  return best;
}

} // namespace quadparam
