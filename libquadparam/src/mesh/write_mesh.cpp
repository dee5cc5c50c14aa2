// OBJ / PLY writers for the domain and hierarchy outputs. Deterministic formatting (%.9g, through std::to_chars).
#include "quadparam/mesh/write_mesh.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace quadparam {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File open_for_write(const std::string& path) {
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  return f;
}

void close_checked(File& f, const std::string& path) {
  std::FILE* raw = f.release();
  if (std::ferror(raw) || std::fclose(raw) != 0)
    throw std::runtime_error(path + ": write failed: " + std::strerror(errno));
}

} // namespace

void write_obj(const std::string& path, const PolyMesh& mesh, const std::string& header_comment, const Vec3& offset) {
  File f = open_for_write(path);
  // Formatted with std::to_chars (general, 9 significant digits: the same bytes as printf's %.9g,
  // several times faster), one buffer flushed per MiB.
  std::string out;
  out.reserve(1 << 20);
  auto flush = [&](bool force) {
    if (force || out.size() >= (1u << 20) - 256) {
      std::fwrite(out.data(), 1, out.size(), f.get());
      out.clear();
    }
  };
  char num[64];
  const bool shifted = offset != Vec3::Zero();
  auto put_double = [&](double x) {
    // shifted: the shortest representation that reads back as the same double (up to 17 digits)
    const auto r = shifted ? std::to_chars(num, num + sizeof num, x)
                           : std::to_chars(num, num + sizeof num, x, std::chars_format::general, 9);
    out.append(num, r.ptr);
  };
  auto put_int = [&](int x) {
    const auto r = std::to_chars(num, num + sizeof num, x);
    out.append(num, r.ptr);
  };
  if (!header_comment.empty()) out += "# " + header_comment + "\n";
  for (const Vec3& q : mesh.positions) {
    const Vec3 p = shifted ? Vec3(q + offset) : q;
    out += "v ";
    put_double(p.x());
    out += ' ';
    put_double(p.y());
    out += ' ';
    put_double(p.z());
    out += '\n';
    flush(false);
  }
  for (int fi = 0; fi < mesh.n_faces(); ++fi) {
    out += 'f';
    for (int v : mesh.face(fi)) {
      out += ' ';
      put_int(v + 1);
    }
    out += '\n';
    flush(false);
  }
  flush(true);
  close_checked(f, path);
}

void write_ply_face_colors(const std::string& path, const TriangleMesh& mesh,
                           const std::vector<std::array<std::uint8_t, 3>>& face_colors, const Vec3& offset) {
  if (face_colors.size() != mesh.triangles.size())
    throw std::invalid_argument("write_ply_face_colors: one colour per triangle required");
  File f = open_for_write(path);
  const bool shifted = offset != Vec3::Zero();
  const char* type = shifted ? "double" : "float";
  std::fprintf(f.get(),
               "ply\nformat binary_little_endian 1.0\ncomment quadparam regions\nelement vertex %zu\n"
               "property %s x\nproperty %s y\nproperty %s z\nelement face %zu\n"
               "property list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\n"
               "property uchar blue\nend_header\n",
               mesh.positions.size(), type, type, type, mesh.triangles.size());
  std::vector<unsigned char> out;
  out.reserve(mesh.positions.size() * 12 + mesh.triangles.size() * 16);
  auto put = [&](const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    out.insert(out.end(), b, b + n); // little-endian host (x86_64 / aarch64)
  };
  for (const Vec3& p : mesh.positions) {
    if (shifted) {
      const double xyz[3] = {p.x() + offset.x(), p.y() + offset.y(), p.z() + offset.z()};
      put(xyz, sizeof xyz);
    } else {
      const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
      put(xyz, sizeof xyz);
    }
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const unsigned char n = 3;
    put(&n, 1);
    const std::int32_t idx[3] = {mesh.triangles[t][0], mesh.triangles[t][1], mesh.triangles[t][2]};
    put(idx, sizeof idx);
    put(face_colors[t].data(), 3);
  }
  std::fwrite(out.data(), 1, out.size(), f.get());
  close_checked(f, path);
}

std::array<std::uint8_t, 3> label_color(int i) {
  // HSV with golden-angle hue steps, alternating saturation/value bands.
  const double h = std::fmod(i * 137.50776405, 360.0) / 60.0;
  const double s = (i % 3 == 0) ? 0.65 : 0.85;
  const double v = (i % 2 == 0) ? 0.95 : 0.75;
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
  case 0: r = c; g = x; break;
  case 1: r = x; g = c; break;
  case 2: g = c; b = x; break;
  case 3: g = x; b = c; break;
  case 4: r = x; b = c; break;
  default: r = c; b = x; break;
  }
  auto q = [&](double u) { return static_cast<std::uint8_t>(std::lround(255.0 * (u + m))); };
  return {q(r), q(g), q(b)};
}

} // namespace quadparam
