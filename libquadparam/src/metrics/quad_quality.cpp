// Face shape distribution and valence histogram of §6 (Table 1, H_S and H_v): shape number of a
// quad = mean of the condition numbers (|p_j - p_i|^2 + |p_j+2 - p_i|^2) / (2 A) of its corners.
#include "quadparam/metrics/quad_quality.h"

#include <algorithm>
#include <cstdint>

namespace quadparam {

namespace {
double corner_condition(const Vec3& p, const Vec3& next, const Vec3& prev) {
  const Vec3 a = next - p, b = prev - p;
  const double twice_area = a.cross(b).norm();
  if (!(twice_area > 1e-300)) return 1e6;
  return std::min(1e6, (a.squaredNorm() + b.squaredNorm()) / (2 * twice_area));
}
std::uint64_t key(int a, int b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
}
} // namespace

QuadQuality measure_quad_quality(const PolyMesh& mesh, const QuadQualityOptions& options) {
  QuadQuality q;
  const int nv = mesh.n_vertices();
  q.faces = mesh.n_faces();
  std::vector<int> valence(nv, 0);
  std::vector<std::uint64_t> keys;
  for (int f = 0; f < mesh.n_faces(); ++f) {
    const auto fv = mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      ++valence[fv[i]];
      keys.push_back(key(fv[i], fv[(i + 1) % fv.size()]));
    }
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint8_t> boundary(nv, 0);
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i + 1;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    if (j - i == 1) {
      boundary[static_cast<int>(keys[i] >> 32)] = 1;
      boundary[static_cast<int>(keys[i] & 0xffffffffu)] = 1;
    }
    i = j;
  }
  for (int v = 0; v < nv; ++v) {
    if (valence[v] == 0) continue;
    ++q.vertices;
    ++q.valence_histogram[valence[v]];
    if (valence[v] != (boundary[v] ? 2 : 4)) ++q.irregular_vertices;
  }
  q.regular_fraction = q.vertices > 0 ? 1.0 - static_cast<double>(q.irregular_vertices) / q.vertices : 1.0;
  const int bins = std::max(1, options.shape_bins);
  q.shape_counts.assign(bins, 0);
  for (int b = 0; b <= bins; ++b) q.shape_bin_edges.push_back(options.shape_bin_start + b * options.shape_bin_width);
  q.shape_numbers.assign(mesh.n_faces(), 0.0);
  double sum = 0;
  for (int f = 0; f < mesh.n_faces(); ++f) {
    if (mesh.face_size(f) != 4) continue;
    const auto fv = mesh.face(f);
    const Vec3* p[4] = {&mesh.positions[fv[0]], &mesh.positions[fv[1]], &mesh.positions[fv[2]], &mesh.positions[fv[3]]};
    double s = 0;
    for (int i = 0; i < 4; ++i) s += corner_condition(*p[i], *p[(i + 1) % 4], *p[(i + 3) % 4]);
    s *= 0.25;
    q.shape_numbers[f] = s;
    ++q.quads;
    sum += s;
    q.shape_max = std::max(q.shape_max, s);
    int b = static_cast<int>((s - options.shape_bin_start) / options.shape_bin_width);
    b = std::clamp(b, 0, bins - 1);
    ++q.shape_counts[b];
  }
  q.shape_mean = q.quads > 0 ? sum / q.quads : 0.0;
  return q;
}

} // namespace quadparam
