// Alg. 2 (region sampling, §3.2) with the §6 strategy: F_R/2 uniform samples [39] on R \ B,
// farthest-first selection of up to N = F_R/4 starting from the sample farthest from B, keep N0
// where the max-min distance shows its largest jump [26]. Distances to B through a point grid; the
// farthest-first pass stops early once no larger jump is possible (exact, see the header).
#include "quadparam/segment/region_sampling.h"

#include "point_grid.h"
#include "region_analysis.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace quadparam {

namespace {

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

struct RegionSamples {
  std::vector<Vec3> points; // farthest-first order
  std::vector<int> faces;
  int n0 = 0;
};

class RegionSampler {
public:
  RegionSampler(const TriangleMesh& mesh, const MeshTopology& topo, std::span<const int> region_of,
                const RegionSamplingOptions& opt)
      : mesh_(mesh), topo_(topo), region_of_(region_of), opt_(opt) {}

  // want > 0: exactly that many (if available), else the automatic N0 (at least min_count).
  RegionSamples run(int region, std::span<const int> faces, int want, int min_count) const {
    RegionSamples out;
    const int fr = static_cast<int>(faces.size());
    if (fr == 0) return out;
    // 1. boundary faces B and their boundary points
    std::vector<int> interior;
    std::vector<Vec3> boundary_points;
    for (int t : faces) {
      bool on_b = false;
      for (int i = 0; i < 3; ++i) {
        const int c = 3 * t + i;
        const int o = topo_.opposite[c];
        if (o < 0 || region_of_[o / 3] != region) {
          on_b = true;
          const Vec3& a = mesh_.positions[internal::edge_from(mesh_, c)];
          const Vec3& b = mesh_.positions[internal::edge_to(mesh_, c)];
          boundary_points.push_back(a);
          boundary_points.push_back(0.5 * (a + b));
        }
      }
      if (!on_b) interior.push_back(t);
    }
    if (interior.empty()) interior.assign(faces.begin(), faces.end());
    // 2. uniform samples on R \ B
    const int n_samples = std::clamp(static_cast<int>(std::lround(opt_.sample_fraction * fr)), 1,
                                     std::max(1, opt_.max_samples));
    std::vector<double> cum(interior.size());
    double total = 0;
    for (std::size_t k = 0; k < interior.size(); ++k) {
      const auto& tri = mesh_.triangles[interior[k]];
      total += 0.5 * (mesh_.positions[tri[1]] - mesh_.positions[tri[0]])
                         .cross(mesh_.positions[tri[2]] - mesh_.positions[tri[0]])
                         .norm();
      cum[k] = total;
    }
    std::mt19937_64 rng(mix(opt_.seed ^ mix(static_cast<std::uint64_t>(region) + 1)));
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<Vec3> samples(n_samples);
    std::vector<int> sample_face(n_samples);
    for (int s = 0; s < n_samples; ++s) {
      std::size_t k;
      if (total > 0) {
        const double x = uni(rng) * total;
        k = std::min<std::size_t>(std::upper_bound(cum.begin(), cum.end(), x) - cum.begin(), interior.size() - 1);
      } else {
        k = static_cast<std::size_t>(uni(rng) * interior.size()) % interior.size();
      }
      double r1 = std::sqrt(uni(rng)), r2 = uni(rng);
      const auto& tri = mesh_.triangles[interior[k]];
      samples[s] = (1 - r1) * mesh_.positions[tri[0]] + r1 * (1 - r2) * mesh_.positions[tri[1]] +
                   r1 * r2 * mesh_.positions[tri[2]];
      sample_face[s] = interior[k];
    }
    // 3. s1: largest minimum distance to B
    std::vector<double> mind(n_samples, 0.0);
    int s1 = 0;
    double d1 = 0;
    if (!boundary_points.empty()) {
      internal::PointGrid grid(boundary_points);
      for (int s = 0; s < n_samples; ++s) {
        double d2 = 0;
        grid.nearest(samples[s], &d2);
        if (d2 > d1) {
          d1 = d2;
          s1 = s;
        }
      }
      d1 = std::sqrt(d1);
    }
    // 4-5. farthest-first
    const int n_max = std::clamp(static_cast<int>(opt_.select_fraction * fr), 1, std::max(1, opt_.max_selected));
    const int limit = want > 0 ? std::min(want, n_samples) : std::min(n_max, n_samples);
    std::vector<int> order{s1};
    std::vector<double> d{d1};
    for (int s = 0; s < n_samples; ++s) mind[s] = (samples[s] - samples[s1]).squaredNorm();
    mind[s1] = -1;
    double best_jump = -1;
    int best_n0 = 1;
    while (static_cast<int>(order.size()) < limit) {
      int pick = -1;
      double best = -1;
      for (int s = 0; s < n_samples; ++s)
        if (mind[s] > best) {
          best = mind[s];
          pick = s;
        }
      if (pick < 0 || best <= 0) break;
      const double di = std::sqrt(best);
      const double jump = d.back() - di;
      if (jump > best_jump) {
        best_jump = jump;
        best_n0 = static_cast<int>(order.size());
      }
      order.push_back(pick);
      d.push_back(di);
      mind[pick] = -1;
      for (int s = 0; s < n_samples; ++s)
        if (mind[s] >= 0) mind[s] = std::min(mind[s], (samples[s] - samples[pick]).squaredNorm());
      if (want <= 0 && static_cast<int>(order.size()) >= std::max(min_count, 2) && di <= best_jump) break;
    }
    // 6. retain N0
    int keep = want > 0 ? static_cast<int>(order.size()) : best_n0;
    keep = std::clamp(std::max(keep, min_count), 1, static_cast<int>(order.size()));
    out.n0 = keep;
    for (int i = 0; i < keep; ++i) {
      out.points.push_back(samples[order[i]]);
      out.faces.push_back(sample_face[order[i]]);
    }
    return out;
  }

private:
  const TriangleMesh& mesh_;
  const MeshTopology& topo_;
  std::span<const int> region_of_;
  const RegionSamplingOptions& opt_;
};

} // namespace

