// Spatial partitioning, §3.2: Alg. 1 with d_f = barycentre(f) and the union of the region samples of
// Alg. 2 as generators; nearest generators through a uniform grid (not O(F x K)), §6.
#include "quadparam/segment/spatial_clustering.h"

#include "center_clustering.h"

#include <tbb/parallel_for.h>

#include <numeric>

namespace quadparam {

std::vector<Vec3> barycenters(const TriangleMesh& mesh) {
  std::vector<Vec3> out(mesh.triangles.size());
  tbb::parallel_for(std::size_t(0), out.size(), [&](std::size_t t) {
    const auto& tri = mesh.triangles[t];
    out[t] = (mesh.positions[tri[0]] + mesh.positions[tri[1]] + mesh.positions[tri[2]]) / 3.0;
  });
  return out;
}

std::vector<int> cluster_spatial_of(std::span<const Vec3> barycentres, std::span<const int> faces,
                                    std::span<const Vec3> generators, const SpatialClusteringOptions& options) {
  internal::CenterClusteringOptions opt;
  opt.max_iterations = options.max_iterations;
  opt.min_change_fraction = options.min_change_fraction;
  opt.use_grid = true;
  return internal::cluster_centers(barycentres, faces, std::vector<Vec3>(generators.begin(), generators.end()), opt)
      .labels;
}

SpatialClustering cluster_spatial(const TriangleMesh& mesh, const MeshTopology& topology,
                                  std::span<const Vec3> generators, const SpatialClusteringOptions& options,
                                  std::span<const std::uint8_t> blocked) {
  SpatialClustering out;
  const std::vector<Vec3> bary = barycenters(mesh);
  std::vector<int> all(bary.size());
  std::iota(all.begin(), all.end(), 0);
  internal::CenterClusteringOptions opt;
  opt.max_iterations = options.max_iterations;
  opt.min_change_fraction = options.min_change_fraction;
  opt.use_grid = true;
  auto run = internal::cluster_centers(bary, all, std::vector<Vec3>(generators.begin(), generators.end()), opt);
  out.iterations = run.iterations;
  out.centers = std::move(run.centers);
  out.partition = connected_pieces(topology, run.labels, blocked);
  return out;
}

} // namespace quadparam
