// Texture baking, seed §6 "Texture mapping": orthographic per-patch colour and normal textures by
// ray casting into the input mesh (Embree through SurfaceQuery), "we expand the area covered by each
// map" (gutter dilation), tangent-space normals against each output level's own TBN.
#include "quadparam/export/bake.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace quadparam {

namespace {

// The smallest tangent-space z a normal map stores (about 87 degrees from the surface normal; an
// 8-bit z of 128 or more, so no texel decodes to a normal below the tangent plane).
constexpr float kMinTangentZ = 0.05f;

// A component in [-1, 1] stored as (v * 0.5 + 0.5) in T = std::uint8_t or std::uint16_t.
template <class T> T unit_to(float v) {
  constexpr float full = std::numeric_limits<T>::max();
  const float c = std::clamp(v * 0.5f + 0.5f, 0.0f, 1.0f) * full + 0.5f;
  return static_cast<T>(std::min(full, c));
}

std::uint8_t to_byte(double v) {
  const double c = std::clamp(v, 0.0, 1.0) * 255.0 + 0.5;
  return static_cast<std::uint8_t>(std::min(255.0, c));
}

Image blank_image(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  Image im;
  im.width = w;
  im.height = h;
  im.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  for (std::size_t i = 0; i < im.rgba.size(); i += 4) {
    im.rgba[i] = r;
    im.rgba[i + 1] = g;
    im.rgba[i + 2] = b;
    im.rgba[i + 3] = 255;
  }
  return im;
}

// Bilinear lookup, sRGB values 0..1, u wrapped, neighbours clamped (glTF (0,0) = top-left).
Vec3 sample_texture(const Image& img, double u, double v) {
  u -= std::floor(u);
  v -= std::floor(v);
  const double x = u * img.width - 0.5, y = v * img.height - 0.5;
  const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, img.width - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, img.height - 1);
  const int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
  const double fx = std::clamp(x - x0, 0.0, 1.0), fy = std::clamp(y - y0, 0.0, 1.0);
  auto px = [&](int xx, int yy) {
    const std::uint8_t* p = &img.rgba[(static_cast<std::size_t>(yy) * img.width + xx) * 4];
    return Vec3(p[0], p[1], p[2]);
  };
  const Vec3 c = px(x0, y0) * (1 - fx) * (1 - fy) + px(x1, y0) * fx * (1 - fy) + px(x0, y1) * (1 - fx) * fy +
                 px(x1, y1) * fx * fy;
  return c / 255.0;
}

// Per zone texel: the level triangle under (or nearest to) it and whether its centre is inside.
struct TexelTri {
  std::vector<int> tri;       // -1: none
  std::vector<char> inside;   // centre inside a triangle of the chart
  std::vector<Vec3> bary;     // barycentrics of the texel centre in tri, clamped to the triangle
};

// Per-chart working buffers, reused across charts (a pool, not thread-local storage: a thread
// waiting in a nested parallel loop may start another chart). Every use resets what it reads.
struct ChartScratch {
  TexelTri ft, tt;                        // finest level's and the current level's texel triangles
  std::vector<TexelTri> level_tt;         // every coarser level's texel triangles
  std::vector<std::vector<char>> level_need; // and their ray masks
  std::vector<char> fneed, kneed, queued;  // ray masks; rasterize's ring-dilation marks
  std::vector<std::size_t> frontier, next;
  std::vector<int> chosen, ray_texel, kt, tex_hits, nrm_hits, fray;
  std::vector<Ray> rays, kr, batch;
  std::vector<RayHit> hits, kh, bh;
  std::vector<Vec3> tex_color, tex_normal, nrm_sum;
  std::vector<double> at, best;
  std::vector<std::size_t> active, again;
};

class ScratchPool {
public:
  std::unique_ptr<ChartScratch> acquire() {
    std::lock_guard<std::mutex> g(lock_);
    if (free_.empty()) return std::make_unique<ChartScratch>();
    auto s = std::move(free_.back());
    free_.pop_back();
    return s;
  }
  void release(std::unique_ptr<ChartScratch> s) {
    std::lock_guard<std::mutex> g(lock_);
    free_.push_back(std::move(s));
  }

private:
  std::mutex lock_;
  std::vector<std::unique_ptr<ChartScratch>> free_;
};

// Nearest valid texel of every texel of the rectangle [x0, x0 + w) x [y0, y0 + h) of a W-wide image,
// among the valid texels of the rectangle (exact Euclidean distance): a column pass, then the lower
// envelope of parabolas along each row (Felzenszwalb and Huttenlocher's distance transform),
// tracking the site. Sites are image texel indices, -1 where the rectangle has no valid texel.
std::vector<std::int64_t> nearest_valid(std::span<const std::uint8_t> valid, int W, int x0, int y0, int w, int h) {
  constexpr std::int64_t kInf = std::int64_t(1) << 40;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<std::int64_t> col_dist(n), col_row(n, -1); // rectangle-local, row-major
  auto is_valid = [&](int x, int y) { return valid[static_cast<std::size_t>(y0 + y) * W + (x0 + x)] == 1; };
  tbb::parallel_for(0, w, [&](int x) {
    std::int64_t last = -1;
    for (int y = 0; y < h; ++y) {
      if (is_valid(x, y)) last = y;
      col_row[static_cast<std::size_t>(y) * w + x] = last;
    }
    last = -1;
    for (int y = h - 1; y >= 0; --y) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      if (is_valid(x, y)) last = y;
      if (last >= 0 && (col_row[i] < 0 || last - y < y - col_row[i])) col_row[i] = last;
      col_dist[i] = col_row[i] < 0 ? kInf : (col_row[i] - y) * (col_row[i] - y);
    }
  });
  std::vector<std::int64_t> site(n, -1);
  tbb::parallel_for(0, h, [&](int y) {
    const std::int64_t* f = &col_dist[static_cast<std::size_t>(y) * w];
    std::vector<int> v(w);
    std::vector<double> z(w + 1);
    int k = -1;
    for (int q = 0; q < w; ++q) {
      if (f[q] >= kInf) continue;
      if (k < 0) {
        v[0] = q;
        z[0] = -1e300;
        z[1] = 1e300;
        k = 0;
        continue;
      }
      double sx;
      for (;;) {
        const int p = v[k];
        sx = ((static_cast<double>(f[q]) + double(q) * q) - (static_cast<double>(f[p]) + double(p) * p)) / (2.0 * (q - p));
        if (sx <= z[k] && k > 0) --k;
        else break;
      }
      ++k;
      v[k] = q;
      z[k] = sx;
      z[k + 1] = 1e300;
    }
    if (k < 0) return;
    int j = 0;
    for (int x = 0; x < w; ++x) {
      while (z[j + 1] < x) ++j;
      const int q = v[j];
      site[static_cast<std::size_t>(y) * w + x] =
          (y0 + col_row[static_cast<std::size_t>(y) * w + q]) * static_cast<std::int64_t>(W) + (x0 + q);
    }
  });
  return site;
}

// Mip levels over which fill_blocks() makes the gutter's block means the chart's (0: nearest texel only).
constexpr int kBlockFill = 0;

