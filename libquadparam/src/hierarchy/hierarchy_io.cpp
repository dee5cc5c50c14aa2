// hierarchy.qph reader and writer (format in hierarchy_io.h): domain + multiresolution details of
// §4.3, so that a hierarchy is reloaded by subdivision and synthesis without refitting. The reader
// treats the bytes as untrusted: every count is checked against the bytes left and the sizes implied
// by subdivision before anything is allocated.
#include "quadparam/hierarchy/hierarchy_io.h"

#include "quadparam/hierarchy/multires.h"

#include "hierarchy/diagonals.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <limits>
#include <unordered_set>

namespace quadparam {

namespace {

constexpr char magic[4] = {'Q', 'P', 'H', '1'};
constexpr std::uint32_t format_version = 1;
constexpr int max_levels = 10;

std::uint64_t fnv1a(std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint8_t b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
public:
  std::vector<std::uint8_t> bytes;
  void raw(const void* p, std::size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    bytes.insert(bytes.end(), c, c + n);
  }
  template <class T> void scalar(T v) {
    static_assert(std::endian::native == std::endian::little, "qph writer assumes a little-endian host");
    raw(&v, sizeof v);
  }
  void u32(std::size_t v) {
    if (v > std::numeric_limits<std::uint32_t>::max()) throw std::invalid_argument("qph: a count exceeds 2^32-1");
    scalar(static_cast<std::uint32_t>(v));
  }
  void i32(int v) { scalar(static_cast<std::int32_t>(v)); }
  void f64(double v) { scalar(v); }
  void vec3s(const std::vector<Vec3>& v) {
    for (const Vec3& p : v) f64(p.x()), f64(p.y()), f64(p.z());
  }
  // positions: with the offset added (details, which live in local frames, never are)
  void points(const std::vector<Vec3>& v, const Vec3& offset) {
    for (const Vec3& p : v) f64(p.x() + offset.x()), f64(p.y() + offset.y()), f64(p.z() + offset.z());
  }
  void polymesh(const PolyMesh& m, const Vec3& offset) {
    u32(m.positions.size());
    u32(m.n_faces());
    u32(m.face_vertices.size());
    u32(m.sharp_edges.size());
    u32(m.sharp_vertices.size());
    points(m.positions, offset);
    for (int f = 0; f < m.n_faces(); ++f) u32(m.face_size(f));
    for (int v : m.face_vertices) u32(v);
    for (const auto& e : m.sharp_edges) u32(e[0]), u32(e[1]);
    for (int v : m.sharp_vertices) u32(v);
  }
  void intvec(const std::vector<int>& v) {
    u32(v.size());
    for (int x : v) i32(x);
  }
};

class Reader {
public:
  Reader(std::span<const std::uint8_t> b, const std::string& name) : bytes_(b), name_(name) {}
  [[noreturn]] void fail(const std::string& problem) const { throw InputError(name_, problem); }
  std::size_t left() const { return bytes_.size() - pos_; }
  void need(std::uint64_t count, std::uint64_t size, const char* what) const {
    if (size != 0 && count > left() / size) fail(std::string("truncated or invalid count of ") + what);
  }
  void raw(void* p, std::size_t n) {
    if (n > left()) fail("truncated file");
    std::memcpy(p, bytes_.data() + pos_, n);
    pos_ += n;
  }
  template <class T> T scalar() {
    T v;
    raw(&v, sizeof v);
    return v;
  }
  std::uint32_t u32() { return scalar<std::uint32_t>(); }
  int i32() { return scalar<std::int32_t>(); }
  double f64() {
    const double v = scalar<double>();
    if (!std::isfinite(v)) fail("non-finite coordinate");
    return v;
  }
  std::vector<Vec3> vec3s(std::uint32_t n, const char* what) {
    need(n, 24, what);
    std::vector<Vec3> v(n);
    for (auto& p : v) {
      const double x = f64(), y = f64(), z = f64();
      p = Vec3(x, y, z);
    }
    return v;
  }
  PolyMesh polymesh(const char* what) {
    PolyMesh m;
    const std::uint32_t nv = u32(), nf = u32(), nfv = u32(), nse = u32(), nsv = u32();
    if (nv > static_cast<std::uint32_t>(std::numeric_limits<int>::max()) ||
        nfv > static_cast<std::uint32_t>(std::numeric_limits<int>::max()))
      fail(std::string("count too large in ") + what);
    need(static_cast<std::uint64_t>(nv) * 24 + static_cast<std::uint64_t>(nf) * 4 + static_cast<std::uint64_t>(nfv) * 4 +
             static_cast<std::uint64_t>(nse) * 8 + static_cast<std::uint64_t>(nsv) * 4,
         1, what);
    m.positions = vec3s(nv, what);
    m.face_offsets.assign(1, 0);
    m.face_offsets.reserve(nf + 1);
    std::uint64_t total = 0;
    for (std::uint32_t f = 0; f < nf; ++f) {
      const std::uint32_t s = u32();
      if (s < 3) fail(std::string("a face with fewer than 3 vertices in ") + what);
      total += s;
      if (total > nfv) fail(std::string("face sizes exceed the vertex index count in ") + what);
      m.face_offsets.push_back(static_cast<int>(total));
    }
    if (total != nfv) fail(std::string("face sizes do not match the vertex index count in ") + what);
    m.face_vertices.resize(nfv);
    for (auto& v : m.face_vertices) {
      const std::uint32_t x = u32();
      if (x >= nv) fail(std::string("vertex index out of range in ") + what);
      v = static_cast<int>(x);
    }
    m.sharp_edges.resize(nse);
    for (auto& e : m.sharp_edges) {
      const std::uint32_t a = u32(), b = u32();
      if (a >= nv || b >= nv || a == b) fail(std::string("sharp edge index out of range in ") + what);
      e = {static_cast<int>(a), static_cast<int>(b)};
    }
    m.sharp_vertices.resize(nsv);
    for (auto& v : m.sharp_vertices) {
      const std::uint32_t x = u32();
      if (x >= nv) fail(std::string("sharp vertex index out of range in ") + what);
      v = static_cast<int>(x);
    }
    return m;
  }
  std::vector<int> intvec(const char* what) {
    const std::uint32_t n = u32();
    need(n, 4, what);
    std::vector<int> v(n);
    for (int& x : v) x = i32();
    return v;
  }

private:
  std::span<const std::uint8_t> bytes_;
  std::string name_;
  std::size_t pos_ = 0;
};

// Vertex counts of the levels that subdividing m (n_levels - 1) times gives: V' = V + E + F,
// F' = sum of face sizes, E' = 2 E + sum of face sizes (all quads after the first step).
std::vector<std::uint64_t> level_vertex_counts(const PolyMesh& m, int n_levels) {
  std::unordered_set<std::uint64_t> edges;
  edges.reserve(m.face_vertices.size());
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      auto a = static_cast<std::uint32_t>(fv[i]), b = static_cast<std::uint32_t>(fv[(i + 1) % fv.size()]);
      if (a > b) std::swap(a, b);
      edges.insert((static_cast<std::uint64_t>(a) << 32) | b);
    }
  }
  std::vector<std::uint64_t> counts{static_cast<std::uint64_t>(m.n_vertices())};
  std::uint64_t V = m.n_vertices(), E = edges.size(), F = m.n_faces(), corners = m.face_vertices.size();
  for (int k = 1; k < n_levels; ++k) {
    const std::uint64_t V1 = V + E + F, F1 = corners, E1 = 2 * E + corners;
    V = V1, F = F1, E = E1, corners = 4 * F1;
    counts.push_back(V);
  }
  return counts;
}

