// Steps 1-5 of §2.2 (Fig. 1): normal-based clustering (§3.1) -> shape test (§6) -> region
// sampling, Alg. 2, and spatial clustering, Alg. 1 (§3.2) -> cleanup (§3.3) with regions clipped to
// constraint curves (§5) -> coarse mesh M_B (§3.4) -> quadrangulation and one Catmull-Clark step
// to M_H0 (§4.1). Large inputs: extraction on a decimated copy (§6), see extract_faces.
#include "quadparam/domain/build_domain.h"

#include "quadparam/domain/decimation.h"
#include "quadparam/domain/valence_two.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/metrics/quad_quality.h"

#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <optional>
#include <string>
#include <utility>

namespace quadparam {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Segmentation {
  Partition partition;
  DomainStats stats;
};

// Steps 1-3 of §2.2 on one mesh.
Segmentation segment(const TriangleMesh& mesh, const MeshTopology& topo, const Constraints& cons,
                     const NormalClustering& nc, const DomainOptions& opt, int target_generators) {
  Segmentation out;
  DomainStats& st = out.stats;
  const std::span<const std::uint8_t> blocked = cons.corner_constrained;
  const ShapeTest test = test_shapes(mesh, topo, nc.partition, nc.normals, blocked, opt.shape);
  st.shape_test_passed = test.passed;
  const bool want_more = opt.target_patches > 0 && nc.partition.n_regions < 0.7 * opt.target_patches;
  st.passed_shape_test = test.all_passed();
  if (test.all_passed() && !want_more) {
    st.spatial_regions = nc.partition.n_regions;
    if (opt.cleanup.area_limit.empty()) {
      out.partition = nc.partition;
      return out;
    }
    // the fit's local limits (CleanupOptions::area_limit) split the normal regions they cover
    CleanupOptions copt = opt.cleanup;
    copt.shape = opt.shape;
    copt.sampling = opt.sampling;
    copt.sampling.seed = opt.seed;
    copt.sampling.target_generators = 0;
    copt.spatial = opt.spatial;
    copt.merge_passing = false;
    CleanupResult cr = cleanup_regions(mesh, topo, nc.partition, nc.normals, blocked, copt);
    st.cleanup_rounds = cr.rounds;
    st.cleanup_splits = cr.area_splits + cr.forced_splits;
    out.partition = std::move(cr.partition);
    return out;
  }
  auto t0 = std::chrono::steady_clock::now();
  RegionSamplingOptions sopt = opt.sampling;
  sopt.seed = opt.seed;
  sopt.target_generators = target_generators;
  const RegionSampling samples = sample_regions(mesh, topo, nc.partition, sopt);
  st.spatial_generators = static_cast<int>(samples.generators.size());
  const SpatialClustering sc = cluster_spatial(mesh, topo, samples.generators, opt.spatial, blocked);
  st.spatial_regions = sc.partition.n_regions;
  st.seconds_refine = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  CleanupOptions copt = opt.cleanup;
  copt.shape = opt.shape;
  copt.sampling = sopt;
  copt.sampling.target_generators = 0;
  copt.spatial = opt.spatial;
  // regions merged back while unions pass R1-R3, down to the requested count or the automatic cap
  copt.target_regions = opt.target_patches > 0 ? opt.target_patches : opt.max_auto_patches;
  if (copt.target_regions <= 0) copt.merge_passing = false;
  CleanupResult cr = cleanup_regions(mesh, topo, sc.partition, nc.normals, blocked, copt);
  st.cleanup_rounds = cr.rounds;
  st.cleanup_normal_splits = cr.normal_splits;
  st.cleanup_spatial_splits = cr.spatial_splits;
  st.cleanup_splits = cr.normal_splits + cr.spatial_splits + cr.forced_splits + cr.area_splits;
  st.cleanup_merges = cr.merges;
  st.cleanup_sliver_merges = cr.sliver_merges;
  st.cleanup_forced_splits = cr.forced_splits;
  st.accepted_failing = cr.accepted_failing;
  st.seconds_cleanup = seconds_since(t0);
  out.partition = std::move(cr.partition);
  return out;
}

void check_input(const TriangleMesh& input) {
  if (input.triangles.empty() || input.positions.empty())
    throw ProcessingError("domain: the mesh has no triangles");
  for (const auto& tri : input.triangles)
    for (int v : tri)
      if (v < 0 || v >= static_cast<int>(input.positions.size()))
        throw std::invalid_argument("domain: triangle vertex index out of range");
}
//! Every stage queries closest points: refuse a triangle soup, on which each query visits a large
//! share of the triangles, before spending time quadratic in its size.
void check_overlap(const TriangleMesh& mesh, const SurfaceQuery& surface, double max_visits) {
  if (!(max_visits > 0) || mesh.triangles.size() <= static_cast<std::size_t>(max_visits)) return;
  constexpr std::size_t samples = 512;
  const std::size_t step = std::max<std::size_t>(1, mesh.triangles.size() / samples);
  std::vector<Vec3> centres;
  for (std::size_t t = 0; t < mesh.triangles.size() && centres.size() < samples; t += step) {
    const auto& tri = mesh.triangles[t];
    centres.push_back((mesh.positions[tri[0]] + mesh.positions[tri[1]] + mesh.positions[tri[2]]) / 3.0);
  }
  const double visits = surface.mean_closest_point_visits(centres);
  if (visits > max_visits)
    throw ProcessingError("domain: the triangles overlap like a polygon soup (a closest-point query visits " +
                          std::to_string(std::lround(visits)) + " of " + std::to_string(mesh.triangles.size()) +
                          " on average, a surface about 10): noise far above the triangle size?");
}
//! A soup of lone triangles is no surface (DomainOptions::max_lone_triangle_share): at least this
//! many parts of one or two triangles.
constexpr int kMinLoneParts = 8;
//! A soup of lone triangles is no surface (DomainOptions::max_lone_triangle_share).
void check_lone_triangles(const TriangleMesh& mesh, const MeshTopology& topo, double max_share) {
  if (!(max_share > 0) || topo.triangle_component.size() != mesh.triangles.size() || mesh.triangles.empty()) return;
  std::vector<int> size(topo.n_components, 0);
  for (int c : topo.triangle_component) ++size[c];
  long long lone = 0;
  int lone_parts = 0;
  for (int c : topo.triangle_component) lone += size[c] <= 2 ? 1 : 0;
  for (int n : size) lone_parts += n <= 2 ? 1 : 0;
  // a single triangle or quad is a surface (a disk); a soup is many such parts
  if (lone_parts >= kMinLoneParts && static_cast<double>(lone) > max_share * static_cast<double>(mesh.triangles.size()))
    throw ProcessingError("domain: a triangle soup, no surface: " + std::to_string(lone) + " of " +
                          std::to_string(mesh.triangles.size()) +
                          " triangles lie in parts of one or two triangles");
}
} // namespace

