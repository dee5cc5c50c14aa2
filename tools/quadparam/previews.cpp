// `convert --previews`: a small ray tracer over the library's SurfaceQuery (Embree behind the
// library's private adapter). One primary ray per pixel from a perspective camera framing the input;
// Lambert shading from one directional light plus ambient, output sRGB.
#include "previews.h"

#include "quadparam/domain/quadrangulation.h"
#include "quadparam/mesh/write_mesh.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

using namespace quadparam;

namespace qp_tool {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::array<std::uint8_t, 3> kBackground{236, 236, 236};
constexpr double kAlbedo = 0.75; // grey surfaces

struct Camera {
  Vec3 eye, forward, right, up;
  double tan_half = 0;
};

//! A direction given in the Y-up output frame, in the input frame (the inverse of to_y_up()).
Vec3 from_y_up(const Vec3& v, bool z_up) { return z_up ? Vec3(v.x(), -v.z(), v.y()) : v; }

Camera make_camera(const TriangleMesh& mesh, bool z_up) {
  const auto box = bounding_box(mesh.positions);
  const Vec3 centre = 0.5 * (box[0] + box[1]);
  const double radius = std::max(1e-12, 0.5 * (box[1] - box[0]).norm());
  Camera c;
  const double fov = 35.0 * kPi / 180.0;
  c.tan_half = std::tan(0.5 * fov);
  const Vec3 to_eye = from_y_up(Vec3(0.6, 0.35, 1.0).normalized(), z_up);
  c.eye = centre + to_eye * (1.1 * radius / std::sin(0.5 * fov));
  c.forward = -to_eye;
  const Vec3 world_up = from_y_up(Vec3::UnitY(), z_up);
  c.right = c.forward.cross(world_up).normalized();
  c.up = c.right.cross(c.forward);
  return c;
}

std::vector<RayHit> cast(const SurfaceQuery& query, const Camera& c, int size) {
  std::vector<Ray> rays(static_cast<std::size_t>(size) * size);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      const double x = (2.0 * (i + 0.5) / size - 1.0) * c.tan_half;
      const double y = (1.0 - 2.0 * (j + 0.5) / size) * c.tan_half;
      Ray& r = rays[static_cast<std::size_t>(j) * size + i];
      r.origin = c.eye;
      r.dir = (c.forward + x * c.right + y * c.up).normalized();
    }
  std::vector<RayHit> hits(rays.size());
  query.intersect(rays, hits);
  return hits;
}

Image blank(int size) {
  Image im;
  im.width = im.height = size;
  im.rgba.resize(static_cast<std::size_t>(size) * size * 4);
  for (std::size_t p = 0; p < im.rgba.size(); p += 4) {
    im.rgba[p] = kBackground[0];
    im.rgba[p + 1] = kBackground[1];
    im.rgba[p + 2] = kBackground[2];
    im.rgba[p + 3] = 255;
  }
  return im;
}

std::uint8_t to_srgb8(double linear) {
  const double c = std::clamp(linear, 0.0, 1.0);
  const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
  return static_cast<std::uint8_t>(std::lround(255.0 * s));
}

double srgb_to_linear(std::uint8_t v) {
  const double s = v / 255.0;
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

//! Lambert + ambient for a unit shading normal; on a triangle seen from its back (geometric normal
//! along the ray) the normal is turned round.
double shade(Vec3 n, const Vec3& geometric, const Vec3& ray_dir, const Vec3& light) {
  if (geometric.dot(ray_dir) > 0) n = -n;
  return 0.12 + 0.88 * std::max(0.0, n.dot(light));
}

Vec3 face_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return (b - a).cross(c - a); }

void put(Image& im, std::size_t pixel, const std::array<double, 3>& linear) {
  for (int c = 0; c < 3; ++c) im.rgba[4 * pixel + c] = to_srgb8(linear[c]);
}

