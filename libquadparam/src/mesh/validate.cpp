// Validation and repair of an input triangle mesh (quadparam/mesh/validate.h). Not from the paper:
// it establishes what §3 assumes of its input, an oriented 2-manifold triangle mesh, possibly with
// boundary and several components. Steps 1-11 as numbered in validate.h; every pass is O(n log n)
// (sorting of corner keys, a hash grid for welding, union-find over corners and triangles).
// Optional file normals (TriangleMesh::normals) follow every vertex change: welded vertices take the
// angle-weighted mean of their normals, split copies keep theirs, dropped vertices lose theirs; a
// last step (finish_normals) makes them unit length, replaces zero / non-finite ones by the
// geometric vertex normal and negates a component's normals if they mostly point against its
// (repaired) orientation.
#include "quadparam/mesh/validate.h"

#include "internal/edge_key.h"
#include "internal/union_find.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <numeric>
#include <stdexcept>

namespace quadparam {
namespace {

using internal::find_root;
using internal::unite;

std::string count_text(long long n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string short_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

using internal::edge_key;

//! Working state of one validation run.
class Validator {
public:
  Validator(TriangleMesh mesh, const std::string& file, const ValidateOptions& options)
      : m_(std::move(mesh)), file_(file), options_(options) {}

  ValidateResult run() {
    check_arguments();
    check_input();
    weld();
    drop_degenerate();
    drop_duplicates();
    make_manifold_and_orient();
    drop_tiny_components();
    drop_unreferenced();
    finish_normals();
    check_with_openmesh();
    return {std::move(m_), std::move(repairs_)};
  }

private:
  [[noreturn]] void reject(const std::string& problem) const { throw InputError(file_, problem); }

  void check_arguments() {
    const std::size_t nv = m_.positions.size(), nt = m_.triangles.size();
    if ((!m_.colors.empty() && m_.colors.size() != nv) || (!m_.normals.empty() && m_.normals.size() != nv) ||
        (!m_.corner_uvs.empty() && m_.corner_uvs.size() != nt) ||
        (!m_.triangle_texture.empty() && m_.triangle_texture.size() != nt))
      throw std::invalid_argument("validate_mesh: attribute arrays do not match the vertex/triangle counts");
    for (int v : m_.file_vertex_to_vertex)
      if (v < -1 || v >= static_cast<int>(nv)) throw std::invalid_argument("validate_mesh: file_vertex_to_vertex holds an invalid vertex");
    if (m_.file_vertex_to_vertex.empty()) {
      m_.file_vertex_to_vertex.resize(nv);
      std::iota(m_.file_vertex_to_vertex.begin(), m_.file_vertex_to_vertex.end(), 0);
    }
  }

  // Steps 1-3.
  void check_input() {
    if (m_.positions.empty()) reject("no vertices");
    if (m_.triangles.empty()) reject("no faces");
    const long long nv = static_cast<long long>(m_.positions.size());
    if (nv > 0x7ffffff0LL) reject("too many vertices");
    for (std::size_t t = 0; t < m_.triangles.size(); ++t)
      for (int v : m_.triangles[t])
        if (v < 0 || v >= nv)
          reject("triangle " + std::to_string(t) + " has vertex index " + std::to_string(v) + " out of range (" +
                 std::to_string(nv) + " vertices)");
    for (std::size_t v = 0; v < m_.positions.size(); ++v) {
      const Vec3& p = m_.positions[v];
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(p[k])) reject("vertex " + std::to_string(v) + " has a non-finite coordinate (NaN or Inf)");
        if (std::abs(p[k]) > options_.max_abs_coordinate)
          reject("vertex " + std::to_string(v) + " has a coordinate of magnitude " + short_number(std::abs(p[k])) +
                 " (limit " + short_number(options_.max_abs_coordinate) + ")");
      }
    }
    const auto box = bounding_box(m_.positions);
    diagonal_ = (box[1] - box[0]).norm();
    box_min_ = box[0];
  }