Domain build_domain(const TriangleMesh& input, const DomainOptions& opt) {
  check_input(input);
  const SurfaceQuery surface(input);
  return build_domain(input, surface, opt);
}

Domain build_domain(const TriangleMesh& input, const SurfaceQuery& surface, const DomainOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  check_input(input);
  const auto log = [&](const std::string& s) { log_message(opt.log, LogLevel::info, s); };
  check_overlap(input, surface, opt.max_query_visits);

  // §6: a medium-resolution copy for extraction when the input is large.
  long long extract = opt.extract_faces;
  if (extract <= 0 && static_cast<long long>(input.triangles.size()) > opt.auto_extract_above)
    extract = opt.auto_extract_faces;
  const bool decimated = extract > 0 && extract < static_cast<long long>(input.triangles.size());
  DecimationResult dec;
  double t_decimation = 0;
  // the fit's local area limits (CleanupOptions::area_limit, per input triangle) for the copy: each
  // decimated triangle takes the limit of the input triangle nearest its barycentre (an area of
  // the surface is the same on both)
  const DomainOptions* use = &opt;
  DomainOptions mapped;
  if (decimated) {
    const auto t_dec = std::chrono::steady_clock::now();
    DecimationOptions dopt;
    dopt.target_faces = extract;
    dopt.locked_edges = opt.feature_edges;
    dec = decimate_mesh(input, dopt);
    t_decimation = seconds_since(t_dec);
    log("domain: extraction on a copy decimated to " + std::to_string(dec.mesh.triangles.size()) + " faces (" +
        (dec.method == DecimationMethod::meshopt ? "meshoptimizer" : "OpenMesh") + ")");
    if (opt.cleanup.area_limit.size() == input.triangles.size()) {
      mapped = opt;
      mapped.cleanup.area_limit.assign(dec.mesh.triangles.size(), 0.0);
      tbb::parallel_for(std::size_t(0), dec.mesh.triangles.size(), [&](std::size_t t) {
        const auto& tri = dec.mesh.triangles[t];
        const Vec3 c = (dec.mesh.positions[tri[0]] + dec.mesh.positions[tri[1]] + dec.mesh.positions[tri[2]]) / 3.0;
        const ClosestPoint cp = surface.closest_point_near(c);
        if (cp.found()) mapped.cleanup.area_limit[t] = opt.cleanup.area_limit[cp.triangle];
      });
      use = &mapped;
    }
  }
  const DomainOptions& o = *use;
  const TriangleMesh& mesh = decimated ? dec.mesh : input;
  const MeshTopology topo = build_topology(mesh);
  check_lone_triangles(mesh, topo, opt.max_lone_triangle_share);

  ConstraintOptions copt;
  copt.feature_angle_deg = opt.feature_angle_deg;
  copt.feature_edges = decimated ? dec.locked_edges : opt.feature_edges;
  const Constraints cons = find_constraints(mesh, topo, copt);

  auto t0 = std::chrono::steady_clock::now();
  const NormalClustering nc = cluster_normals(mesh, topo, opt.normal, cons.corner_constrained);
  const double t_normal = seconds_since(t0);
  log("domain: normal clustering: " + std::to_string(nc.partition.n_regions) + " regions in " +
      std::to_string(nc.iterations) + " passes");

  Segmentation seg = segment(mesh, topo, cons, nc, o, o.target_patches);
  if (o.target_patches > 0 && seg.partition.n_regions > 0) {
    // one correction towards the requested number of coarse faces
    const double ratio = static_cast<double>(o.target_patches) / seg.partition.n_regions;
    if (std::abs(ratio - 1.0) > 0.2 && !(seg.stats.passed_shape_test && seg.stats.spatial_generators == 0)) {
      const int gens = std::max(1, static_cast<int>(std::lround(o.target_patches * ratio)));
      seg = segment(mesh, topo, cons, nc, o, gens);
    }
  }
  DomainStats st = seg.stats;
  st.seconds_normal = t_normal;
  st.normal_regions = nc.partition.n_regions;
  st.normal_iterations = nc.iterations;
  st.input_faces = static_cast<int>(input.triangles.size());
  st.extraction_faces = static_cast<int>(mesh.triangles.size());
  st.constraint_edges = cons.interior_edges();
  st.boundary_edges = cons.boundary_edges;

  t0 = std::chrono::steady_clock::now();
  CoarseMesh coarse = extract_coarse_mesh(mesh, topo, seg.partition, cons.corner_constrained, opt.coarse);
  std::vector<int> triangle_region = seg.partition.triangle_region;
  if (decimated) {
    // corners and border curves onto the full input; every input triangle takes the region of the
    // decimated triangle nearest to its barycentre
    const auto t_map = std::chrono::steady_clock::now();
    const SurfaceQuery coarse_surface(mesh);
    map_to_full_input(input, surface, mesh, coarse_surface, coarse, triangle_region, dec.vertex_input);
    st.seconds_map = seconds_since(t_map);
  }
  st.seconds_decimation = t_decimation;
  st.natural_corners = coarse.natural_corners;
  st.inserted_corners = coarse.inserted_corners;
  st.collapsed_edges = coarse.collapsed_edges;
  st.crease_borders = coarse.crease_borders;
  st.retracted_curve_edges = coarse.retracted_curve_edges;
  st.coarse_faces = coarse.mesh.n_faces();
  st.coarse_vertices = coarse.mesh.n_vertices();
  st.seconds_coarse = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  const Quadrangulation quads = quadrangulate(coarse.mesh, opt.quadrangulation);
  {
    QuadrangulationOptions plain = opt.quadrangulation;
    plain.valence_weight = 0;
    const Quadrangulation q0 = quadrangulate(coarse.mesh, plain);
    st.irregular_without_valence_preference = q0.irregular_vertices;
    st.triangles_without_valence_preference = q0.triangles;
  }
  st.triangles_after_quadrangulation = quads.triangles;
  st.irregular_after_quadrangulation = quads.irregular_vertices;
  const TriangleMesh& full = input;
  const Quadrangulation split = subdivide_chords(full, coarse, quads, opt.chords);
  st.subdivided_chords = split.subdivided_chords;
  BaseMesh base = build_base_mesh(full, surface, coarse, split, triangle_region, opt.base);
  st.removed_valence_two = remove_valence_two_vertices(base, opt.valence_two);
  st.base_quads = base.mesh.n_faces();
  st.seconds_base = seconds_since(t0);
  st.seconds_total = seconds_since(t_start);
  log("domain: " + std::to_string(st.coarse_faces) + " coarse faces, " + std::to_string(st.base_quads) +
      " quads in M_H0");

  Domain d;
  d.coarse = std::move(coarse.mesh);
  d.base = std::move(base.mesh);
  d.triangle_region = std::move(triangle_region);
  d.triangle_base_face = std::move(base.triangle_base_face);
  d.base_face_region = std::move(base.face_coarse_face);
  d.base_curves = std::move(base.curves);
  d.stats = st;
  return d;
}

