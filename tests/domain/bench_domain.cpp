// Benchmark and report driver for build_domain (not a test): for each mesh file, prints input faces,
// coarse faces, M_H0 quads, regular %, mean shape number, wall time and a topology comparison.
// usage: bench_domain [--threads N] [--target N] [--extract N] [--subdivide N] [--repeat N] [--shape-passes N]
//                     [--check-threads] [-v] [--stats] files...
// --extract N: the domain on a copy decimated to N faces (N at least the input's faces: on the input itself).
#include "poly_checks.h"
#include "quadparam/domain/build_domain.h"
#include "quadparam/mesh/load.h"
#include "quadparam/metrics/quad_quality.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

using namespace quadparam;

namespace {
bool same_domain(const Domain& a, const Domain& b) {
  return a.base.positions == b.base.positions && a.base.face_vertices == b.base.face_vertices &&
         a.coarse.face_vertices == b.coarse.face_vertices && a.triangle_region == b.triangle_region &&
         a.triangle_base_face == b.triangle_base_face;
}
} // namespace

int main(int argc, char** argv) {
  int threads = 0, target = 0, repeat = 1;
  long long extract = 0;
  bool check_threads = false, verbose = false, stats = false;
  int subdivide = 0; // 1-to-4 midpoint subdivisions of every input (to make a 1M-face scan)
  int shape_passes = -1; // < 0: the default of BaseMeshOptions
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--target") && i + 1 < argc) target = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--extract") && i + 1 < argc) extract = std::atoll(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--shape-passes") && i + 1 < argc) shape_passes = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--check-threads")) check_threads = true;
    else if (!std::strcmp(argv[i], "-v")) verbose = true;
    else if (!std::strcmp(argv[i], "--stats")) stats = true; // the stage figures and times of -v only
    else if (!std::strcmp(argv[i], "--subdivide") && i + 1 < argc) subdivide = std::atoi(argv[++i]);
    else files.push_back(argv[i]);
  }
  std::unique_ptr<tbb::global_control> gc;
  if (threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  std::printf("%-28s %8s %6s %7s %7s %7s %6s %6s %8s %s\n", "mesh", "faces", "normR", "coarse", "quads", "reg%",
              "shape", "smax", "time_s", "topology");
  for (const std::string& file : files) {
    LoadResult lr;
    try {
      LoadOptions lo;
      lo.load_textures = false;
      lr = load_mesh(file, lo);
    } catch (const std::exception& e) {
      std::printf("%-28s load failed: %s\n", std::filesystem::path(file).filename().c_str(), e.what());
      continue;
    }
    TriangleMesh& mesh = lr.mesh;
    for (int s = 0; s < subdivide; ++s) {
      std::map<std::pair<int, int>, int> mid;
      auto midpoint = [&](int a, int b) {
        const auto k = std::minmax(a, b);
        auto it = mid.find(k);
        if (it != mid.end()) return it->second;
        mesh.positions.push_back(0.5 * (mesh.positions[a] + mesh.positions[b]));
        return mid[k] = static_cast<int>(mesh.positions.size()) - 1;
      };
      std::vector<std::array<int, 3>> tris;
      for (const auto& t : mesh.triangles) {
        const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
        tris.push_back({t[0], ab, ca});
        tris.push_back({ab, t[1], bc});
        tris.push_back({ca, bc, t[2]});
        tris.push_back({ab, bc, ca});
      }
      mesh.triangles.swap(tris);
      mesh.colors.clear();
      mesh.corner_uvs.clear();
      mesh.triangle_texture.clear();
    }
    const TopologySummary in = summarize_topology(mesh, build_topology(mesh));
    DomainOptions opt;
    opt.target_patches = target;
    opt.extract_faces = extract;
    if (shape_passes >= 0) opt.base.shape_passes = shape_passes;
    Domain d;
    double best = 1e300;
    try {
      for (int r = 0; r < repeat; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        d = build_domain(mesh, opt);
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
    } catch (const std::exception& e) {
      std::printf("%-28s domain failed: %s\n", std::filesystem::path(file).filename().c_str(), e.what());
      continue;
    }
    const QuadQuality q = measure_quad_quality(d.base);
    if (verbose) {
      auto now = [] { return std::chrono::steady_clock::now(); };
      auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
      const MeshTopology topo = build_topology(mesh);
      const Constraints cons = find_constraints(mesh, topo);
      auto t0 = now();
      const NormalClustering nc = cluster_normals(mesh, topo, {}, cons.corner_constrained);
      auto t1 = now();
      const RegionSampling rs = sample_regions(mesh, topo, nc.partition, {});
      auto t2 = now();
      const SpatialClustering sc = cluster_spatial(mesh, topo, rs.generators, {}, cons.corner_constrained);
      auto t3 = now();
      const ShapeTest st = test_shapes(mesh, topo, sc.partition, face_normals(mesh), cons.corner_constrained);
      auto t4 = now();
      int f_disk = 0, f_conv = 0, f_close = 0, f_h = 0, f_c3 = 0;
      for (const RegionShape& r : st.regions) {
        f_disk += !r.disk;
        f_c3 += r.disk && r.corners < 3;
        f_conv += r.disk && r.corners >= 3 && !r.convex;
        f_close += r.disk && r.corners >= 3 && !r.boundary_close;
        f_h += !r.height_field;
      }
      std::vector<double> angles;
      for (const RegionShape& r : st.regions) angles.push_back(r.max_normal_angle_deg);
      std::sort(angles.begin(), angles.end());
      if (!angles.empty())
        std::printf("   max normal angle per region: median %.1f p90 %.1f max %.1f\n", angles[angles.size() / 2],
                    angles[angles.size() * 9 / 10], angles.back());
      std::printf("   stages: normal %.3f (it %d) sampling %.3f spatial %.3f (it %d) shape %.3f; spatial regions %d "
                  "fail: disk %d c<3 %d convex %d close %d height %d\n",
                  secs(t0, t1), nc.iterations, secs(t1, t2), secs(t2, t3), sc.iterations, secs(t3, t4),
                  sc.partition.n_regions, f_disk, f_c3, f_conv, f_close, f_h);
    }
    if (verbose && mesh.triangles.size() < 200) {
      const MeshTopology topo = build_topology(mesh);
      const Constraints cons = find_constraints(mesh, topo);
      const NormalClustering nc = cluster_normals(mesh, topo, {}, cons.corner_constrained);
      const ShapeTest st = test_shapes(mesh, topo, nc.partition, face_normals(mesh), cons.corner_constrained);
      for (const RegionShape& r : st.regions)
        std::printf("   region: disk %d corners %d convex %d close %d height %d angle %.1f\n", r.disk, r.corners,
                    r.convex, r.boundary_close, r.height_field, r.max_normal_angle_deg);
    }
    const qptest::PolyTopology pt = qptest::poly_topology(d.base);
    const bool topo_ok = pt.manifold && d.base.is_all_quads() && pt.genus == in.genus &&
                         pt.components == in.components && pt.boundary_loops == in.boundary_loops;
    std::printf("%-28s %8zu %6d %7d %7d %7.2f %6.3f %6.2f %8.3f %s (g %d/%d c %d/%d b %d/%d)\n",
                std::filesystem::path(file).filename().c_str(), mesh.triangles.size(), d.stats.normal_regions,
                d.coarse.n_faces(), d.base.n_faces(), 100 * q.regular_fraction, q.shape_mean, q.shape_max, best,
                topo_ok ? "ok" : "MISMATCH", pt.genus, in.genus, pt.components, in.components, pt.boundary_loops,
                in.boundary_loops);
    if (verbose || stats) {
      const DomainStats& s = d.stats;
      std::printf("   passed_shape=%d gens=%d spatialR=%d rounds=%d nsplit=%d ssplit=%d merges=%d forced=%d "
                  "accepted_failing=%d corners=%d+%d collapsed=%d tris=%d irregB=%d (no pref %d, tris %d)\n"
                  "   t: decimation %.3f normal %.3f refine %.3f cleanup %.3f coarse %.3f (map %.3f) base %.3f total %.3f\n",
                  s.passed_shape_test, s.spatial_generators, s.spatial_regions, s.cleanup_rounds,
                  s.cleanup_normal_splits, s.cleanup_spatial_splits, s.cleanup_merges, s.cleanup_forced_splits,
                  s.accepted_failing, s.natural_corners, s.inserted_corners, s.collapsed_edges,
                  s.triangles_after_quadrangulation, s.irregular_after_quadrangulation,
                  s.irregular_without_valence_preference, s.triangles_without_valence_preference, s.seconds_decimation,
                  s.seconds_normal, s.seconds_refine, s.seconds_cleanup, s.seconds_coarse, s.seconds_map, s.seconds_base,
                  s.seconds_total);
      std::printf("   shape hist:");
      for (std::size_t b = 0; b < q.shape_counts.size(); ++b) std::printf(" %.1f:%d", q.shape_bin_edges[b], q.shape_counts[b]);
      std::printf("\n");
      std::printf("   valence:");
      for (const auto& [v, n] : q.valence_histogram) std::printf(" %d:%d", v, n);
      std::printf("\n");
    }
    if (check_threads) {
      Domain d1, d2;
      {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
        d1 = build_domain(mesh, opt);
      }
      {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
        d2 = build_domain(mesh, opt);
      }
      std::printf("   determinism 1 vs 2 threads: %s\n", same_domain(d1, d2) && same_domain(d1, d) ? "identical" : "DIFFERENT");
    }
    std::fflush(stdout);
  }
  return 0;
}
