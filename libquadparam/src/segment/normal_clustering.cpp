// Normal-based clustering, §3.1 and §6: Laplacian smoothing of the face normals (10 passes), then
// Alg. 1 with the 26 cube directions as generators, stopping on no change or after 50 passes; the
// connected pieces of each cluster are the regions of P_N.
#include "quadparam/segment/normal_clustering.h"

#include "center_clustering.h"
#include "quadparam/segment/cleanup.h"

#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <numeric>

namespace quadparam {

std::vector<Vec3> smooth_normals(const TriangleMesh& mesh, const MeshTopology& topology, int iterations,
                                 std::span<const std::uint8_t> blocked, double max_angle_deg) {
  std::vector<Vec3> cur = face_normals(mesh);
  const double cos_max = max_angle_deg >= 180 ? -2.0 : std::cos(max_angle_deg * M_PI / 180.0);
  std::vector<Vec3> next(cur.size());
  const int n = static_cast<int>(cur.size());
  for (int it = 0; it < iterations; ++it) {
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 2048), [&](const tbb::blocked_range<int>& range) {
      for (int t = range.begin(); t < range.end(); ++t) {
        Vec3 sum = cur[t], all = cur[t];
        int agreeing = 0;
        for (int i = 0; i < 3; ++i) {
          const int c = 3 * t + i;
          const int o = topology.opposite[c];
          if (o < 0 || (!blocked.empty() && blocked[c])) continue;
          all += cur[o / 3];
          if (cur[t].dot(cur[o / 3]) < cos_max) continue;
          sum += cur[o / 3];
          ++agreeing;
        }
        // a face that agrees with none of its neighbours is noise, not a feature: average them all
        if (agreeing == 0) sum = all;
        const double len = sum.norm();
        next[t] = len > 0 ? Vec3(sum / len) : cur[t];
      }
    });
    cur.swap(next);
  }
  return cur;
}

std::vector<int> cluster_normals_of(std::span<const Vec3> normals, std::span<const int> faces,
                                    int max_iterations) {
  internal::CenterClusteringOptions opt;
  opt.max_iterations = max_iterations;
  return internal::cluster_centers(normals, faces, internal::cube_directions(), opt).labels;
}

NormalClustering cluster_normals(const TriangleMesh& mesh, const MeshTopology& topology,
                                 const NormalClusteringOptions& options, std::span<const std::uint8_t> blocked) {
  NormalClustering out;
  out.normals = smooth_normals(mesh, topology, options.smoothing_iterations, blocked, options.smoothing_max_angle_deg);
  std::vector<int> all(mesh.triangles.size());
  std::iota(all.begin(), all.end(), 0);
  internal::CenterClusteringOptions opt;
  opt.max_iterations = options.max_iterations;
  opt.min_change_fraction = options.min_change_fraction;
  auto run = internal::cluster_centers(out.normals, all, internal::cube_directions(), opt);
  out.iterations = run.iterations;
  out.cluster = std::move(run.labels);
  out.partition = connected_pieces(topology, out.cluster, blocked);
  const int min_faces = static_cast<int>(options.min_region_fraction * static_cast<double>(mesh.triangles.size()));
  if (min_faces > 1)
    merge_tiny_regions(topology, out.partition, min_faces, out.normals, options.merge_angle_deg, blocked);
  return out;
}

} // namespace quadparam
