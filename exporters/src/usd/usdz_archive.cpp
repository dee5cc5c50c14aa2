// usdz container: an uncompressed zip with 64-byte aligned file data, following the usdz file format
// specification (openusd.org "Usdz File Format Specification": zero compression, no encryption,
// data aligned to 64 bytes, first file the root layer) and PKWARE APPNOTE 6.3 (local file header
// 4.3.7, central directory header 4.3.12, end of central directory record 4.3.16).
#include "usdz_archive.h"

#include "quadparam/mesh/types.h"

#include <array>
#include <limits>

namespace quadparam::internal {

namespace {

constexpr std::size_t kAlignment = 64;
constexpr std::uint16_t kPaddingId = 0x1986; // extra-field id OpenUSD uses for alignment padding
constexpr std::uint16_t kDosTime = 0;        // 00:00:00
constexpr std::uint16_t kDosDate = 0x21;     // 1980-01-01

std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}

void put16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xff));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xff));
}

struct Written {
  std::uint32_t crc = 0;
  std::uint32_t size = 0;
  std::uint32_t header_offset = 0;
};

} // namespace

std::uint32_t crc32(std::span<const std::uint8_t> data) {
  static const std::array<std::uint32_t, 256> table = make_crc_table();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::uint8_t b : data) c = table[(c ^ b) & 0xffu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::vector<std::uint8_t> make_usdz_archive(const std::vector<ZipEntry>& entries) {
  if (entries.size() >= 0xffff) throw ProcessingError("usdz: too many files for a zip32 archive");
  std::size_t total = 22;
  for (const ZipEntry& e : entries) total += 30 + 46 + 2 * e.name.size() + kAlignment + 4 + e.data.size();
  if (total > std::numeric_limits<std::uint32_t>::max()) throw ProcessingError("usdz: archive larger than 4 GiB");

  std::vector<std::uint8_t> out;
  out.reserve(total);
  std::vector<Written> written;
  for (const ZipEntry& e : entries) {
    Written w;
    w.crc = crc32(e.data);
    w.size = static_cast<std::uint32_t>(e.data.size());
    w.header_offset = static_cast<std::uint32_t>(out.size());
    // Extra field padding so that the data starts on a 64-byte boundary; a padding field needs at
    // least its 4-byte header.
    const std::size_t data_start = out.size() + 30 + e.name.size();
    std::size_t pad = (kAlignment - data_start % kAlignment) % kAlignment;
    if (pad > 0 && pad < 4) pad += kAlignment;
    put32(out, 0x04034b50u);
    put16(out, 10); // version needed: 1.0 (stored)
    put16(out, 0);  // flags
    put16(out, 0);  // method: stored
    put16(out, kDosTime);
    put16(out, kDosDate);
    put32(out, w.crc);
    put32(out, w.size); // compressed size
    put32(out, w.size); // uncompressed size
    put16(out, static_cast<std::uint16_t>(e.name.size()));
    put16(out, static_cast<std::uint16_t>(pad));
    out.insert(out.end(), e.name.begin(), e.name.end());
    if (pad > 0) {
      put16(out, kPaddingId);
      put16(out, static_cast<std::uint16_t>(pad - 4));
      out.insert(out.end(), pad - 4, 0);
    }
    out.insert(out.end(), e.data.begin(), e.data.end());
    written.push_back(w);
  }
  const auto directory_offset = static_cast<std::uint32_t>(out.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const ZipEntry& e = entries[i];
    const Written& w = written[i];
    put32(out, 0x02014b50u);
    put16(out, 10); // version made by: 1.0, MS-DOS attributes
    put16(out, 10); // version needed
    put16(out, 0);
    put16(out, 0);
    put16(out, kDosTime);
    put16(out, kDosDate);
    put32(out, w.crc);
    put32(out, w.size);
    put32(out, w.size);
    put16(out, static_cast<std::uint16_t>(e.name.size()));
    put16(out, 0); // extra length
    put16(out, 0); // comment length
    put16(out, 0); // disk number start
    put16(out, 0); // internal attributes
    put32(out, 0); // external attributes
    put32(out, w.header_offset);
    out.insert(out.end(), e.name.begin(), e.name.end());
  }
  const auto directory_size = static_cast<std::uint32_t>(out.size() - directory_offset);
  put32(out, 0x06054b50u);
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<std::uint16_t>(entries.size()));
  put16(out, static_cast<std::uint16_t>(entries.size()));
  put32(out, directory_size);
  put32(out, directory_offset);
  put16(out, 0); // comment length
  return out;
}

} // namespace quadparam::internal
