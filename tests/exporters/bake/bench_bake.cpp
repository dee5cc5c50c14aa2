// Benchmark (not a test): times the atlas and the bake of a converted scan.
// usage: bench_bake INPUT HIERARCHY.qph [atlas_size=2048] [coarsest_only 0|1] [threads=0]
//        [normal_rays face|level|view] [out.glb]
// Prints one line per phase; PNG encoding is not part of the bake.
#include "malloc_tuning.h" // the allocator settings quadparam runs with
#include "quadparam/export/atlas.h"
#include "quadparam/export/bake.h"
#include "quadparam/export/gltf_writer.h"
#include "quadparam/mesh/image_io.h"
#include "quadparam/hierarchy/hierarchy_io.h"
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/surface_query.h"

#include <tbb/global_control.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

using namespace quadparam;

int main(int argc, char** argv) {
  qp_tool::use_huge_pages(argv);
  qp_tool::keep_freed_memory();
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_bake INPUT HIERARCHY.qph [atlas_size] [coarsest_only 0|1] [threads]\n");
    return 1;
  }
  const int size = argc > 3 ? std::atoi(argv[3]) : 2048;
  const bool coarsest_only = argc > 4 && std::atoi(argv[4]) != 0;
  const int threads = argc > 5 ? std::atoi(argv[5]) : 0;
  std::unique_ptr<tbb::global_control> gc;
  if (threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  using clock = std::chrono::steady_clock;
  auto t = clock::now();
  std::clock_t cpu = std::clock();
  // Wall time and process CPU time (on a shared machine CPU / cores bounds the unloaded wall time).
  auto lap = [&](const char* what) {
    const auto now = clock::now();
    const std::clock_t c = std::clock();
    std::printf("%-10s %.3f s wall, %.3f s cpu\n", what, std::chrono::duration<double>(now - t).count(),
                double(c - cpu) / CLOCKS_PER_SEC);
    t = now;
    cpu = c;
  };
  const LoadResult in = load_mesh(argv[1]);
  const HierarchyFile hf = read_hierarchy(argv[2]);
  lap("load");
  const SurfaceQuery sq(in.mesh);
  lap("bvh");
  AtlasOptions ao;
  ao.atlas_size = size;
  AtlasLayout layout = build_atlas(in.mesh, hf.domain, hf.hierarchy, ao);
  lap("atlas");
  {
    double content = 0;
    for (const Chart& c : layout.charts) content += double(c.width - 2 * layout.gutter) * (c.height - 2 * layout.gutter);
    std::printf("content area / atlas %.4f, coverage / content %.4f\n", content / (double(layout.width) * layout.height),
                layout.stats.utilization * layout.width * layout.height / content);
    for (int k : {0, (int)layout.levels.size() - 1}) {
      std::vector<double> area(layout.charts.size(), 0);
      const LevelMesh& m = layout.levels[k];
      for (std::size_t t = 0; t < m.n_triangles(); ++t) {
        const Vec2f a = m.uvs[m.indices[3 * t]], b = m.uvs[m.indices[3 * t + 1]], c = m.uvs[m.indices[3 * t + 2]];
        area[m.triangle_chart[t]] += 0.5 * std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x()) * layout.width * layout.height;
      }
      int hist[11] = {0};
      double wsum[11] = {0};
      for (std::size_t c = 0; c < layout.charts.size(); ++c) {
        const Chart& ch = layout.charts[c];
        const double content = double(ch.width - 2 * layout.gutter) * (ch.height - 2 * layout.gutter);
        const int b = std::min(10, int(area[c] / content * 10));
        ++hist[b];
        wsum[b] += content;
      }
      std::printf("level %d fill histogram (count, content share):", k);
      for (int b = 0; b <= 10; ++b) std::printf(" %d:%d/%.3f", b, hist[b], wsum[b] / (double(layout.width) * layout.height));
      std::printf("\n");
    }
    for (int k = 0; k < (int)layout.levels.size(); ++k)
      std::printf("level %d coverage %.4f\n", k, atlas_coverage(layout.levels[k], layout.width, layout.height));
  }
  if (coarsest_only) { // colour + the coarsest level's normal map only: drop the middle levels
    LevelMesh finest = layout.levels.back();
    LevelMesh coarsest = layout.levels.front();
    layout.levels = {coarsest, finest};
  }
  BakeOptions bo;
  const std::string mode = argc > 6 ? argv[6] : "face";
  bo.normal_rays = mode == "view" ? NormalRays::view : mode == "level" ? NormalRays::level_normal : NormalRays::face_normal;
  const BakeResult r = bake_textures(in.mesh, sq, layout, bo);
  lap("bake");
  std::printf("atlas %dx%d charts %d (skewed %d, rectangle %d, grid %d, fallback %d, retried %d, occluded %d) "
              "utilization %.4f rectangle_fill %.4f density %.2f\n",
              layout.width, layout.height, layout.stats.charts, layout.stats.skewed_charts,
              layout.stats.rectangle_charts, layout.stats.grid_charts, layout.stats.fallback_charts, layout.stats.retried_charts,
              layout.stats.occluded_charts, layout.stats.utilization, layout.stats.rectangle_fill,
              layout.stats.texel_density);
  std::printf("bake reused %lld\n", r.stats.reused_hits);
  std::printf("bake rays %lld covered %lld missed %lld dilated %lld seconds %.3f maps %zu\n", r.stats.rays,
              r.stats.covered_texels, r.stats.missed_texels, r.stats.dilated_texels, r.stats.seconds,
              r.normal_per_level.size());
  if (argc > 7) { // asset for evalbake.py (all levels must have been baked)
    AssetContent content;
    content.base = hf.hierarchy.levels[0];
    content.color.bytes = encode_image(r.color, "png");
    content.color.mime_type = "image/png";
    for (const Image& im : r.normal_per_level) content.normal_maps.push_back({encode_image(im, "png"), "image/png"});
    content.levels = layout.levels;
    const auto bytes = make_glb(content);
    std::FILE* f = std::fopen(argv[7], "wb");
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
    lap("glb");
  }
  return 0;
}
