// bench_make_dense IN OUT.ply [STEPS]: writes a denser copy of a mesh for the 1M-face benchmarks by
// STEPS rounds of 1-to-4 midpoint subdivision (default 1: igea_large.ply's 268,686 faces become
// 1,074,744), binary little-endian PLY.
#include "quadparam/mesh/load.h"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <unordered_map>

using namespace quadparam;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_make_dense IN OUT.ply [STEPS]\n");
    return 1;
  }
  const int steps = argc > 3 ? std::atoi(argv[3]) : 1;
  TriangleMesh m;
  try {
    m = load_mesh(argv[1]).mesh;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "Error: %s\n", e.what());
    return 2;
  }
  for (int s = 0; s < steps; ++s) {
    std::unordered_map<unsigned long long, int> mid;
    mid.reserve(m.triangles.size() * 2);
    auto midpoint = [&](int a, int b) {
      const unsigned long long key = (static_cast<unsigned long long>(std::min(a, b)) << 32) | unsigned(std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
      const int idx = static_cast<int>(m.positions.size()) - 1;
      mid.emplace(key, idx);
      return idx;
    };
    std::vector<std::array<int, 3>> next;
    next.reserve(m.triangles.size() * 4);
    for (const auto& t : m.triangles) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.push_back({t[0], a, c});
      next.push_back({t[1], b, a});
      next.push_back({t[2], c, b});
      next.push_back({a, b, c});
    }
    m.triangles = std::move(next);
  }
  std::FILE* f = std::fopen(argv[2], "wb");
  if (!f) {
    std::fprintf(stderr, "Error: %s: cannot write\n", argv[2]);
    return 3;
  }
  std::fprintf(f, "ply\nformat binary_little_endian 1.0\nelement vertex %zu\nproperty float x\nproperty float y\n"
                  "property float z\nelement face %zu\nproperty list uchar int vertex_indices\nend_header\n",
               m.positions.size(), m.triangles.size());
  for (const auto& p : m.positions) {
    const float v[3] = {float(p.x()), float(p.y()), float(p.z())};
    std::fwrite(v, sizeof v, 1, f);
  }
  for (const auto& t : m.triangles) {
    const unsigned char n = 3;
    std::fwrite(&n, 1, 1, f);
    std::fwrite(t.data(), sizeof(int), 3, f);
  }
  std::fclose(f);
  std::printf("%zu vertices, %zu faces\n", m.positions.size(), m.triangles.size());
  return 0;
}