//! Bilinear sample of an RGBA8 image at glTF UV (u right, v down, texel centres at half-integers),
//! clamped to the edge; the RGB channels / 255.
Vec3 sample(const Image& im, const Vec2f& uv) {
  const double x = std::clamp(static_cast<double>(uv.x()) * im.width - 0.5, 0.0, im.width - 1.0);
  const double y = std::clamp(static_cast<double>(uv.y()) * im.height - 0.5, 0.0, im.height - 1.0);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double fx = x - x0, fy = y - y0;
  auto texel = [&](int xx, int yy) -> Vec3 {
    const std::uint8_t* p = &im.rgba[(static_cast<std::size_t>(yy) * im.width + xx) * 4];
    return Vec3(p[0], p[1], p[2]) / 255.0;
  };
  return (1 - fy) * ((1 - fx) * texel(x0, y0) + fx * texel(x1, y0)) + fy * ((1 - fx) * texel(x0, y1) + fx * texel(x1, y1));
}

TriangleMesh level_triangles(const LevelMesh& m) {
  TriangleMesh t;
  t.positions.reserve(m.n_vertices());
  for (const Vec3f& p : m.positions) t.positions.push_back(p.cast<double>());
  t.triangles.resize(m.n_triangles());
  for (std::size_t f = 0; f < m.n_triangles(); ++f)
    for (int c = 0; c < 3; ++c) t.triangles[f][c] = static_cast<int>(m.indices[3 * f + c]);
  return t;
}

//! A LOD in grey, shaded with its interpolated normals, or with its normal map on them.
Image render_lod(const LevelMesh& m, const Image* normal_map, const Vec3& light, int size, const std::vector<RayHit>& hits,
                 const std::vector<Vec3>& ray_dirs) {
  Image im = blank(size);
  tbb::parallel_for(0, size, [&](int j) {
    for (int i = 0; i < size; ++i) {
      const std::size_t p = static_cast<std::size_t>(j) * size + i;
      const RayHit& h = hits[p];
      if (h.triangle < 0) continue;
      const std::uint32_t* tri = &m.indices[3 * static_cast<std::size_t>(h.triangle)];
      const double w0 = 1 - h.u - h.v;
      const double w[3] = {w0, h.u, h.v};
      Vec3 n = Vec3::Zero(), t = Vec3::Zero();
      Vec2f uv = Vec2f::Zero();
      for (int c = 0; c < 3; ++c) {
        n += w[c] * m.normals[tri[c]].cast<double>();
        t += w[c] * m.tangents[tri[c]].head<3>().cast<double>();
        uv += static_cast<float>(w[c]) * m.uvs[tri[c]];
      }
      n.normalize();
      if (normal_map != nullptr && !normal_map->empty()) {
        t = (t - n * n.dot(t));
        if (t.squaredNorm() > 1e-20) {
          t.normalize();
          const double sign = m.tangents[tri[0]].w() < 0 ? -1.0 : 1.0;
          const Vec3 b = n.cross(t) * sign;
          const Vec3 tn = sample(*normal_map, uv) * 2.0 - Vec3::Ones();
          const Vec3 mapped = t * tn.x() + b * tn.y() + n * tn.z();
          if (mapped.squaredNorm() > 1e-20) n = mapped.normalized();
        }
      }
      const Vec3 g = face_normal(m.positions[tri[0]].cast<double>(), m.positions[tri[1]].cast<double>(),
                                 m.positions[tri[2]].cast<double>());
      const double s = kAlbedo * shade(n, g, ray_dirs[p], light);
      put(im, p, {s, s, s});
    }
  });
  return im;
}

//! Whether pixel p's id differs from a 4-neighbour's (the outline of the id's area).
bool border(const std::vector<int>& ids, int size, int i, int j) {
  const int id = ids[static_cast<std::size_t>(j) * size + i];
  const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    const int x = i + di[k], y = j + dj[k];
    if (x < 0 || y < 0 || x >= size || y >= size) continue;
    if (ids[static_cast<std::size_t>(y) * size + x] != id) return true;
  }
  return false;
}

