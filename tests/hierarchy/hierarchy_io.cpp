// hierarchy.qph: round trip (bit-identical levels, domain kept) and rejection of truncated,
// corrupted and lying files without unbounded allocation.
#include "quadparam/hierarchy/build_hierarchy.h"
#include "quadparam/hierarchy/hierarchy_io.h"

#include "test_common.h"
#include "test_domains.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>

using namespace quadparam;

namespace {

struct Fixture {
  TriangleMesh input = qptest::make_open_cylinder(64, 16, 0.5, 1.0);
  Domain domain = qptest::cylinder_domain(8, 64, 0.5, 1.0);
  Hierarchy h;
  Fixture() {
    const SurfaceQuery q(input);
    h = build_hierarchy(input, q, domain);
  }
};

// Re-seals a modified buffer with a valid checksum (FNV-1a 64 over all but the last 8 bytes).
void reseal(std::vector<std::uint8_t>& b) {
  std::uint64_t x = 1469598103934665603ull;
  for (std::size_t i = 0; i + 8 < b.size() + 0 && i < b.size() - 8; ++i) {
    x ^= b[i];
    x *= 1099511628211ull;
  }
  std::memcpy(b.data() + b.size() - 8, &x, 8);
}

void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, 4); }

} // namespace

TEST_CASE("a hierarchy and its domain survive the qph round trip", "[hierarchy]") {
  const Fixture fx;
  const auto dir = qptest::temp_dir("qph");
  write_hierarchy(dir / "hierarchy.qph", fx.h, &fx.domain);
  const HierarchyFile f = read_hierarchy(dir / "hierarchy.qph");
  REQUIRE(f.hierarchy.n_levels() == fx.h.n_levels());
  for (int k = 0; k < fx.h.n_levels(); ++k) {
    CHECK(f.hierarchy.levels[k].positions == fx.h.levels[k].positions);
    CHECK(f.hierarchy.levels[k].face_vertices == fx.h.levels[k].face_vertices);
    CHECK(f.hierarchy.levels[k].sharp_edges == fx.h.levels[k].sharp_edges);
    CHECK(f.hierarchy.details[k] == fx.h.details[k]);
    CHECK(f.hierarchy.face_base[k] == fx.h.face_base[k]);
    CHECK(f.hierarchy.face_parent[k] == fx.h.face_parent[k]);
  }
  REQUIRE(f.has_domain);
  CHECK(f.domain.base.positions == fx.domain.base.positions);
  CHECK(f.domain.base.sharp_edges == fx.domain.base.sharp_edges);
  REQUIRE(f.domain.base_curves.size() == fx.domain.base_curves.size());
  for (std::size_t i = 0; i < f.domain.base_curves.size(); ++i) {
    CHECK(f.domain.base_curves[i].ends == fx.domain.base_curves[i].ends);
    CHECK(f.domain.base_curves[i].points == fx.domain.base_curves[i].points);
  }
  const HierarchyFile g = decode_hierarchy(encode_hierarchy(fx.h, nullptr), "mem");
  CHECK_FALSE(g.has_domain);
  CHECK(g.hierarchy.finest().positions == fx.h.finest().positions);
}

TEST_CASE("a qph written with an offset reads back in the offset frame", "[hierarchy]") {
  const Fixture fx;
  const Vec3 offset(300000, -5000000, 40.5);
  const HierarchyFile f = decode_hierarchy(encode_hierarchy(fx.h, &fx.domain, offset), "mem");
  REQUIRE(f.hierarchy.n_levels() == fx.h.n_levels());
  for (int k = 0; k < fx.h.n_levels(); ++k) {
    REQUIRE(f.hierarchy.levels[k].positions.size() == fx.h.levels[k].positions.size());
    double worst = 0;
    for (std::size_t v = 0; v < fx.h.levels[k].positions.size(); ++v)
      worst = std::max(worst, (f.hierarchy.levels[k].positions[v] - offset - fx.h.levels[k].positions[v]).norm());
    INFO("level " << k);
    CHECK(worst < 1e-8); // subdivision commutes with translation, to rounding at 5e6
    CHECK(f.hierarchy.details[k] == fx.h.details[k]);
  }
  REQUIRE(f.has_domain);
  for (std::size_t v = 0; v < fx.domain.base.positions.size(); ++v)
    CHECK(f.domain.base.positions[v] == fx.domain.base.positions[v] + offset);
  for (std::size_t v = 0; v < fx.domain.coarse.positions.size(); ++v)
    CHECK(f.domain.coarse.positions[v] == fx.domain.coarse.positions[v] + offset);
  for (std::size_t i = 0; i < fx.domain.base_curves.size(); ++i)
    for (std::size_t j = 0; j < fx.domain.base_curves[i].points.size(); ++j)
      CHECK(f.domain.base_curves[i].points[j] == fx.domain.base_curves[i].points[j] + offset);
}