RegionSampling sample_regions(const TriangleMesh& mesh, const MeshTopology& topology,
                              const Partition& partition, const RegionSamplingOptions& options) {
  const int n_reg = partition.n_regions;
  std::vector<int> offsets(n_reg + 1, 0), faces(partition.triangle_region.size());
  for (int r : partition.triangle_region) ++offsets[r + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  {
    std::vector<int> fill(offsets.begin(), offsets.end() - 1);
    for (int t = 0; t < static_cast<int>(faces.size()); ++t) faces[fill[partition.triangle_region[t]]++] = t;
  }
  std::vector<int> want(n_reg, 0);
  if (options.target_generators > 0) {
    const std::vector<double> areas = face_areas(mesh);
    std::vector<double> region_area(n_reg, 0.0);
    double total = 0;
    for (int t = 0; t < static_cast<int>(areas.size()); ++t) {
      region_area[partition.triangle_region[t]] += areas[t];
      total += areas[t];
    }
    for (int r = 0; r < n_reg; ++r)
      want[r] = std::max(1, static_cast<int>(std::lround(total > 0 ? options.target_generators * region_area[r] / total
                                                                   : 1.0)));
  }
  RegionSampler sampler(mesh, topology, partition.triangle_region, options);
  std::vector<RegionSamples> per(n_reg);
  tbb::parallel_for(0, n_reg, [&](int r) {
    per[r] = sampler.run(r, std::span<const int>(faces.data() + offsets[r], offsets[r + 1] - offsets[r]), want[r], 1);
  });
  RegionSampling out;
  out.retained.resize(n_reg);
  for (int r = 0; r < n_reg; ++r) {
    out.retained[r] = per[r].n0;
    for (std::size_t i = 0; i < per[r].points.size(); ++i) {
      out.generators.push_back(per[r].points[i]);
      out.generator_face.push_back(per[r].faces[i]);
      out.generator_region.push_back(r);
    }
  }
  return out;
}

RegionSampling sample_faces(const TriangleMesh& mesh, const MeshTopology& topology,
                            std::span<const int> triangle_region, int region, std::span<const int> faces,
                            const RegionSamplingOptions& options, int min_count) {
  RegionSampler sampler(mesh, topology, triangle_region, options);
  RegionSamples s = sampler.run(region, faces, 0, min_count);
  RegionSampling out;
  out.retained = {s.n0};
  out.generators = std::move(s.points);
  out.generator_face = std::move(s.faces);
  out.generator_region.assign(out.generators.size(), region);
  return out;
}

} // namespace quadparam