// Fills every invalid texel of the rectangle with its nearest valid texel of the rectangle
// (nearest_valid()); they become valid. Returns the number of texels filled.
template <class Img>
long long fill_nearest(Img& image, std::span<std::uint8_t> valid, int x0, int y0, int w, int h) {
  const int W = image.width;
  const std::vector<std::int64_t> site = nearest_valid(valid, W, x0, y0, w, h);
  std::atomic<long long> filled{0};
  tbb::parallel_for(0, h, [&](int y) {
    long long count = 0;
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y0 + y) * W + (x0 + x);
      const std::int64_t from = site[static_cast<std::size_t>(y) * w + x];
      if (valid[i] == 1 || from < 0) continue;
      for (int c = 0; c < 4; ++c) image.rgba[4 * i + c] = image.rgba[4 * static_cast<std::size_t>(from) + c];
      ++count;
    }
    filled += count;
  });
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (site[static_cast<std::size_t>(y) * w + x] >= 0) valid[static_cast<std::size_t>(y0 + y) * W + (x0 + x)] = 1;
  return filled.load();
}
// Mip-consistent gutter: every invalid texel of the rectangle whose 2^m x 2^m block (m = 1 ..
// levels, blocks on the atlas grid) holds valid texels takes their mean, at the smallest such m, so
// that the block's mean (its texel at mip level m) is about the chart's own mean there rather than
// its border texels' copied outwards. The texels filled become valid; the others are left to
// fill_nearest(). Returns the number of texels filled.
template <class Img>
long long fill_blocks(Img& image, std::span<std::uint8_t> valid, int x0, int y0, int w, int h, int levels) {
  const int W = image.width;
  std::vector<std::uint8_t> done(static_cast<std::size_t>(w) * h, 0);
  long long filled = 0;
  for (int m = 1; m <= levels; ++m) {
    const int s = 1 << m;
    for (int by = (y0 / s) * s; by < y0 + h; by += s)
      for (int bx = (x0 / s) * s; bx < x0 + w; bx += s) {
        const int ya = std::max(by, y0), yb = std::min(by + s, y0 + h), xa = std::max(bx, x0), xb = std::min(bx + s, x0 + w);
        double sum[4] = {0, 0, 0, 0};
        int n = 0;
        bool need = false;
        for (int y = ya; y < yb; ++y)
          for (int x = xa; x < xb; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * W + x;
            if (valid[i] == 1) {
              for (int c = 0; c < 4; ++c) sum[c] += image.rgba[4 * i + c];
              ++n;
            } else if (!done[static_cast<std::size_t>(y - y0) * w + (x - x0)]) {
              need = true;
            }
          }
        if (n == 0 || !need) continue;
        for (int y = ya; y < yb; ++y)
          for (int x = xa; x < xb; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * W + x;
            std::uint8_t& d = done[static_cast<std::size_t>(y - y0) * w + (x - x0)];
            if (valid[i] == 1 || d) continue;
            for (int c = 0; c < 4; ++c)
              image.rgba[4 * i + c] = static_cast<std::remove_reference_t<decltype(image.rgba[0])>>(std::lround(sum[c] / n));
            d = 1;
            ++filled;
          }
      }
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (done[static_cast<std::size_t>(y) * w + x]) valid[static_cast<std::size_t>(y0 + y) * W + (x0 + x)] = 1;
  return filled;
}

template <class Img> long long fill_nearest(Img& image, std::span<std::uint8_t> valid) {
  return fill_nearest(image, valid, 0, 0, image.width, image.height);
}

class Baker {
public:
  Baker(const TriangleMesh& input, const SurfaceQuery& surface, const AtlasLayout& layout, const BakeOptions& options,
        const MeshTopology* topology)
      : in_(input), sq_(surface), lay_(layout), opt_(options), topology_(topology) {}

  BakeResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    validate();
    W_ = lay_.width;
    H_ = lay_.height;
    L_ = static_cast<int>(lay_.levels.size());
    diag_ = bounding_box_diagonal(in_.positions);
    texel_world_ = lay_.stats.texel_density > 0 ? 1.0 / lay_.stats.texel_density : 0.0;
    // The input's own normals where it has them and BakeOptions::use_input_normals asks for them
    // (the normal baked is "the input's interpolated normal at the hit"), the geometric vertex
    // normals elsewhere.
    vnormals_ = vertex_normals(in_);
    if (opt_.use_input_normals && in_.has_normals() && in_.normals.size() == in_.positions.size())
      for (std::size_t v = 0; v < in_.normals.size(); ++v) {
        const Vec3 n = in_.normals[v].cast<double>();
        const double len = n.norm();
        if (len > 0 && std::isfinite(len)) vnormals_[v] = n / len;
      }
    // Unit face normals of the input, for the front-face test of every hit (only their sign against
    // the ray matters), and of every level triangle, for the rays of the tangent-space maps.
    in_face_normal_ = face_normals(in_);
    // The input's adjacency for crossing()'s walk: the caller's, or built here when the coarser
    // levels' own rays are baked with crossings.
    const bool crossings = opt_.normal_maps && opt_.normal_rays != NormalRays::view && opt_.reuse_view_hits && L_ > 1;
    if (crossings && !topology_) {
      own_topology_ = build_topology(in_);
      topology_ = &own_topology_;
    }
    res_.stats.has_color_source = in_.has_colors() || (in_.has_uvs() && !in_.textures.empty()) || !in_.texture_fallback_color.empty();
    // Chart -> triangles, per level.
    chart_first_.resize(L_);
    chart_tris_.resize(L_);
    level_face_normal_.resize(L_);
    for (int k = 0; k < L_; ++k) {
      const LevelMesh& m = lay_.levels[k];
      level_face_normal_[k].resize(m.n_triangles());
      tbb::parallel_for(std::size_t{0}, m.n_triangles(), [&](std::size_t t) {
        const std::uint32_t* id = &m.indices[3 * t];
        const Vec3 n = (m.positions[id[1]] - m.positions[id[0]]).cross(m.positions[id[2]] - m.positions[id[0]]).cast<double>();
        level_face_normal_[k][t] = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero();
      });
    }
    const int nc = static_cast<int>(lay_.charts.size());
    for (int k = 0; k < L_; ++k) {
      const LevelMesh& m = lay_.levels[k];
      auto& first = chart_first_[k];
      first.assign(static_cast<std::size_t>(nc) + 1, 0);
      for (int c : m.triangle_chart) ++first[c + 1];
      for (int c = 0; c < nc; ++c) first[c + 1] += first[c];
      std::vector<int> fill(first.begin(), first.end() - 1);
      chart_tris_[k].resize(m.triangle_chart.size());
      for (std::size_t t = 0; t < m.triangle_chart.size(); ++t) chart_tris_[k][fill[m.triangle_chart[t]]++] = static_cast<int>(t);
    }
    // The maps and their valid masks, allocated and cleared in parallel (one task per map).
    const Vec3f dc = opt_.default_color;
    const std::size_t n_texels = static_cast<std::size_t>(W_) * H_;
    const int n_normal = opt_.normal_maps ? L_ : 0;
    const int n_normal16 = opt_.normal_bits == 16 ? n_normal : 0;
    res_.normal_per_level.resize(n_normal);
    normal_valid_.resize(n_normal);
    res_.normal16_per_level.resize(n_normal16);
    normal16_valid_.resize(n_normal16);
    tbb::parallel_for(-2, n_normal + n_normal16, [&](int k) {
      if (k == -2) {
        res_.color = blank_image(W_, H_, to_byte(dc.x()), to_byte(dc.y()), to_byte(dc.z()));
        color_valid_.assign(n_texels, 0);
      } else if (k == -1) {
        if (!opt_.object_space_normals) return;
        res_.object_normal = blank_image(W_, H_, 128, 128, 255);
        object_valid_.assign(n_texels, 0);
      } else if (k < n_normal) {
        res_.normal_per_level[k] = blank_image(W_, H_, 128, 128, 255);
        normal_valid_[k].assign(n_texels, 0);
      } else {
        Image16& im = res_.normal16_per_level[k - n_normal];
        im.width = W_;
        im.height = H_;
        im.rgba.resize(4 * n_texels);
        const std::array<std::uint16_t, 4> flat{unit_to<std::uint16_t>(0), unit_to<std::uint16_t>(0), unit_to<std::uint16_t>(1), 65535};
        for (std::size_t i = 0; i < n_texels; ++i) std::memcpy(&im.rgba[4 * i], flat.data(), sizeof flat);
        normal16_valid_[k - n_normal].assign(n_texels, 0);
      }
    });
    missed_normal_ = std::vector<std::atomic<long long>>(static_cast<std::size_t>(L_));
    tbb::parallel_for(0, nc, [&](int c) { bake_chart(c); }, tbb::simple_partitioner());
    res_.stats.rays = rays_.load();
    res_.stats.reused_hits = reused_.load();
    res_.stats.covered_texels = covered_.load();
    res_.stats.missed_texels = missed_.load();
    res_.stats.missed_normal_texels.resize(L_);
    for (int k = 0; k < L_; ++k) res_.stats.missed_normal_texels[k] = missed_normal_[k].load();
    res_.stats.dilated_texels = dilated_.load();
    if (opt_.fill_background) fill_background();
    res_.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (res_.stats.missed_texels > 0)
      log_message(opt_.log, LogLevel::info, "bake: " + std::to_string(res_.stats.missed_texels) +
                                                " covered texels missed the input and were filled from neighbours");
    return std::move(res_);
  }

private:
  void validate() const {
    if (lay_.levels.empty()) throw std::invalid_argument("bake_textures: the layout has no levels");
    if (lay_.width <= 0 || lay_.height <= 0) throw std::invalid_argument("bake_textures: the layout has no size");
    if (opt_.supersample != 1 && opt_.supersample != 2) throw std::invalid_argument("bake_textures: supersample must be 1 or 2");
    if (opt_.normal_bits != 8 && opt_.normal_bits != 16) throw std::invalid_argument("bake_textures: normal_bits must be 8 or 16");
    if (!std::isfinite(opt_.ray_bound) || opt_.ray_bound < 0) throw std::invalid_argument("bake_textures: ray_bound must be >= 0");
    for (const LevelMesh& m : lay_.levels) {
      if (m.triangle_chart.size() != m.n_triangles() || m.uvs.size() != m.positions.size() ||
          m.normals.size() != m.positions.size() || m.tangents.size() != m.positions.size())
        throw std::invalid_argument("bake_textures: inconsistent level mesh");
      for (int c : m.triangle_chart)
        if (c < 0 || c >= static_cast<int>(lay_.charts.size())) throw std::invalid_argument("bake_textures: chart index out of range");
      for (std::uint32_t i : m.indices)
        if (i >= m.positions.size()) throw std::invalid_argument("bake_textures: vertex index out of range");
    }
    if (in_.has_colors() && in_.colors.size() != in_.positions.size())
      throw std::invalid_argument("bake_textures: input colours must be one per vertex");
    if (topology_ && topology_->opposite.size() != 3 * in_.triangles.size())
      throw std::invalid_argument("bake_textures: the topology is not the input's");
  }

  // Rasterizes chart c's level-k triangles into the zone, then gives every zone texel the nearest
  // triangle (ring dilation of triangle ids).
  void rasterize(int c, int k, int zx, int zy, int zw, int zh, TexelTri& tt, ChartScratch& s) const {
    const LevelMesh& m = lay_.levels[k];
    tt.tri.assign(static_cast<std::size_t>(zw) * zh, -1);
    tt.inside.assign(tt.tri.size(), 0);
    tt.bary.assign(tt.tri.size(), Vec3::Zero());
    for (int i = chart_first_[k][c]; i < chart_first_[k][c + 1]; ++i) {
      const int t = chart_tris_[k][i];
      Vec2 p[3];
      for (int j = 0; j < 3; ++j) p[j] = texel_pos(m, m.indices[3 * t + j]);
      const double d = cross2(p[1] - p[0], p[2] - p[0]);
      if (std::abs(d) < 1e-14) continue;
      const double inv_d = 1 / d;
      const int x0 = std::max(zx, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}) - 0.5)));
      const int x1 = std::min(zx + zw - 1, static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}) - 0.5)));
      const int y0 = std::max(zy, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}) - 0.5)));
      const int y1 = std::min(zy + zh - 1, static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}) - 0.5)));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const std::size_t li = static_cast<std::size_t>(y - zy) * zw + (x - zx);
          if (tt.tri[li] >= 0) continue;
          const Vec2 q(x + 0.5, y + 0.5);
          const double w1 = cross2(q - p[0], p[2] - p[0]) * inv_d;
          const double w2 = cross2(p[1] - p[0], q - p[0]) * inv_d;
          const double w0 = 1 - w1 - w2;
          const double eps = -1e-9;
          if (w0 >= eps && w1 >= eps && w2 >= eps) {
            tt.tri[li] = t;
            tt.inside[li] = 1;
            tt.bary[li] = Vec3(std::max(w0, 0.0), std::max(w1, 0.0), std::max(w2, 0.0));
          }
        }
    }
    // Ring dilation of the ids over the zone.
    std::vector<std::size_t>& frontier = s.frontier;
    std::vector<std::size_t>& next = s.next;
    std::vector<char>& queued = s.queued;
    frontier.clear();
    queued.assign(tt.tri.size(), 0);
    auto push_neighbours = [&](std::size_t li, std::vector<std::size_t>& out) {
      const int x = static_cast<int>(li % zw), y = static_cast<int>(li / zw);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= zw || ny >= zh) continue;
          const std::size_t ni = static_cast<std::size_t>(ny) * zw + nx;
          if (tt.tri[ni] < 0 && !queued[ni]) {
            queued[ni] = 1;
            out.push_back(ni);
          }
        }
    };
    // Seeds: the texels without a triangle next to one with a triangle (the same set as queueing
    // every covered texel's neighbours, found from the few uncovered texels).
    for (int y = 0; y < zh; ++y)
      for (int x = 0; x < zw; ++x) {
        const std::size_t li = static_cast<std::size_t>(y) * zw + x;
        if (tt.tri[li] >= 0) continue;
        bool near = false;
        for (int dy = -1; dy <= 1 && !near; ++dy)
          for (int dx = -1; dx <= 1 && !near; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= zw || ny >= zh) continue;
            near = tt.tri[static_cast<std::size_t>(ny) * zw + nx] >= 0;
          }
        if (near) {
          queued[li] = 1;
          frontier.push_back(li);
        }
      }
    while (!frontier.empty()) {
      std::vector<int>& chosen = s.chosen;
      chosen.assign(frontier.size(), -1);
      for (std::size_t f = 0; f < frontier.size(); ++f) {
        const std::size_t li = frontier[f];
        const int x = static_cast<int>(li % zw), y = static_cast<int>(li / zw);
        // Prefer 4-neighbours, then diagonals; smallest id among equals for determinism.
        int best = -1, best_rank = 9;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= zw || ny >= zh) continue;
            const int id = tt.tri[static_cast<std::size_t>(ny) * zw + nx];
            if (id < 0) continue;
            const int rank = (dx != 0 && dy != 0) ? 1 : 0;
            if (rank < best_rank || (rank == best_rank && id < best)) { best = id; best_rank = rank; }
          }
        chosen[f] = best;
      }
      next.clear();
      for (std::size_t f = 0; f < frontier.size(); ++f) tt.tri[frontier[f]] = chosen[f];
      for (std::size_t f = 0; f < frontier.size(); ++f) push_neighbours(frontier[f], next);
      frontier.swap(next);
    }
    // Texels outside every triangle: the closest point of their nearest triangle.
    for (std::size_t li = 0; li < tt.tri.size(); ++li) {
      if (tt.tri[li] < 0 || tt.inside[li]) continue;
      const Vec2 q(zx + static_cast<double>(li % zw) + 0.5, zy + static_cast<double>(li / zw) + 0.5);
      Vec3 raw;
      barycentrics(m, tt.tri[li], q, raw, tt.bary[li]);
    }
  }

  // Calls f(li, lx, ly) for every texel of a zw x zh zone, row by row (li = ly * zw + lx).
  template <class F> static void for_each_texel(int zw, int zh, F&& f) {
    for (int ly = 0; ly < zh; ++ly)
      for (int lx = 0; lx < zw; ++lx) f(static_cast<std::size_t>(ly) * zw + lx, lx, ly);
  }

  // Texels that need rays: centre inside a triangle, or an 8-neighbour of one (bilinear support):
  // the inside mask dilated by one texel, along rows then along columns.
  static void ray_mask(const TexelTri& tt, int zw, int zh, std::vector<char>& need, std::vector<char>& rows) {
    rows.assign(tt.inside.size(), 0);
    for (int y = 0; y < zh; ++y) {
      const char* in = &tt.inside[static_cast<std::size_t>(y) * zw];
      char* out = &rows[static_cast<std::size_t>(y) * zw];
      for (int x = 0; x < zw; ++x)
        out[x] = in[x] | (x > 0 ? in[x - 1] : 0) | (x + 1 < zw ? in[x + 1] : 0);
    }
    need.resize(tt.inside.size());
    for (int y = 0; y < zh; ++y) {
      const std::size_t r = static_cast<std::size_t>(y) * zw;
      for (int x = 0; x < zw; ++x)
        need[r + x] = rows[r + x] | (y > 0 ? rows[r - zw + x] : 0) | (y + 1 < zh ? rows[r + zw + x] : 0);
    }
  }

  // The texels a level's rays are cast for: those inside its triangles, and with
  // BakeOptions::bilinear_ring their 8-neighbours too.
  void need_mask(const TexelTri& tt, int zw, int zh, std::vector<char>& need, std::vector<char>& rows) const {
    if (opt_.bilinear_ring) {
      ray_mask(tt, zw, zh, need, rows);
      return;
    }
    need.assign(tt.inside.begin(), tt.inside.end());
  }

  Vec2 texel_pos(const LevelMesh& m, std::uint32_t v) const {
    return Vec2(static_cast<double>(m.uvs[v].x()) * W_, static_cast<double>(m.uvs[v].y()) * H_);
  }

  // Barycentrics of texel point q in triangle t of level mesh m (unclamped) and clamped to the triangle.
  void barycentrics(const LevelMesh& m, int t, const Vec2& q, Vec3& raw, Vec3& clamped) const {
    const Vec2 p0 = texel_pos(m, m.indices[3 * t]), p1 = texel_pos(m, m.indices[3 * t + 1]), p2 = texel_pos(m, m.indices[3 * t + 2]);
    const double d = cross2(p1 - p0, p2 - p0);
    const double w1 = cross2(q - p0, p2 - p0) / d, w2 = cross2(p1 - p0, q - p0) / d;
    raw = Vec3(1 - w1 - w2, w1, w2);
    if (raw.minCoeff() >= 0) {
      clamped = raw;
      return;
    }
    // Closest point of the triangle in texel space.
    auto seg = [](const Vec2& a, const Vec2& b, const Vec2& p) {
      const Vec2 ab = b - a;
      const double l = ab.squaredNorm();
      return l > 0 ? std::clamp((p - a).dot(ab) / l, 0.0, 1.0) : 0.0;
    };
    const double s01 = seg(p0, p1, q), s12 = seg(p1, p2, q), s20 = seg(p2, p0, q);
    const Vec2 c01 = p0 + s01 * (p1 - p0), c12 = p1 + s12 * (p2 - p1), c20 = p2 + s20 * (p0 - p2);
    const double d01 = (q - c01).squaredNorm(), d12 = (q - c12).squaredNorm(), d20 = (q - c20).squaredNorm();
    if (d01 <= d12 && d01 <= d20) clamped = Vec3(1 - s01, s01, 0);
    else if (d12 <= d20) clamped = Vec3(0, 1 - s12, s12);
    else clamped = Vec3(s20, 0, 1 - s20);
  }

  template <class V> static Eigen::Vector3d interp3(const std::vector<V>& a, const std::uint32_t* id, const Vec3& b) {
    return b[0] * a[id[0]].template head<3>().template cast<double>() + b[1] * a[id[1]].template head<3>().template cast<double>() +
           b[2] * a[id[2]].template head<3>().template cast<double>();
  }

  double bound_for(int c, int k) const {
    if (opt_.ray_bound > 0) return opt_.ray_bound;
    const LevelMesh& m = lay_.levels[k];
    double longest = 0;
    for (int i = chart_first_[k][c]; i < chart_first_[k][c + 1]; ++i) {
      const std::uint32_t* id = &m.indices[3 * chart_tris_[k][i]];
      for (int j = 0; j < 3; ++j)
        longest = std::max(longest, static_cast<double>((m.positions[id[j]] - m.positions[id[(j + 1) % 3]]).norm()));
    }
    return std::max(0.75 * longest, 1e-3 * diag_);
  }

  // Each ray starts ON a level surface (origin) and points into it (dir = minus the surface's
  // outward direction, tfar = the bound). It keeps the hit nearest to the origin, either way, on a
  // part of the input oriented like the level (input face normal against dir): the input sheet the
  // level approximates there, not a part lying over it (e.g. a separate piece resting on the
  // surface) nor the far side of a thin part. One ray runs from the bound outside down to the bound
  // inside; hits of the other orientation are stepped over; an accepted hit farther outside than a
  // texel and a tenth of the bound is kept as a candidate and the ray goes on past it, below the
  // origin only as far as the best candidate is above it; at most six steps per ray.
  // rs: the rays as built (origin on the level, tfar = the bound); rewritten in place into the
  // one ray from the bound outside to the bound inside, the first cast going straight into hits.
  void cast_nearest(std::vector<Ray>& rs, std::vector<RayHit>& hits, ChartScratch& s) {
    const std::size_t n = rs.size();
    std::vector<double>& at = s.at; // t of the origin along the physical ray (= the bound)
    at.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      at[i] = rs[i].tfar;
      rs[i].origin = rs[i].origin - at[i] * rs[i].dir;
      rs[i].tnear = 0;
      rs[i].tfar = 2 * at[i];
    }
    hits.assign(n, RayHit{});
    std::vector<double>& best = s.best; // |t - at| of hits[i]
    best.assign(n, std::numeric_limits<double>::infinity());
    std::vector<std::size_t>& active = s.active;
    std::vector<std::size_t>& again = s.again;
    std::vector<Ray>& batch = s.batch;
    std::vector<RayHit>& bh = s.bh;
    active.clear();
    // One step: the hit h of ray i; returns whether the ray goes on past it.
    auto step_hit = [&](std::size_t i, const RayHit& h) {
      if (!h.hit()) return false;
      const bool ok = in_face_normal_[h.triangle].dot(rs[i].dir) < 0;
      if (ok) {
        const double d = std::abs(h.t - at[i]);
        if (d < best[i]) {
          best[i] = d;
          hits[i] = h;
        }
        // Done when the hit is near the origin or beyond it (nothing nearer can follow).
        if (h.t >= at[i] - std::max(texel_world_, 0.1 * at[i])) return false;
      }
      Ray& r = rs[i];
      r.tnear = h.t + 1e-6 * (r.tfar - r.tnear);
      r.tfar = std::min(r.tfar, at[i] + best[i]); // below the origin: no farther than the best
      return r.tnear < r.tfar;
    };
    // Step 0: every ray, cast into bh and then kept in hits only where accepted.
    bh.resize(n);
    sq_.intersect(rs, bh);
    rays_ += static_cast<long long>(n);
    for (std::size_t i = 0; i < n; ++i)
      if (step_hit(i, bh[i])) active.push_back(i);
    for (int step = 1; step < 6 && !active.empty(); ++step) {
      batch.resize(active.size());
      for (std::size_t k = 0; k < active.size(); ++k) batch[k] = rs[active[k]];
      bh.assign(active.size(), RayHit{});
      sq_.intersect(batch, bh);
      rays_ += static_cast<long long>(batch.size());
      again.clear();
      for (std::size_t k = 0; k < active.size(); ++k)
        if (step_hit(active[k], bh[k])) again.push_back(active[k]);
      active.swap(again);
    }
  }

  // The crossing of the line origin + t dir with input triangle tri when it lies inside the
  // triangle (Moller-Trumbore in double precision) and the triangle faces against dir (the front-face
  // test of cast_nearest); no hit otherwise. The hit's t may be negative (behind origin).
  // When the line crosses the plane of tri outside tri, the walk goes on to the neighbour across
  // the edge the crossing lies beyond (at most three steps): the crossing on a surface a texel
  // or two from where the view ray hit it.
  RayHit crossing(int tri, const Vec3& origin, const Vec3& dir) const {
    RayHit h;
    for (int step = 0; step < 4 && tri >= 0; ++step) {
      const auto& tr = in_.triangles[tri];
      const Vec3 &a = in_.positions[tr[0]], &b = in_.positions[tr[1]], &c = in_.positions[tr[2]];
      const Vec3 e1 = b - a, e2 = c - a;
      const Vec3 pv = dir.cross(e2);
      const double det = e1.dot(pv);
      if (!(std::abs(det) > 1e-300)) return h;
      const Vec3 tv = origin - a;
      const Vec3 qv = tv.cross(e1);
      const double u = tv.dot(pv) / det, v = dir.dot(qv) / det, w = 1 - u - v;
      if (u >= 0 && v >= 0 && w >= 0) {
        if (!(in_face_normal_[tri].dot(dir) < 0)) return h;
        h.triangle = tri;
        h.u = u;
        h.v = v;
        h.t = e2.dot(qv) / det;
        return h;
      }
      // beyond the edge opposite the most negative barycentric (corner 3t + i: edge i -> i + 1)
      const int edge = (w <= u && w <= v) ? 1 : (u <= v ? 2 : 0);
      tri = topology_->neighbour(3 * tri + edge);
    }
    return h;
  }

  Vec3 input_color(const RayHit& h) const {
    const auto& tr = in_.triangles[h.triangle];
    const double b0 = 1 - h.u - h.v, b1 = h.u, b2 = h.v;
    if (in_.has_colors())
      return b0 * in_.colors[tr[0]].cast<double>() + b1 * in_.colors[tr[1]].cast<double>() + b2 * in_.colors[tr[2]].cast<double>();
    const int tex = in_.triangle_texture.empty() ? 0 : in_.triangle_texture[h.triangle];
    if (tex >= 0 && in_.has_uvs() && tex < static_cast<int>(in_.textures.size()) && !in_.textures[tex].empty()) {
      const auto& uv = in_.corner_uvs[h.triangle];
      const Vec2 p = b0 * uv[0].cast<double>() + b1 * uv[1].cast<double>() + b2 * uv[2].cast<double>();
      return sample_texture(in_.textures[tex], p.x(), p.y());
    }
    if (tex >= 0 && tex < static_cast<int>(in_.texture_fallback_color.size())) return in_.texture_fallback_color[tex].cast<double>();
    return opt_.default_color.cast<double>();
  }

  Vec3 input_normal(const RayHit& h) const {
    const auto& tr = in_.triangles[h.triangle];
    const Vec3 n = (1 - h.u - h.v) * vnormals_[tr[0]] + h.u * vnormals_[tr[1]] + h.v * vnormals_[tr[2]];
    const double len = n.norm();
    return len > 0 ? Vec3(n / len) : vnormals_[tr[0]];
  }

  void write_rgb(Image& img, std::size_t i, const Vec3& c) const {
    img.rgba[4 * i] = to_byte(c.x());
    img.rgba[4 * i + 1] = to_byte(c.y());
    img.rgba[4 * i + 2] = to_byte(c.z());
    img.rgba[4 * i + 3] = 255;
  }

  void bake_chart(int c) {
    const Chart& ch = lay_.charts[c];
    const int zx = std::clamp(ch.x, 0, W_), zy = std::clamp(ch.y, 0, H_);
    const int zw = std::min(ch.width, W_ - zx), zh = std::min(ch.height, H_ - zy);
    if (zw <= 0 || zh <= 0) return;
    std::unique_ptr<ChartScratch> scratch = pool_.acquire();
    bake_chart(c, zx, zy, zw, zh, *scratch);
    pool_.release(std::move(scratch));
  }

  void bake_chart(int c, int zx, int zy, int zw, int zh, ChartScratch& s) {
    const Chart& ch = lay_.charts[c];
    const int fk = L_ - 1;
    const std::size_t nz = static_cast<std::size_t>(zw) * zh;
    const int ss = opt_.supersample;
    const int nsub = ss * ss;
    auto sub_offset = [&](int s) {
      if (ss == 1) return Vec2(0.5, 0.5);
      return Vec2(0.25 + 0.5 * (s % 2), 0.25 + 0.5 * (s / 2));
    };
    const bool ortho = ch.projection != ChartProjection::patch_uv;
    // Pseudo-inverse of the chart map restricted to the image plane: texel offsets -> world offsets.
    Eigen::Matrix<double, 3, 2> to_world = Eigen::Matrix<double, 3, 2>::Zero();
    if (ortho) {
      const Eigen::Matrix2d g = ch.to_texel * ch.to_texel.transpose();
      if (std::abs(g.determinant()) > 0) to_world = ch.to_texel.transpose() * g.inverse();
    }

    // --- view rays from the finest level (colour, object normals, and view-normal maps) -------------
    const LevelMesh& fm = lay_.levels[fk];
    TexelTri& ft = s.ft;
    rasterize(c, fk, zx, zy, zw, zh, ft, s);
    std::vector<char>& fneed = s.fneed;
    need_mask(ft, zw, zh, fneed, s.queued);
    // The coarser levels' texels as well: their triangles reach past the finest level's border
    // where a chord cuts across it, and the colour atlas is shared, so the view lines of every
    // level's texels are cast.
    s.level_tt.resize(static_cast<std::size_t>(L_));
    s.level_need.resize(static_cast<std::size_t>(L_));
    for (int k = 0; k < fk; ++k) {
      rasterize(c, k, zx, zy, zw, zh, s.level_tt[k], s);
      need_mask(s.level_tt[k], zw, zh, s.level_need[k], s.queued);
      const std::vector<char>& kn = s.level_need[k];
      for (std::size_t li = 0; li < nz; ++li) fneed[li] |= kn[li];
    }
    const double fbound = bound_for(c, fk);
    std::vector<Ray>& rays = s.rays;
    std::vector<int>& ray_texel = s.ray_texel;
    rays.clear();
    ray_texel.clear();
    std::vector<int>& fray = s.fray; // per texel subsample: its view ray (-1: none)
    fray.assign(nz * nsub, -1);
    for_each_texel(zw, zh, [&](std::size_t li, int lx, int ly) {
      const int t = ft.tri[li];
      if (t < 0 || !fneed[li]) return;
      const int x = zx + lx, y = zy + ly;
      const std::uint32_t* id = &fm.indices[3 * t];
      for (int s = 0; s < nsub; ++s) {
        const Vec2 q = Vec2(x, y) + sub_offset(s);
        Vec3 raw, cl = ft.bary[li];
        if (ss != 1) barycentrics(fm, t, q, raw, cl);
        Vec3 Q = interp3(fm.positions, id, cl);
        Ray r;
        if (ortho) {
          if (ch.projection == ChartProjection::projective) {
            // the homography is not linear: Gauss-Newton steps with its derivative at Q
            for (int it = 0; it < 3; ++it) {
              const Eigen::Matrix<double, 2, 3> J = ch.texel_jacobian(Q);
              const Eigen::Matrix2d g = J * J.transpose();
              if (!(std::abs(g.determinant()) > 0)) break;
              Q += J.transpose() * g.inverse() * (q - ch.texel(Q));
            }
          } else {
            Q += to_world * (q - ch.texel(Q)); // onto the texel's view line
          }
          r.origin = Q;
          r.dir = -ch.view;
        } else {
          Vec3 n = interp3(fm.normals, id, cl);
          n = n.norm() > 0 ? Vec3(n.normalized()) : ch.view;
          r.origin = Q;
          r.dir = -n;
        }
        r.tnear = 0;
        r.tfar = fbound;
        fray[li * nsub + s] = static_cast<int>(rays.size());
        rays.push_back(r);
        ray_texel.push_back(static_cast<int>(li));
      }
    });
    std::vector<RayHit>& hits = s.hits;
    cast_nearest(rays, hits, s);

    // Per texel: colour and input normal (mean over hitting subsamples).
    std::vector<Vec3>& tex_color = s.tex_color;
    std::vector<Vec3>& tex_normal = s.tex_normal;
    std::vector<int>& tex_hits = s.tex_hits;
    tex_color.assign(nz, Vec3::Zero());
    tex_normal.assign(nz, Vec3::Zero());
    tex_hits.assign(nz, 0);
    for (std::size_t r = 0; r < hits.size(); ++r) {
      if (!hits[r].hit()) continue;
      const int li = ray_texel[r];
      if (opt_.color) tex_color[li] += input_color(hits[r]);
      tex_normal[li] += input_normal(hits[r]);
      ++tex_hits[li];
    }
    long long covered = 0, missed = 0;
    for_each_texel(zw, zh, [&](std::size_t li, int lx, int ly) {
      const std::size_t ai = static_cast<std::size_t>(zy + ly) * W_ + (zx + lx);
      if (ft.inside[li]) {
        ++covered;
        if (tex_hits[li] == 0) ++missed;
      }
      if (tex_hits[li] == 0) return;
      if (opt_.color) {
        write_rgb(res_.color, ai, tex_color[li] / tex_hits[li]);
        color_valid_[ai] = 1;
      }
      if (opt_.object_space_normals) {
        const Vec3 n = tex_normal[li].normalized();
        write_rgb(res_.object_normal, ai, n * 0.5 + Vec3::Constant(0.5));
        object_valid_[ai] = 1;
      }
    });
    covered_ += covered;
    missed_ += missed;

    // --- tangent-space normal maps per level --------------------------------------------------------
    if (opt_.normal_maps) {
      for (int k = 0; k < L_; ++k) {
        const LevelMesh& m = lay_.levels[k];
        const TexelTri& use = k == fk ? ft : s.level_tt[k];
        const std::vector<char>& kneed = k == fk ? fneed : s.level_need[k];
        const bool own_rays = opt_.normal_rays != NormalRays::view && k != fk;
        const bool face_rays = opt_.normal_rays == NormalRays::face_normal;
        std::vector<Vec3>& nrm_sum = s.nrm_sum;
        std::vector<int>& nrm_hits = s.nrm_hits;
        if (own_rays) {
          const double bound = bound_for(c, k);
          std::vector<Ray>& kr = s.kr;
          std::vector<int>& kt = s.kt;
          kr.clear();
          kt.clear();
          nrm_sum.assign(nz, Vec3::Zero());
          nrm_hits.assign(nz, 0);
          const double reuse_t = 0.25 * bound; // "near the level"
          long long reused = 0;
          for_each_texel(zw, zh, [&](std::size_t li, int lx, int ly) {
            const int t = use.tri[li];
            if (t < 0 || !kneed[li]) return;
            const int x = zx + lx, y = zy + ly;
            const std::uint32_t* id = &m.indices[3 * t];
            for (int s = 0; s < nsub; ++s) {
              Vec3 raw, cl = use.bary[li];
              if (ss != 1) barycentrics(m, t, Vec2(x, y) + sub_offset(s), raw, cl);
              const Vec3 Q = interp3(m.positions, id, cl);
              Vec3 n;
              if (face_rays) {
                n = level_face_normal_[k][t];
                if (n.isZero()) n = ch.view;
              } else {
                n = interp3(m.normals, id, cl);
                n = n.norm() > 0 ? Vec3(n.normalized()) : ch.view;
              }
              // Where this ray crosses the input triangle that the view ray of this subsample
              // hit (or one crossing()'s walk reaches from it), near the level and on a face
              // oriented like it, that crossing is this ray's hit: found without a traversal
              // (texels are a fraction of an input triangle).
              const int fr = opt_.reuse_view_hits ? fray[li * nsub + s] : -1;
              if (fr >= 0 && hits[fr].hit()) {
                const RayHit h = crossing(hits[fr].triangle, Q, -n);
                if (h.hit() && std::abs(h.t) <= reuse_t) {
                  nrm_sum[li] += input_normal(h);
                  ++nrm_hits[li];
                  ++reused;
                  continue;
                }
              }
              Ray r;
              r.origin = Q;
              r.dir = -n;
              r.tnear = 0;
              r.tfar = bound;
              kr.push_back(r);
              kt.push_back(static_cast<int>(li));
            }
          });
          std::vector<RayHit>& kh = s.kh;
          reused_ += reused;
          cast_nearest(kr, kh, s);
          for (std::size_t r = 0; r < kh.size(); ++r) {
            if (!kh[r].hit()) continue;
            nrm_sum[kt[r]] += input_normal(kh[r]);
            ++nrm_hits[kt[r]];
          }
        }
        const std::vector<Vec3>& ns = own_rays ? nrm_sum : tex_normal;
        const std::vector<int>& nh = own_rays ? nrm_hits : tex_hits;
        long long kmissed = 0;
        Image& img = res_.normal_per_level[k];
        auto& valid = normal_valid_[k];
        const Eigen::Vector3f view_f = ch.view.cast<float>();
        Image16* img16 = res_.normal16_per_level.empty() ? nullptr : &res_.normal16_per_level[k];
        std::vector<std::uint8_t>* valid16 = img16 ? &normal16_valid_[k] : nullptr;
        for_each_texel(zw, zh, [&](std::size_t li, int lx, int ly) {
          const int t = use.tri[li];
          if (t < 0) return;
          if (!opt_.bilinear_ring && !use.inside[li]) return; // the level's own texels only
          if (nh[li] == 0) {
            kmissed += use.inside[li] ? 1 : 0;
            return;
          }
          const int x = zx + lx, y = zy + ly;
          const std::uint32_t* id = &m.indices[3 * t];
          // Single precision (the map stores 8 bits), one square root per normalization.
          const Eigen::Vector3f b = use.bary[li].cast<float>();
          Eigen::Vector3f N = b[0] * m.normals[id[0]] + b[1] * m.normals[id[1]] + b[2] * m.normals[id[2]];
          const float nn = N.squaredNorm();
          N = nn > 0 ? Eigen::Vector3f(N * (1 / std::sqrt(nn))) : view_f;
          Eigen::Vector3f T = b[0] * m.tangents[id[0]].head<3>() + b[1] * m.tangents[id[1]].head<3>() +
                              b[2] * m.tangents[id[2]].head<3>();
          T -= N * N.dot(T);
          float tt = T.squaredNorm();
          if (!(tt > 1e-24f)) {
            T = m.tangents[id[0]].head<3>();
            T -= N * N.dot(T);
            tt = T.squaredNorm();
          }
          if (tt > 0) T *= 1 / std::sqrt(tt);
          const Eigen::Vector3f B = N.cross(T) * (m.tangents[id[0]].w() < 0 ? -1.0f : 1.0f);
          Eigen::Vector3f n = ns[li].cast<float>();
          const float len2 = n.squaredNorm();
          if (len2 > 0) n *= 1 / std::sqrt(len2);
          Eigen::Vector3f ts(n.dot(T), n.dot(B), n.dot(N));
          // A normal pointing into the level's surface (the input folds under it there) cannot be
          // shaded: it is tilted up to the tangent plane's edge (z = kMinTangentZ), keeping its
          // direction in the tangent plane.
          if (!(ts.z() >= kMinTangentZ)) {
            const float xy = std::sqrt(ts.x() * ts.x() + ts.y() * ts.y());
            const float keep = std::sqrt(1 - kMinTangentZ * kMinTangentZ);
            ts = xy > 1e-12f ? Eigen::Vector3f(ts.x() * keep / xy, ts.y() * keep / xy, kMinTangentZ) : Eigen::Vector3f::UnitZ();
          }
          const std::size_t ai = static_cast<std::size_t>(y) * W_ + x;
          std::uint8_t* px = &img.rgba[4 * ai];
          for (int c = 0; c < 3; ++c) px[c] = unit_to<std::uint8_t>(ts[c]);
          px[3] = 255;
          valid[ai] = 1;
          if (img16) {
            std::uint16_t* q = &img16->rgba[4 * ai];
            for (int c = 0; c < 3; ++c) q[c] = unit_to<std::uint16_t>(ts[c]);
            q[3] = 65535;
            (*valid16)[ai] = 1;
          }
        });
        missed_normal_[k] += kmissed;
        if (kBlockFill > 0) {
          fill_blocks(img, valid, zx, zy, zw, zh, kBlockFill);
          if (img16) fill_blocks(*img16, *valid16, zx, zy, zw, zh, kBlockFill);
        }
        fill_nearest(img, valid, zx, zy, zw, zh);
        if (img16) fill_nearest(*img16, *valid16, zx, zy, zw, zh);
      }
    }
    if (opt_.color && kBlockFill > 0) dilated_ += fill_blocks(res_.color, color_valid_, zx, zy, zw, zh, kBlockFill);
    if (opt_.color) dilated_ += fill_nearest(res_.color, color_valid_, zx, zy, zw, zh);
    if (opt_.object_space_normals) fill_nearest(res_.object_normal, object_valid_, zx, zy, zw, zh);
  }

  void fill_background() {
    // Texels of chart rectangles that stayed invalid (no chart data at all) are left to this pass too.
    // One task per map.
    const int n8 = static_cast<int>(res_.normal_per_level.size()), n16 = static_cast<int>(res_.normal16_per_level.size());
    tbb::parallel_for(-2, n8 + n16, [&](int k) {
      if (k == -2) {
        if (opt_.color) dilated_ += fill_nearest(res_.color, color_valid_);
      } else if (k == -1) {
        if (opt_.object_space_normals) fill_nearest(res_.object_normal, object_valid_);
      } else if (k < n8) {
        fill_nearest(res_.normal_per_level[k], normal_valid_[k]);
      } else {
        fill_nearest(res_.normal16_per_level[k - n8], normal16_valid_[k - n8]);
      }
    });
    res_.stats.dilated_texels = dilated_.load();
  }

  const TriangleMesh& in_;
  const SurfaceQuery& sq_;
  const AtlasLayout& lay_;
  const BakeOptions& opt_;
  int W_ = 0, H_ = 0, L_ = 0;
  double diag_ = 1;
  double texel_world_ = 0; // one texel's size on the surface, model units (1 / texel density)
  std::vector<Vec3> vnormals_;
  std::vector<Vec3> in_face_normal_;                 // unit normals of the input triangles (0: degenerate)
  const MeshTopology* topology_;                     // the input's triangle adjacency (crossing()'s walk)
  MeshTopology own_topology_;                        // built here when the caller gave none
  std::vector<std::vector<Vec3>> level_face_normal_; // unit normals of each level's triangles (0: degenerate)
  std::vector<std::vector<int>> chart_first_, chart_tris_;
  BakeResult res_;
  std::vector<std::uint8_t> color_valid_, object_valid_;
  std::vector<std::vector<std::uint8_t>> normal_valid_, normal16_valid_;
  std::atomic<long long> rays_{0}, covered_{0}, missed_{0}, dilated_{0}, reused_{0};
  std::vector<std::atomic<long long>> missed_normal_;
  ScratchPool pool_;
};

} // namespace