  //! Interior angle of triangle tri at its corner i (0 where an edge has no length).
  double corner_angle(const std::array<int, 3>& tri, int i) const {
    const Vec3& p = m_.positions[tri[i]];
    const Vec3 a = m_.positions[tri[(i + 1) % 3]] - p, b = m_.positions[tri[(i + 2) % 3]] - p;
    return std::atan2(a.cross(b).norm(), a.dot(b));
  }

  //! The normals after the vertex map (old -> new, -1 dropped) of remap_vertices(): a new vertex
  //! that several old ones map to takes the mean of their valid (finite, non-zero) unit normals,
  //! each weighted by the angles of its triangle corners (the plain mean if those all vanish); zero
  //! when none of them has a valid normal.
  std::vector<Vec3f> remapped_normals(const std::vector<int>& map, int n_new) const {
    std::vector<int> count(n_new, 0);
    bool merges = false;
    for (int n : map)
      if (n >= 0) merges |= ++count[n] > 1;
    std::vector<Vec3f> out(n_new, Vec3f::Zero());
    if (!merges) {
      for (std::size_t old = 0; old < map.size(); ++old)
        if (map[old] >= 0) out[map[old]] = m_.normals[old];
      return out;
    }
    std::vector<double> angle(m_.positions.size(), 0.0);
    for (const auto& tri : m_.triangles)
      for (int i = 0; i < 3; ++i) angle[tri[i]] += corner_angle(tri, i);
    std::vector<Vec3> weighted(n_new, Vec3::Zero()), plain(n_new, Vec3::Zero());
    for (std::size_t old = 0; old < map.size(); ++old) {
      const int n = map[old];
      if (n < 0) continue;
      const Vec3 v = m_.normals[old].cast<double>();
      const double len = v.norm();
      if (!(len > 0) || !std::isfinite(len)) continue;
      if (std::isfinite(angle[old])) weighted[n] += angle[old] * (v / len);
      plain[n] += v / len;
    }
    for (int n = 0; n < n_new; ++n) {
      const Vec3& v = weighted[n].norm() > 0 ? weighted[n] : plain[n];
      const double len = v.norm();
      if (len > 0 && std::isfinite(len)) out[n] = (v / len).cast<float>();
    }
    return out;
  }

  //! Applies a vertex map (old -> new, all valid) to triangles and file_vertex_to_vertex.
  void remap_vertices(const std::vector<int>& map, int n_new) {
    if (!m_.normals.empty()) m_.normals = remapped_normals(map, n_new); // reads the old triangles
    for (auto& tri : m_.triangles)
      for (int& v : tri) v = map[v];
    for (int& v : m_.file_vertex_to_vertex)
      if (v >= 0) v = map[v];
    std::vector<Vec3> pos(n_new);
    std::vector<Vec3f> col(m_.colors.empty() ? 0 : n_new);
    std::vector<char> set(n_new, 0);
    for (std::size_t old = 0; old < map.size(); ++old) {
      const int n = map[old];
      if (n < 0 || set[n]) continue;
      set[n] = 1;
      pos[n] = m_.positions[old];
      if (!col.empty()) col[n] = m_.colors[old];
    }
    m_.positions = std::move(pos);
    m_.colors = std::move(col);
  }

  //! Keeps the triangles with keep[t] (and their attributes), in order.
  void keep_triangles(const std::vector<char>& keep) {
    std::size_t out = 0;
    for (std::size_t t = 0; t < m_.triangles.size(); ++t) {
      if (!keep[t]) continue;
      m_.triangles[out] = m_.triangles[t];
      if (!m_.corner_uvs.empty()) m_.corner_uvs[out] = m_.corner_uvs[t];
      if (!m_.triangle_texture.empty()) m_.triangle_texture[out] = m_.triangle_texture[t];
      ++out;
    }
    m_.triangles.resize(out);
    if (!m_.corner_uvs.empty()) m_.corner_uvs.resize(out);
    if (!m_.triangle_texture.empty()) m_.triangle_texture.resize(out);
  }