// Faces of the finest level that subdividing m (n_levels - 1) times gives: the corners of m, then
// four per face each further step.
std::uint64_t level_face_count(const PolyMesh& m, int n_levels) {
  if (n_levels < 2) return static_cast<std::uint64_t>(m.n_faces());
  std::uint64_t faces = m.face_vertices.size();
  for (int k = 2; k < n_levels; ++k) faces *= 4;
  return faces;
}

} // namespace

std::vector<std::uint8_t> encode_hierarchy(const Hierarchy& h, const Domain* domain, const Vec3& offset) {
  if (h.levels.empty() || h.n_levels() > max_levels) throw std::invalid_argument("qph: the hierarchy must have 1 to 10 levels");
  Writer w;
  w.raw(magic, 4);
  w.u32(format_version);
  std::vector<int> turned;
  for (std::size_t f = 0; f < h.finest_fan_start.size(); ++f)
    if (h.finest_fan_start[f] == 1) turned.push_back(static_cast<int>(f));
    else if (h.finest_fan_start[f] != 0) throw std::invalid_argument("qph: a finest fan start other than 0 or 1");
  if (!h.finest_fan_start.empty() && (h.n_levels() < 2 || static_cast<int>(h.finest_fan_start.size()) != h.finest().n_faces()))
    throw std::invalid_argument("qph: finest_fan_start needs one entry per finest face");
  w.u32((domain ? 1u : 0u) | (turned.empty() ? 0u : 2u));
  w.u32(static_cast<std::size_t>(h.n_levels()));
  w.polymesh(h.levels[0], offset);
  for (int k = 1; k < h.n_levels(); ++k) {
    const std::size_t n = h.levels[k].positions.size();
    w.u32(n);
    if (static_cast<std::size_t>(k) < h.details.size() && h.details[k].size() == n) {
      w.vec3s(h.details[k]);
    } else if (static_cast<std::size_t>(k) < h.details.size() && !h.details[k].empty()) {
      throw std::invalid_argument("qph: details[" + std::to_string(k) + "] has the wrong size");
    } else {
      for (std::size_t i = 0; i < 3 * n; ++i) w.f64(0.0);
    }
  }
  if (domain) {
    w.polymesh(domain->coarse, offset);
    w.polymesh(domain->base, offset);
    w.intvec(domain->triangle_region);
    w.intvec(domain->triangle_base_face);
    w.intvec(domain->base_face_region);
    w.u32(domain->base_curves.size());
    for (const auto& c : domain->base_curves) {
      w.i32(c.ends[0]);
      w.i32(c.ends[1]);
      w.u32(c.points.size());
      w.points(c.points, offset);
    }
    const DomainStats& s = domain->stats;
    w.i32(s.normal_regions);
    w.i32(s.passed_shape_test ? 1 : 0);
    w.i32(s.spatial_generators);
    w.i32(s.cleanup_splits);
    w.i32(s.collapsed_edges);
    w.i32(s.triangles_after_quadrangulation);
  }
  if (!turned.empty()) w.intvec(turned);
  w.scalar<std::uint64_t>(fnv1a(w.bytes));
  return std::move(w.bytes);
}