//! A colour ramp for shape numbers: 1 (a square) blue, 2 yellow, 3 and above red.
std::array<double, 3> shape_colour(double s) {
  const std::array<std::array<double, 3>, 3> stops{{{0.19, 0.21, 0.58}, {1.0, 1.0, 0.75}, {0.65, 0.0, 0.15}}};
  const double t = std::clamp(s - 1.0, 0.0, 2.0);
  const int k = std::min(1, static_cast<int>(t));
  const double f = t - k;
  std::array<double, 3> out{};
  for (int c = 0; c < 3; ++c) out[c] = srgb_to_linear(static_cast<std::uint8_t>(std::lround(255 * ((1 - f) * stops[k][c] + f * stops[k + 1][c]))));
  return out;
}

//! Half-size copy (2 x 2 box filter, in sRGB values).
Image half(const Image& im) {
  Image h;
  h.width = im.width / 2;
  h.height = im.height / 2;
  h.rgba.resize(static_cast<std::size_t>(h.width) * h.height * 4);
  for (int y = 0; y < h.height; ++y)
    for (int x = 0; x < h.width; ++x)
      for (int c = 0; c < 4; ++c) {
        int sum = 0;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) sum += im.rgba[(static_cast<std::size_t>(2 * y + dy) * im.width + 2 * x + dx) * 4 + c];
        h.rgba[(static_cast<std::size_t>(y) * h.width + x) * 4 + c] = static_cast<std::uint8_t>((sum + 2) / 4);
      }
  return h;
}

} // namespace