  // Step 4: weld within tolerance (hash grid of cell size = tolerance; the smallest-index vertex
  // within reach is the representative, so the result does not depend on hashing order).
  void weld() {
    const int nv = static_cast<int>(m_.positions.size());
    const double tol = options_.weld_tolerance * diagonal_;
    std::vector<int> map(nv, -1);
    int n_new = 0;
    if (!(tol > 0)) {
      std::vector<int> order(nv);
      std::iota(order.begin(), order.end(), 0);
      auto less = [&](int a, int b) {
        const Vec3& p = m_.positions[a];
        const Vec3& q = m_.positions[b];
        if (p.x() != q.x()) return p.x() < q.x();
        if (p.y() != q.y()) return p.y() < q.y();
        if (p.z() != q.z()) return p.z() < q.z();
        return a < b;
      };
      std::sort(order.begin(), order.end(), less);
      std::vector<int> rep(nv);
      for (int k = 0; k < nv; ++k)
        rep[order[k]] = (k > 0 && m_.positions[order[k]] == m_.positions[order[k - 1]]) ? rep[order[k - 1]] : order[k];
      for (int v = 0; v < nv; ++v) map[v] = rep[v] == v ? n_new++ : -2 - rep[v];
      for (int v = 0; v < nv; ++v)
        if (map[v] <= -2) map[v] = map[-2 - map[v]];
    } else {
      // Cells of at least the tolerance (and at most 2^20 per axis, so a key packs into 63 bits);
      // open-addressing table from cell key to the first representative, chained through next.
      const double cell = std::max(tol, diagonal_ / double(1 << 20));
      const double inv = 1.0 / cell, tol2 = tol * tol;
      std::size_t cap = 16;
      while (cap < 2 * static_cast<std::size_t>(nv)) cap *= 2;
      constexpr std::uint64_t empty = ~std::uint64_t(0);
      std::vector<std::uint64_t> keys(cap, empty);
      std::vector<int> heads(cap, -1);
      std::vector<int> next(nv, -1);
      auto pack = [](std::int64_t x, std::int64_t y, std::int64_t z) {
        return (static_cast<std::uint64_t>(x) << 42) | (static_cast<std::uint64_t>(y) << 21) | static_cast<std::uint64_t>(z);
      };
      auto slot = [&](std::uint64_t key) {
        std::uint64_t h = key * 0x9E3779B97F4A7C15ull;
        std::size_t i = static_cast<std::size_t>(h >> 20) & (cap - 1);
        while (keys[i] != empty && keys[i] != key) i = (i + 1) & (cap - 1);
        return i;
      };
      constexpr std::int64_t max_cell = (1 << 21) - 2;
      for (int v = 0; v < nv; ++v) {
        const Vec3 q = (m_.positions[v] - box_min_) * inv;
        // +1 so that the -1 neighbour of cell 0 stays non-negative.
        const std::int64_t cx = std::clamp<std::int64_t>(static_cast<std::int64_t>(q.x()) + 1, 1, max_cell);
        const std::int64_t cy = std::clamp<std::int64_t>(static_cast<std::int64_t>(q.y()) + 1, 1, max_cell);
        const std::int64_t cz = std::clamp<std::int64_t>(static_cast<std::int64_t>(q.z()) + 1, 1, max_cell);
        int best = -1;
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) {
              const std::size_t i = slot(pack(cx + dx, cy + dy, cz + dz));
              if (keys[i] == empty) continue;
              for (int r = heads[i]; r >= 0; r = next[r])
                if ((best < 0 || r < best) && (m_.positions[r] - m_.positions[v]).squaredNorm() <= tol2) best = r;
            }
        if (best >= 0) {
          map[v] = map[best];
        } else {
          map[v] = n_new++;
          const std::size_t i = slot(pack(cx, cy, cz));
          keys[i] = pack(cx, cy, cz);
          next[v] = heads[i];
          heads[i] = v;
        }
      }
    }
    if (n_new < nv) {
      remap_vertices(map, n_new);
      repairs_.push_back("welded " + count_text(nv - n_new, "duplicate vertex", "duplicate vertices"));
    }
  }

