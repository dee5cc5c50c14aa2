// bench_metrics INPUT QPH [runs]: times the measures that `quadparam convert` takes of the finest
// level (the side task beside the bake): the numpy-compatible samples alone, the whole
// measure_surface_distance, and count_self_intersections; prints wall and CPU seconds per run.
#include "malloc_tuning.h" // the allocator settings quadparam runs with
#include "quadparam/hierarchy/hierarchy_io.h"
#include "quadparam/mesh/load.h"
#include "quadparam/metrics/self_intersection.h"
#include "quadparam/metrics/surface_distance.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

using namespace quadparam;

int main(int argc, char** argv) {
  qp_tool::use_huge_pages(argv);
  qp_tool::keep_freed_memory();
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_metrics INPUT QPH [runs]\n");
    return 1;
  }
  const int runs = argc > 3 ? std::atoi(argv[3]) : 3;
  const LoadResult in = load_mesh(argv[1]);
  const HierarchyFile hf = read_hierarchy(argv[2]);
  const PolyMesh& finest = hf.hierarchy.finest();
  const SurfaceQuery sq(in.mesh);
  auto timed = [](const char* what, auto&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    f();
    std::printf("%-22s %.3f s wall, %.3f s cpu\n", what,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                double(std::clock() - c0) / CLOCKS_PER_SEC);
  };
  for (int r = 0; r < runs; ++r) {
    timed("samples", [&] { (void)surface_distance_samples(in.mesh, finest); });
    SurfaceDistance d;
    timed("surface_distance", [&] { d = measure_surface_distance(in.mesh, sq, finest); });
    SelfIntersections si;
    timed("self_intersections", [&] { si = count_self_intersections(finest); });
    std::printf("hausdorff %.6f rms %.6f volume %.6f flipped %d points %lld + %lld\n", d.hausdorff, d.rms,
                d.volume_ratio, d.flipped_faces, d.input_to_mesh.points, d.mesh_to_input.points);
  }
  return 0;
}