BakeResult bake_textures(const TriangleMesh& input, const SurfaceQuery& surface, const AtlasLayout& layout,
                         const BakeOptions& options, const MeshTopology* topology) {
  return Baker(input, surface, layout, options, topology).run();
}

namespace {

// dilate_image() for RGBA images of 8- or 16-bit channels (T = std::uint8_t or std::uint16_t).
template <class Img> long long dilate_rgba(Img& image, std::span<std::uint8_t> valid, int x0, int y0, int w, int h, int max_rings) {
  using T = typename decltype(image.rgba)::value_type;
  if (image.empty() || valid.size() != static_cast<std::size_t>(image.width) * image.height ||
      image.rgba.size() != valid.size() * 4)
    throw std::invalid_argument("dilate_image: mask and image sizes differ");
  if (x0 < 0 || y0 < 0 || w < 0 || h < 0 || x0 + w > image.width || y0 + h > image.height)
    throw std::invalid_argument("dilate_image: rectangle outside the image");
  const int W = image.width;
  // valid: 0 invalid, 1 valid, 2 queued for the current ring.
  std::vector<std::size_t> frontier, next;
  auto in_rect = [&](int x, int y) { return x >= x0 && y >= y0 && x < x0 + w && y < y0 + h; };
  auto queue_neighbours = [&](int x, int y, std::vector<std::size_t>& out) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if ((dx == 0 && dy == 0) || !in_rect(nx, ny)) continue;
        const std::size_t ni = static_cast<std::size_t>(ny) * W + nx;
        if (valid[ni] == 0) {
          valid[ni] = 2;
          out.push_back(ni);
        }
      }
  };
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      if (valid[i] != 0) continue;
      bool near = false;
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dx = -1; dx <= 1 && !near; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (in_rect(nx, ny) && valid[static_cast<std::size_t>(ny) * W + nx] == 1) near = true;
        }
      if (near) {
        valid[i] = 2;
        frontier.push_back(i);
      }
    }
  long long filled = 0;
  std::vector<std::array<T, 4>> values;
  for (int ring = 0; !frontier.empty() && (max_rings < 0 || ring < max_rings); ++ring) {
    std::sort(frontier.begin(), frontier.end());
    values.assign(frontier.size(), {0, 0, 0, std::numeric_limits<T>::max()});
    for (std::size_t f = 0; f < frontier.size(); ++f) {
      const int x = static_cast<int>(frontier[f] % W), y = static_cast<int>(frontier[f] / W);
      long long sum[4] = {0, 0, 0, 0};
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (!in_rect(nx, ny)) continue;
          const std::size_t ni = static_cast<std::size_t>(ny) * W + nx;
          if (valid[ni] != 1) continue;
          for (int ch = 0; ch < 4; ++ch) sum[ch] += image.rgba[4 * ni + ch];
          ++n;
        }
      for (int ch = 0; ch < 4; ++ch) values[f][ch] = static_cast<T>(n ? (sum[ch] + n / 2) / n : 0);
    }
    for (std::size_t f = 0; f < frontier.size(); ++f) {
      for (int ch = 0; ch < 4; ++ch) image.rgba[4 * frontier[f] + ch] = values[f][ch];
      valid[frontier[f]] = 1;
    }
    filled += static_cast<long long>(frontier.size());
    next.clear();
    for (std::size_t f : frontier) queue_neighbours(static_cast<int>(f % W), static_cast<int>(f / W), next);
    frontier.swap(next);
  }
  for (std::size_t f : frontier) valid[f] = 0; // rings left when max_rings stopped the fill
  return filled;
}

} // namespace