  // Step 5.
  void drop_degenerate() {
    const double min_area2 = 4.0 * std::pow(options_.zero_area_tolerance * diagonal_ * diagonal_, 2); // |cross|^2
    std::vector<char> keep(m_.triangles.size(), 1);
    long long repeated = 0, zero_area = 0;
    for (std::size_t t = 0; t < m_.triangles.size(); ++t) {
      const auto& tri = m_.triangles[t];
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
        keep[t] = 0;
        ++repeated;
        continue;
      }
      const Vec3 n = (m_.positions[tri[1]] - m_.positions[tri[0]]).cross(m_.positions[tri[2]] - m_.positions[tri[0]]);
      if (!(n.squaredNorm() > min_area2)) {
        keep[t] = 0;
        ++zero_area;
      }
    }
    if (repeated + zero_area == 0) return;
    keep_triangles(keep);
    if (repeated) repairs_.push_back("dropped " + count_text(repeated, "degenerate triangle", "degenerate triangles") + " (repeated vertex)");
    if (zero_area) repairs_.push_back("dropped " + count_text(zero_area, "zero-area triangle", "zero-area triangles"));
    if (m_.triangles.empty()) reject("no faces left: every triangle is degenerate");
  }

  // Step 6.
  void drop_duplicates() {
    const std::size_t nt = m_.triangles.size();
    struct Key {
      std::array<int, 3> v;
      int t;
    };
    std::vector<Key> keys(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      std::array<int, 3> v = m_.triangles[t];
      std::sort(v.begin(), v.end());
      keys[t] = {v, static_cast<int>(t)};
    }
    tbb::parallel_sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.v != b.v ? a.v < b.v : a.t < b.t; });
    std::vector<char> keep(nt, 1);
    long long dropped = 0;
    for (std::size_t k = 1; k < nt; ++k)
      if (keys[k].v == keys[k - 1].v) {
        keep[keys[k].t] = 0;
        ++dropped;
      }
    if (!dropped) return;
    keep_triangles(keep);
    repairs_.push_back("dropped " + count_text(dropped, "duplicate triangle", "duplicate triangles"));
  }

  int from(int c) const { return m_.triangles[c / 3][c % 3]; }

  // Steps 7-9.
  void make_manifold_and_orient() {
    const int nt = static_cast<int>(m_.triangles.size());
    const std::size_t nc = 3 * static_cast<std::size_t>(nt);
    // Pairs of corners on two-triangle edges, in either direction, for the orientation walk.
    std::vector<std::pair<std::uint64_t, int>> edges(nc);
    for (std::size_t c = 0; c < nc; ++c) edges[c] = {edge_key(from(static_cast<int>(c)), from(next(static_cast<int>(c)))), static_cast<int>(c)};
    tbb::parallel_sort(edges.begin(), edges.end());
    std::vector<int> twin(nc, -1); // any two-triangle edge
    long long nonmanifold_edges = 0;
    for (std::size_t i = 0; i < nc;) {
      std::size_t j = i + 1;
      while (j < nc && edges[j].first == edges[i].first) ++j;
      if (j - i == 2) {
        twin[edges[i].second] = edges[i + 1].second;
        twin[edges[i + 1].second] = edges[i].second;
      } else if (j - i > 2) {
        ++nonmanifold_edges;
        for (std::size_t k = i; k < j; ++k) twin[edges[k].second] = -2;
      }
      i = j;
    }
    if (nonmanifold_edges)
      repairs_.push_back("cut " + count_text(nonmanifold_edges, "non-manifold edge", "non-manifold edges") +
                         " (more than two triangles) into boundary edges");

    std::vector<signed char> flipped;
    if (options_.reorient) flipped = orient(twin);

    // After orientation: partners with opposite directions only; everything else is cut. Flipping
    // (a,b,c) to (a,c,b) moves the edge of corner i to corner 2 - i.
    auto moved = [&](int c) {
      const int t = c / 3;
      return !flipped.empty() && flipped[t] ? 3 * t + (2 - c % 3) : c;
    };
    std::vector<int> partner(nc, -1);
    for (std::size_t c = 0; c < nc; ++c) {
      const int o = twin[c];
      const int mc = moved(static_cast<int>(c));
      if (o == -1) partner[mc] = -1;
      else if (o == -2) partner[mc] = -2;
      else partner[mc] = moved(o);
    }
    long long inconsistent = 0;
    for (std::size_t c = 0; c < nc; ++c)
      if (partner[c] >= 0 && from(static_cast<int>(c)) == from(partner[c])) {
        partner[c] = -3;
        ++inconsistent;
      }
    if (inconsistent)
      repairs_.push_back("cut " + count_text(inconsistent / 2, "edge", "edges") +
                         " that cannot be oriented consistently (non-orientable or unoriented input)");
    split_vertices(partner);
    partner_ = std::move(partner);
  }

  static int next(int c) { return 3 * (c / 3) + (c % 3 + 1) % 3; }

  void flip_triangle(int t) {
    std::swap(m_.triangles[t][1], m_.triangles[t][2]);
    if (!m_.corner_uvs.empty()) std::swap(m_.corner_uvs[t][1], m_.corner_uvs[t][2]);
  }

  //! Returns for each triangle whether it was flipped.
  std::vector<signed char> orient(const std::vector<int>& twin) {
    const int nt = static_cast<int>(m_.triangles.size());
    std::vector<signed char> flip(nt, -1);
    std::vector<int> queue;
    std::vector<int> members;
    long long flipped_total = 0;
    int flipped_components = 0;
    for (int seed = 0; seed < nt; ++seed) {
      if (flip[seed] >= 0) continue;
      flip[seed] = 0;
      queue.assign(1, seed);
      members.clear();
      bool closed = true;
      for (std::size_t qi = 0; qi < queue.size(); ++qi) {
        const int t = queue[qi];
        members.push_back(t);
        for (int i = 0; i < 3; ++i) {
          const int c = 3 * t + i;
          const int o = twin[c];
          if (o < 0) {
            closed = false;
            continue;
          }
          const int u = o / 3;
          const bool same_raw = from(c) == from(o);
          const signed char want = static_cast<signed char>(flip[t] ^ (same_raw ? 1 : 0));
          if (flip[u] < 0) {
            flip[u] = want;
            queue.push_back(u);
          } else if (flip[u] != want) {
            closed = false; // this edge will be cut
          }
        }
      }
      // Orientation of the whole component: outwards when closed, else the input's majority.
      long long n_flip = 0;
      for (int t : members) n_flip += flip[t];
      bool invert = false;
      if (closed) {
        double volume = 0;
        for (int t : members) {
          const auto& tri = m_.triangles[t];
          const Vec3& a = m_.positions[tri[0]];
          Vec3 b = m_.positions[tri[1]], c = m_.positions[tri[2]];
          if (flip[t]) std::swap(b, c);
          volume += (a - box_min_).dot((b - box_min_).cross(c - box_min_));
        }
        invert = volume < 0;
      } else {
        invert = 2 * n_flip > static_cast<long long>(members.size());
      }
      long long changed = 0;
      for (int t : members) {
        if (invert) flip[t] = static_cast<signed char>(1 - flip[t]);
        if (flip[t]) {
          flip_triangle(t);
          ++changed;
        }
      }
      if (changed) {
        flipped_total += changed;
        ++flipped_components;
      }
    }
    if (flipped_total)
      repairs_.push_back("reoriented " + count_text(flipped_total, "triangle", "triangles") + " in " +
                         count_text(flipped_components, "component", "components"));
    return flip;
  }

  // Step 9: one vertex per fan of corners connected through manifold edges.
  void split_vertices(const std::vector<int>& partner) {
    const std::size_t nc = 3 * m_.triangles.size();
    std::vector<int> parent(nc);
    std::iota(parent.begin(), parent.end(), 0);
    for (std::size_t c = 0; c < nc; ++c) {
      const int p = partner[c];
      if (p < 0 || static_cast<int>(c) > p) continue;
      // c runs a->b in its triangle, p runs b->a: the corners at a are c and next(p), at b next(c) and p.
      unite(parent, static_cast<int>(c), next(p));
      unite(parent, next(static_cast<int>(c)), p);
    }
    const int nv = static_cast<int>(m_.positions.size());
    std::vector<int> first_root(nv, -1);
    std::vector<int> root_vertex(nc, -1);
    long long split = 0, copies = 0;
    std::vector<char> counted(nv, 0);
    for (std::size_t c = 0; c < nc; ++c) {
      const int v = from(static_cast<int>(c));
      const int r = find_root(parent, static_cast<int>(c));
      if (first_root[v] < 0) first_root[v] = r;
      if (r == first_root[v]) continue;
      if (root_vertex[r] < 0) {
        root_vertex[r] = static_cast<int>(m_.positions.size());
        m_.positions.push_back(m_.positions[v]);
        if (!m_.colors.empty()) m_.colors.push_back(m_.colors[v]);
        if (!m_.normals.empty()) m_.normals.push_back(m_.normals[v]);
        ++copies;
        if (!counted[v]) {
          counted[v] = 1;
          ++split;
        }
      }
      m_.triangles[c / 3][c % 3] = root_vertex[r];
    }
    if (split)
      repairs_.push_back("split " + count_text(split, "non-manifold vertex", "non-manifold vertices") + " into " +
                         std::to_string(split + copies) + " manifold ones");
  }

  // Step 10.
  void drop_tiny_components() {
    const int nt = static_cast<int>(m_.triangles.size());
    const std::vector<int>& partner = partner_; // still valid: splitting keeps manifold pairs
    std::vector<int> parent(nt);
    std::iota(parent.begin(), parent.end(), 0);
    for (int c = 0; c < 3 * nt; ++c)
      if (partner[c] >= 0) unite(parent, c / 3, partner[c] / 3);
    std::vector<int> size(nt, 0);
    for (int t = 0; t < nt; ++t) ++size[find_root(parent, t)];
    int largest = -1;
    for (int t = 0; t < nt; ++t)
      if (parent[t] == t && (largest < 0 || size[t] > size[largest])) largest = t;
    const double limit_fraction = options_.tiny_component_fraction * nt;
    long long dropped_components = 0, dropped_triangles = 0;
    std::vector<char> keep(nt, 1);
    for (int t = 0; t < nt; ++t) {
      const int r = find_root(parent, t);
      if (r == largest) continue;
      if (size[r] < limit_fraction && size[r] < options_.min_component_triangles) {
        keep[t] = 0;
        ++dropped_triangles;
        if (r == t) ++dropped_components;
      }
    }
    if (!dropped_triangles) return;
    keep_triangles(keep);
    const std::string msg = "dropped " + count_text(dropped_components, "tiny component", "tiny components") + " (" +
                            count_text(dropped_triangles, "triangle", "triangles") + ")";
    repairs_.push_back(msg);
    log_message(options_.log, LogLevel::warning, file_ + ": " + msg);
  }

  // Step 11.
  void drop_unreferenced() {
    const int nv = static_cast<int>(m_.positions.size());
    std::vector<int> map(nv, -1);
    for (const auto& tri : m_.triangles)
      for (int v : tri) map[v] = 0;
    int n_new = 0;
    for (int v = 0; v < nv; ++v)
      if (map[v] == 0) map[v] = n_new++;
    if (n_new == nv) return;
    remap_vertices(map, n_new);
    repairs_.push_back("dropped " + count_text(nv - n_new, "unreferenced vertex", "unreferenced vertices"));
  }

  // After step 11: unit normals; zero / non-finite ones become the geometric vertex normal; the
  // normals of a connected component whose normals mostly point against its faces (the sum of the
  // dot products with the geometric vertex normals is negative) are negated, so that they agree
  // with the orientation chosen in step 8 (e.g. a file whose winding was inverted and repaired).
  void finish_normals() {
    if (m_.normals.empty()) return;
    const int nv = static_cast<int>(m_.positions.size());
    const std::vector<Vec3> geometric = vertex_normals(m_);
    long long replaced = 0;
    for (int v = 0; v < nv; ++v) {
      const Vec3 n = m_.normals[v].cast<double>();
      const double len = n.norm();
      if (len > 0 && std::isfinite(len)) {
        m_.normals[v] = (n / len).cast<float>();
      } else {
        m_.normals[v] = geometric[v].cast<float>();
        ++replaced;
      }
    }
    std::vector<int> parent(nv);
    std::iota(parent.begin(), parent.end(), 0);
    for (const auto& tri : m_.triangles) {
      unite(parent, tri[0], tri[1]);
      unite(parent, tri[0], tri[2]);
    }
    std::vector<double> agreement(nv, 0.0);
    for (int v = 0; v < nv; ++v) agreement[find_root(parent, v)] += m_.normals[v].cast<double>().dot(geometric[v]);
    long long negated = 0;
    for (int v = 0; v < nv; ++v)
      if (parent[v] == v && agreement[v] < 0) ++negated;
    if (negated)
      for (int v = 0; v < nv; ++v)
        if (agreement[find_root(parent, v)] < 0) m_.normals[v] = -m_.normals[v];
    if (replaced)
      repairs_.push_back("replaced " + count_text(replaced, "invalid vertex normal", "invalid vertex normals") +
                         " (zero length or not finite) by geometric ones");
    if (negated)
      repairs_.push_back("negated the vertex normals of " + count_text(negated, "component", "components") +
                         " to agree with the orientation of their triangles");
  }

  //! Independent check of the invariant with OpenMesh, whose add_face refuses complex edges and
  //! vertices.
  void check_with_openmesh() const {
    using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;
    OMesh om;
    om.reserve(m_.positions.size(), 3 * m_.triangles.size(), m_.triangles.size());
    std::vector<OMesh::VertexHandle> vh(m_.positions.size());
    for (std::size_t v = 0; v < m_.positions.size(); ++v) vh[v] = om.add_vertex(OMesh::Point(0, 0, 0));
    for (std::size_t t = 0; t < m_.triangles.size(); ++t) {
      const auto& tri = m_.triangles[t];
      if (!om.add_face(vh[tri[0]], vh[tri[1]], vh[tri[2]]).is_valid())
        throw ProcessingError(file_ + ": internal error: repaired mesh is not manifold at triangle " + std::to_string(t));
    }
  }

  TriangleMesh m_;
  const std::string& file_;
  const ValidateOptions& options_;
  std::vector<std::string> repairs_;
  std::vector<int> partner_; //!< corner partners after make_manifold_and_orient()
  double diagonal_ = 0;
  Vec3 box_min_ = Vec3::Zero();
};

} // namespace

ValidateResult validate_mesh(TriangleMesh mesh, const std::string& file, const ValidateOptions& options) {
  return Validator(std::move(mesh), file, options).run();
}

} // namespace quadparam