TEST_CASE("truncated, corrupted and lying qph files are rejected", "[hierarchy]") {
  const Fixture fx;
  const std::vector<std::uint8_t> good = encode_hierarchy(fx.h, &fx.domain);
  // every truncation
  for (std::size_t n = 0; n < good.size(); n += std::max<std::size_t>(1, good.size() / 97)) {
    const std::vector<std::uint8_t> cut(good.begin(), good.begin() + static_cast<long>(n));
    CHECK_THROWS_AS(decode_hierarchy(cut, "cut.qph"), InputError);
  }
  // a flipped byte is caught by the checksum
  std::vector<std::uint8_t> bad = good;
  bad[100] ^= 0x40;
  CHECK_THROWS_AS(decode_hierarchy(bad, "flip.qph"), InputError);
  // lying counts with a valid checksum: vertex count of levels[0] (offset 16), level count, detail count
  bad = good;
  put_u32(bad, 16, 0x7fffffffu);
  reseal(bad);
  CHECK_THROWS_AS(decode_hierarchy(bad, "lie.qph"), InputError);
  bad = good;
  put_u32(bad, 12, 10u); // more levels than the details hold
  reseal(bad);
  CHECK_THROWS_AS(decode_hierarchy(bad, "levels.qph"), InputError);
  bad = good;
  put_u32(bad, 4, 2u);
  reseal(bad);
  CHECK_THROWS_WITH(decode_hierarchy(bad, "version.qph"), Catch::Contains("version"));
  bad = good;
  bad[0] = 'X';
  CHECK_THROWS_WITH(decode_hierarchy(bad, "magic.qph"), Catch::Contains("magic"));
  // detail count of level 1 set to a lie (it follows the base mesh block)
  const std::size_t nv = fx.h.levels[0].positions.size(), nf = fx.h.levels[0].n_faces();
  const std::size_t nfv = fx.h.levels[0].face_vertices.size(), nse = fx.h.levels[0].sharp_edges.size();
  const std::size_t nsv = fx.h.levels[0].sharp_vertices.size();
  const std::size_t at = 16 + 20 + nv * 24 + nf * 4 + nfv * 4 + nse * 8 + nsv * 4;
  std::uint32_t count;
  std::memcpy(&count, good.data() + at, 4);
  REQUIRE(count == static_cast<std::uint32_t>(fx.h.levels[1].n_vertices()));
  bad = good;
  put_u32(bad, at, 0xfffffff0u);
  reseal(bad);
  CHECK_THROWS_AS(decode_hierarchy(bad, "details.qph"), InputError);
  CHECK_THROWS_AS(read_hierarchy(qptest::temp_dir("qph_missing") / "none.qph"), InputError);
}

namespace {

// The fixture's hierarchy with every third finest face turned to start at its corner 1, as
// build_hierarchy() turns the faces whose other diagonal faces the input.
Hierarchy with_turned_faces(Hierarchy h) {
  PolyMesh& m = h.levels.back();
  h.finest_fan_start.assign(m.n_faces(), 0);
  for (int f = 0; f < m.n_faces(); f += 3) {
    h.finest_fan_start[f] = 1;
    auto first = m.face_vertices.begin() + m.face_offsets[f];
    std::rotate(first, first + 1, first + m.face_size(f));
  }
  return h;
}

} // namespace

TEST_CASE("turned finest faces survive the qph round trip and a lying turned list is rejected", "[hierarchy]") {
  const Fixture fx;
  REQUIRE(fx.h.n_levels() >= 2);
  const Hierarchy h = with_turned_faces(fx.h);
  const std::vector<std::uint8_t> bytes = encode_hierarchy(h, &fx.domain);
  CHECK(bytes != encode_hierarchy(fx.h, &fx.domain));
  const HierarchyFile f = decode_hierarchy(bytes, "turned.qph");
  CHECK(f.hierarchy.finest_fan_start == h.finest_fan_start);
  for (int k = 0; k < h.n_levels(); ++k) {
    CHECK(f.hierarchy.levels[k].face_vertices == h.levels[k].face_vertices);
    CHECK(f.hierarchy.levels[k].positions == h.levels[k].positions);
  }
  // the turned list is the last section: its last index (before the 8-byte checksum) beyond the
  // finest level's faces, or out of order
  std::vector<std::uint8_t> bad = bytes;
  put_u32(bad, bad.size() - 12, static_cast<std::uint32_t>(h.finest().n_faces()));
  reseal(bad);
  CHECK_THROWS_WITH(decode_hierarchy(bad, "beyond.qph"), Catch::Contains("turned face"));
  bad = bytes;
  put_u32(bad, bad.size() - 12, 0u);
  reseal(bad);
  CHECK_THROWS_WITH(decode_hierarchy(bad, "order.qph"), Catch::Contains("turned face"));
  // a fan start of a face other than 0 or 1 is not written
  Hierarchy wrong = h;
  wrong.finest_fan_start[1] = 2;
  CHECK_THROWS_AS(encode_hierarchy(wrong, nullptr), std::invalid_argument);
}