long long dilate_image(Image& image, std::span<std::uint8_t> valid, int x0, int y0, int w, int h, int max_rings) {
  return dilate_rgba(image, valid, x0, y0, w, h, max_rings);
}

long long dilate_image(Image16& image, std::span<std::uint8_t> valid, int x0, int y0, int w, int h, int max_rings) {
  return dilate_rgba(image, valid, x0, y0, w, h, max_rings);
}

Image reduce_normal_map(const Image& map, int factor) {
  if (map.empty() || factor < 1 || (factor & (factor - 1)) != 0)
    throw std::invalid_argument("reduce_normal_map: empty map or factor not a power of two");
  if (factor == 1) return map;
  const int W = map.width, H = map.height;
  const int w = (W + factor - 1) / factor, h = (H + factor - 1) / factor;
  Image out = blank_image(w, h, 128, 128, 255);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int yy = y * factor; yy < std::min(H, (y + 1) * factor); ++yy)
        for (int xx = x * factor; xx < std::min(W, (x + 1) * factor); ++xx) {
          const std::uint8_t* px = &map.rgba[4 * (static_cast<std::size_t>(yy) * W + xx)];
          sum += Eigen::Vector3d(px[0], px[1], px[2]) * (2.0 / 255.0) - Eigen::Vector3d::Ones();
        }
      const double len = sum.norm();
      const Eigen::Vector3d n = len > 1e-12 ? Eigen::Vector3d(sum / len) : Eigen::Vector3d::UnitZ();
      std::uint8_t* q = &out.rgba[4 * (static_cast<std::size_t>(y) * w + x)];
      for (int c = 0; c < 3; ++c) q[c] = unit_to<std::uint8_t>(static_cast<float>(n[c]));
      q[3] = 255;
    }
  });
  return out;
}

Image reduce_image(const Image& image, int factor) {
  if (image.empty() || factor < 1 || (factor & (factor - 1)) != 0)
    throw std::invalid_argument("reduce_image: empty image or factor not a power of two");
  if (factor == 1) return image;
  const int W = image.width, H = image.height;
  const int w = (W + factor - 1) / factor, h = (H + factor - 1) / factor;
  Image out = blank_image(w, h, 0, 0, 0);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      long long sum[4] = {0, 0, 0, 0};
      long long n = 0;
      for (int yy = y * factor; yy < std::min(H, (y + 1) * factor); ++yy)
        for (int xx = x * factor; xx < std::min(W, (x + 1) * factor); ++xx) {
          const std::uint8_t* px = &image.rgba[4 * (static_cast<std::size_t>(yy) * W + xx)];
          for (int c = 0; c < 4; ++c) sum[c] += px[c];
          ++n;
        }
      std::uint8_t* q = &out.rgba[4 * (static_cast<std::size_t>(y) * w + x)];
      for (int c = 0; c < 4; ++c) q[c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
    }
  });
  return out;
}

} // namespace quadparam