std::vector<Preview> render_previews(const PreviewScene& scene) {
  const int size = std::max(16, scene.size);
  const TriangleMesh& mesh = *scene.input;
  const Camera cam = make_camera(mesh, scene.z_up);
  const Vec3 light = from_y_up(Vec3(-1.0, 1.2, 0.5).normalized(), scene.z_up);
  std::vector<Vec3> ray_dirs(static_cast<std::size_t>(size) * size);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      const double x = (2.0 * (i + 0.5) / size - 1.0) * cam.tan_half;
      const double y = (1.0 - 2.0 * (j + 0.5) / size) * cam.tan_half;
      ray_dirs[static_cast<std::size_t>(j) * size + i] = (cam.forward + x * cam.right + y * cam.up).normalized();
    }

  // The input: smooth normals of its geometry; the same hits give the patches and shape numbers.
  const std::vector<RayHit> hits = cast(*scene.input_query, cam, size);
  const std::vector<Vec3> normals = vertex_normals(mesh);
  const Domain& domain = *scene.domain;
  std::vector<double> shape(static_cast<std::size_t>(domain.base.n_faces()), 0.0);
  for (int f = 0; f < domain.base.n_faces(); ++f) {
    const int b = domain.base.face_offsets[f], e = domain.base.face_offsets[f + 1];
    if (e - b != 4) continue;
    const auto& v = domain.base.face_vertices;
    const auto& p = domain.base.positions;
    shape[f] = quad_shape_number(p[v[b]], p[v[b + 1]], p[v[b + 2]], p[v[b + 3]]);
  }
  std::vector<int> region_id(hits.size(), -1), quad_id(hits.size(), -1);
  std::vector<double> lambert(hits.size(), 0.0);
  tbb::parallel_for(std::size_t(0), hits.size(), [&](std::size_t p) {
    const RayHit& h = hits[p];
    if (h.triangle < 0) return;
    const auto& tri = mesh.triangles[static_cast<std::size_t>(h.triangle)];
    const Vec3 n = ((1 - h.u - h.v) * normals[tri[0]] + h.u * normals[tri[1]] + h.v * normals[tri[2]]).normalized();
    const Vec3 g = face_normal(mesh.positions[tri[0]], mesh.positions[tri[1]], mesh.positions[tri[2]]);
    lambert[p] = shade(n, g, ray_dirs[p], light);
    const auto t = static_cast<std::size_t>(h.triangle);
    if (t < domain.triangle_region.size()) region_id[p] = domain.triangle_region[t];
    if (t < domain.triangle_base_face.size()) quad_id[p] = domain.triangle_base_face[t];
  });
  Image input = blank(size), patches = blank(size), shapes = blank(size);
  tbb::parallel_for(0, size, [&](int j) {
    for (int i = 0; i < size; ++i) {
      const std::size_t p = static_cast<std::size_t>(j) * size + i;
      if (hits[p].triangle < 0) continue;
      const double s = lambert[p];
      put(input, p, {kAlbedo * s, kAlbedo * s, kAlbedo * s});
      // patches: the region's colour, its borders dark, the quads' borders darkened
      std::array<double, 3> c{0.5, 0.5, 0.5};
      if (region_id[p] >= 0) {
        const auto rgb = label_color(region_id[p]);
        for (int k = 0; k < 3; ++k) c[k] = srgb_to_linear(rgb[k]);
      }
      const bool region_border = border(region_id, size, i, j);
      const bool quad_border = border(quad_id, size, i, j);
      std::array<double, 3> pc{};
      for (int k = 0; k < 3; ++k) pc[k] = region_border ? 0.01 : c[k] * s * (quad_border ? 0.45 : 1.0);
      put(patches, p, pc);
      // shape numbers: the ramp, the quads' borders dark
      std::array<double, 3> sc = quad_id[p] >= 0 && quad_id[p] < static_cast<int>(shape.size())
                                     ? shape_colour(shape[static_cast<std::size_t>(quad_id[p])])
                                     : std::array<double, 3>{0.5, 0.5, 0.5};
      for (int k = 0; k < 3; ++k) sc[k] = quad_border ? 0.02 : sc[k] * (0.35 + 0.65 * s);
      put(shapes, p, sc);
    }
  });

  std::vector<Preview> out;
  out.push_back({"input.png", std::move(input)});
  {
    const SurfaceQuery coarse_query(level_triangles(*scene.coarsest), SurfaceQuery::Build::fast);
    const std::vector<RayHit> coarse_hits = cast(coarse_query, cam, size);
    out.push_back({"coarsest_normal_map.png",
                   render_lod(*scene.coarsest, scene.coarsest_normal, light, size, coarse_hits, ray_dirs)});
    out.push_back({"coarsest_no_normal_map.png", render_lod(*scene.coarsest, nullptr, light, size, coarse_hits, ray_dirs)});
  }
  {
    const SurfaceQuery fine_query(level_triangles(*scene.finest), SurfaceQuery::Build::fast);
    const std::vector<RayHit> fine_hits = cast(fine_query, cam, size);
    out.push_back({"finest_normal_map.png", render_lod(*scene.finest, scene.finest_normal, light, size, fine_hits, ray_dirs)});
  }
  out.push_back({"patches.png", std::move(patches)});
  out.push_back({"shape_numbers.png", std::move(shapes)});

  // Contact sheet: input, coarsest with map, finest with map / patches, shape numbers, coarsest without map.
  const int order[6] = {0, 1, 3, 4, 5, 2};
  const int tile = size / 2, gap = 4;
  Image sheet;
  sheet.width = 3 * tile + 4 * gap;
  sheet.height = 2 * tile + 3 * gap;
  sheet.rgba.assign(static_cast<std::size_t>(sheet.width) * sheet.height * 4, 255);
  for (int k = 0; k < 6; ++k) {
    const Image h = half(out[static_cast<std::size_t>(order[k])].image);
    const int x0 = gap + (k % 3) * (tile + gap), y0 = gap + (k / 3) * (tile + gap);
    for (int y = 0; y < h.height; ++y)
      std::copy_n(&h.rgba[static_cast<std::size_t>(y) * h.width * 4], static_cast<std::size_t>(h.width) * 4,
                  &sheet.rgba[(static_cast<std::size_t>(y0 + y) * sheet.width + x0) * 4]);
  }
  out.push_back({"contact_sheet.png", std::move(sheet)});
  return out;
}

} // namespace qp_tool