bool prefer_refined_domain(const Domain& own, const Domain& refined) {
  const double worst = measure_quad_quality(own.base).shape_max;
  const double refined_worst = measure_quad_quality(refined.base).shape_max;
  return refined_worst <= std::max(worst, kDegenerateShapeNumber);
}

ChosenDomain build_domain_or_refined(const TriangleMesh& mesh, const SurfaceQuery& surface, RefinedMesh refined,
                                     const DomainOptions& options) {
  // the input's own parts decide whether it is a soup (its split copy's parts are larger)
  check_lone_triangles(mesh, build_topology(mesh), options.max_lone_triangle_share);
  std::optional<Domain> own;
  std::exception_ptr own_error;
  try {
    own = build_domain(mesh, surface, options);
  } catch (const ProcessingError&) {
    if (refined.steps == 0) throw;
    own_error = std::current_exception();
  }
  ChosenDomain out;
  if (refined.steps > 0) {
    DomainOptions refined_options = options;
    refined_options.feature_edges = refined.edges;
    std::optional<SurfaceQuery> refined_surface(std::in_place, refined.mesh);
    std::optional<Domain> split;
    try {
      split = build_domain(refined.mesh, *refined_surface, refined_options);
    } catch (const ProcessingError&) {
      if (!own) std::rethrow_exception(own_error);
    }
    out.refined_used = split && (!own || prefer_refined_domain(*own, *split));
    if (out.refined_used) {
      std::swap(own, split);
      out.refined_surface = std::move(refined_surface);
    }
    out.rejected = std::move(split);
  }
  out.domain = std::move(*own);
  out.refined = std::move(refined);
  return out;
}

} // namespace quadparam