HierarchyFile decode_hierarchy(std::span<const std::uint8_t> bytes, const std::string& name) {
  if (bytes.size() < 4 + 12 + 8 || std::memcmp(bytes.data(), magic, 4) != 0)
    throw InputError(name, "not a hierarchy file (bad magic)");
  const std::span<const std::uint8_t> body = bytes.first(bytes.size() - 8);
  std::uint64_t stored_hash;
  std::memcpy(&stored_hash, bytes.data() + body.size(), 8);
  Reader r(body, name);
  char m[4];
  r.raw(m, 4);
  const std::uint32_t version = r.u32();
  if (version != format_version) r.fail("unsupported version " + std::to_string(version));
  if (stored_hash != fnv1a(body)) r.fail("checksum mismatch (corrupt or truncated file)");
  const std::uint32_t flags = r.u32();
  if (flags > 3) r.fail("unknown flags");
  const std::uint32_t n_levels = r.u32();
  if (n_levels < 1 || n_levels > max_levels) r.fail("level count out of range");
  HierarchyFile out;
  PolyMesh base = r.polymesh("levels[0]");
  if (base.n_faces() <= 0) r.fail("levels[0] has no faces");
  const std::vector<std::uint64_t> counts = level_vertex_counts(base, static_cast<int>(n_levels));
  std::vector<std::vector<Vec3>> details(n_levels);
  for (std::uint32_t k = 1; k < n_levels; ++k) {
    const std::uint32_t n = r.u32();
    if (n != counts[k]) r.fail("details of level " + std::to_string(k) + " do not match the subdivided vertex count");
    details[k] = r.vec3s(n, "details");
  }
  if (flags & 1u) {
    out.has_domain = true;
    Domain& d = out.domain;
    d.coarse = r.polymesh("domain coarse mesh");
    d.base = r.polymesh("domain base mesh");
    d.triangle_region = r.intvec("triangle_region");
    d.triangle_base_face = r.intvec("triangle_base_face");
    d.base_face_region = r.intvec("base_face_region");
    const std::uint32_t nc = r.u32();
    r.need(nc, 12, "curves");
    d.base_curves.resize(nc);
    for (auto& c : d.base_curves) {
      c.ends[0] = r.i32();
      c.ends[1] = r.i32();
      if (c.ends[0] < 0 || c.ends[1] < 0 || c.ends[0] >= d.base.n_vertices() || c.ends[1] >= d.base.n_vertices())
        r.fail("curve end out of range");
      const std::uint32_t np = r.u32();
      c.points = r.vec3s(np, "curve points");
    }
    DomainStats& s = d.stats;
    s.normal_regions = r.i32();
    s.passed_shape_test = r.i32() != 0;
    s.spatial_generators = r.i32();
    s.cleanup_splits = r.i32();
    s.collapsed_edges = r.i32();
    s.triangles_after_quadrangulation = r.i32();
  }
  std::vector<int> turned;
  if (flags & 2u) {
    if (n_levels < 2) r.fail("turned faces on a single level");
    turned = r.intvec("turned faces");
    const std::uint64_t finest_faces = level_face_count(base, static_cast<int>(n_levels));
    for (std::size_t i = 0; i < turned.size(); ++i)
      if (turned[i] < 0 || static_cast<std::uint64_t>(turned[i]) >= finest_faces || (i > 0 && turned[i] <= turned[i - 1]))
        r.fail("turned face out of range or out of order");
  }
  if (r.left() != 0) r.fail("trailing bytes after the last section");
  try {
    out.hierarchy = subdivide_hierarchy(base, static_cast<int>(n_levels));
  } catch (const ProcessingError& e) {
    throw InputError(name, std::string("levels[0] is not a valid control mesh (") + e.what() + ")");
  }
  for (std::uint32_t k = 1; k < n_levels; ++k) {
    if (out.hierarchy.levels[k].n_vertices() != static_cast<int>(details[k].size()))
      r.fail("details of level " + std::to_string(k) + " do not match the subdivided vertex count");
    out.hierarchy.details[k] = std::move(details[k]);
  }
  synthesize(out.hierarchy);
  if (!turned.empty()) {
    Hierarchy& h = out.hierarchy;
    h.finest_fan_start.assign(h.finest().n_faces(), 0);
    for (int f : turned) h.finest_fan_start[f] = 1;
    hierarchy_detail::apply_fan_starts(h.levels.back(), h.finest_fan_start);
  }
  return out;
}

void write_hierarchy(const std::filesystem::path& path, const Hierarchy& h, const Domain* domain, const Vec3& offset) {
  const std::vector<std::uint8_t> bytes = encode_hierarchy(h, domain, offset);
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw ProcessingError("cannot write " + path.string());
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw ProcessingError("cannot write " + path.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw ProcessingError("cannot write " + path.string() + ": " + ec.message());
}

HierarchyFile read_hierarchy(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot open the file");
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path.string(), "cannot read the file size");
  if (size > (std::uint64_t(1) << 36)) throw InputError(path.string(), "file too large");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw InputError(path.string(), "cannot read the file");
  return decode_hierarchy(bytes, path.string());
}

} // namespace quadparam
