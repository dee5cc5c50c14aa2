// bench_hierarchy MESH OUTDIR [--domain-vertices N] [--levels L] [--samples N]
// Times build_hierarchy on a scan over a stand-in domain (decimated input + one Catmull-Clark step,
// test_domains.h) unless the real domain stage is available, writes level{k}.obj and prints one
// JSON line with faces per level, the metrics of level L-1 against the input and the times.
#include "malloc_tuning.h" // the allocator settings quadparam runs with
#include "test_domains.h"

#include "quadparam/domain/build_domain.h"
#include "quadparam/hierarchy/build_hierarchy.h"
#include "quadparam/hierarchy/hierarchy_io.h"
#include "quadparam/mesh/load.h"
#include "quadparam/metrics/surface_distance.h"

#include <chrono>
#include <cmath>
#include <sys/resource.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

using namespace quadparam;
namespace fs = std::filesystem;

static double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

static void write_poly_obj(const fs::path& path, const PolyMesh& m) {
  std::ofstream out(path);
  out.precision(17);
  for (const Vec3& p : m.positions) out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (int f = 0; f < m.n_faces(); ++f) {
    out << 'f';
    for (int v : m.face(f)) out << ' ' << v + 1;
    out << '\n';
  }
}

int main(int argc, char** argv) {
  qp_tool::use_huge_pages(argv);
  qp_tool::keep_freed_memory();
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_hierarchy MESH OUTDIR [--domain-vertices N] [--levels L] [--samples N] [--cover-distance D] [--untangle N] [--untangle-kernel N]\n");
    return 1;
  }
  int domain_vertices = 0, levels = 4, samples = 200000;
  double feature_angle = 0;
  int regularize_steps = HierarchyOptions{}.regularize_steps;
  double projection_bound = HierarchyOptions{}.projection_bound;
  int regularize_from = HierarchyOptions{}.regularize_from_level;
  int untangle = HierarchyOptions{}.untangle_passes;
  int untangle_kernel = HierarchyOptions{}.untangle_kernel_passes;
  double cover_distance = -1; // < 0: HierarchyOptions default
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--domain-vertices") domain_vertices = std::atoi(argv[i + 1]);
    else if (a == "--levels") levels = std::atoi(argv[i + 1]);
    else if (a == "--samples") samples = std::atoi(argv[i + 1]);
    else if (a == "--feature-angle") feature_angle = std::atof(argv[i + 1]);
    else if (a == "--regularize-steps") regularize_steps = std::atoi(argv[i + 1]);
    else if (a == "--projection-bound") projection_bound = std::atof(argv[i + 1]);
    else if (a == "--regularize-from") regularize_from = std::atoi(argv[i + 1]);
    else if (a == "--untangle") untangle = std::atoi(argv[i + 1]);
    else if (a == "--untangle-kernel") untangle_kernel = std::atoi(argv[i + 1]);
    else if (a == "--cover-distance") cover_distance = std::atof(argv[i + 1]);
  }
  const fs::path outdir = argv[2];
  fs::create_directories(outdir);
  auto t0 = std::chrono::steady_clock::now();
  const TriangleMesh input = load_mesh(argv[1]).mesh;
  const double t_load = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  Domain domain;
  if (domain_vertices > 0) {
    domain = qptest::decimated_domain(input, domain_vertices);
  } else {
    DomainOptions dopt;
    dopt.feature_angle_deg = feature_angle;
    domain = build_domain(input, dopt);
  }
  const double t_domain = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const SurfaceQuery query(input);
  const double t_query = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  auto cpu = [] {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  };
  const double cpu0 = cpu();
  HierarchyOptions ho;
  ho.levels = levels;
  ho.regularize_steps = regularize_steps;
  ho.projection_bound = projection_bound;
  ho.regularize_from_level = regularize_from;
  ho.untangle_passes = untangle;
  ho.untangle_kernel_passes = untangle_kernel;
  if (cover_distance >= 0) ho.cover_distance = cover_distance;
  if (std::getenv("QP_VERBOSE"))
    ho.log = [](LogLevel, std::string_view m) { std::fprintf(stderr, "%.*s\n", int(m.size()), m.data()); };
  std::vector<ResamplingLevelStats> st;
  Hierarchy h = build_hierarchy(input, query, domain, ho, &st);
  for (int rep = 1; rep < (std::getenv("QP_REPEAT") ? std::atoi(std::getenv("QP_REPEAT")) : 1); ++rep)
    h = build_hierarchy(input, query, domain, ho, &st);
  const double t_hier = seconds_since(t0);
  const double cpu_hier = cpu() - cpu0;
  t0 = std::chrono::steady_clock::now();
  SurfaceDistanceOptions mo;
  mo.samples = samples;
  const SurfaceDistance d = measure_surface_distance(input, query, h.finest(), mo);
  const double t_metrics = seconds_since(t0);
  for (int k = 0; k < h.n_levels(); ++k) write_poly_obj(outdir / ("level" + std::to_string(k) + ".obj"), h.levels[k]);
  write_hierarchy(outdir / "hierarchy.qph", h, &domain);
  write_poly_obj(outdir / "domain.obj", domain.base);
  std::printf("{\"mesh\": \"%s\", \"input_faces\": %zu, \"faces_per_level\": [", argv[1], input.triangles.size());
  for (int k = 0; k < h.n_levels(); ++k) std::printf("%s%d", k ? ", " : "", h.levels[k].n_faces());
  std::printf("], \"hausdorff\": %.6g, \"in_to_mesh_max\": %.6g, \"mesh_to_in_max\": %.6g, \"rms\": %.6g, "
              "\"rms_in_to_mesh\": %.6g, \"rms_mesh_to_in\": %.6g, \"mean\": %.6g, \"volume_ratio\": %.8g, "
              "\"flipped\": %d, \"kept_last\": %d, \"closest_last\": %d, \"flipped_left\": %d, \"base_faces\": %d, "
              "\"cpu_hierarchy\": %.3f, \"t_load\": %.3f, \"t_domain\": %.3f, \"t_query\": %.3f, \"t_hierarchy\": %.3f, \"t_metrics\": %.3f}\n",
              d.hausdorff, d.input_to_mesh.max, d.mesh_to_input.max, d.rms, d.input_to_mesh.rms, d.mesh_to_input.rms,
              d.mean, std::isnan(d.volume_ratio) ? -1.0 : d.volume_ratio, d.flipped_faces, st.back().kept, st.back().closest_points, st.back().flipped_left, domain.base.n_faces(), cpu_hier, t_load, t_domain,
              t_query, t_hier, t_metrics);
  return 0;
}
