// usdz container: an uncompressed zip with 64-byte aligned file data, following the usdz file format
// specification (openusd.org "Usdz File Format Specification": zero compression, no encryption,
// data aligned to 64 bytes, first file the root layer) and PKWARE APPNOTE 6.3 (local file header
// 4.3.7, central directory header 4.3.12, end of central directory record 4.3.16).
#include "usdz_archive.h"

#include "quadparam/mesh/types.h"

#include <libdeflate.h>

#include <array>
#include <limits>

namespace quadparam::internal {

namespace {

constexpr std::size_t kAlignment = 64;
constexpr std::uint16_t kPaddingId = 0x1986; // extra-field id OpenUSD uses for alignment padding
constexpr std::uint16_t kDosTime = 0;        // 00:00:00
constexpr std::uint16_t kDosDate = 0x21;     // 1980-01-01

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

// zlib's CRC-32 (the zip one) from libdeflate, which folds with carry-less multiplication where the
// CPU has it (~10x a table-driven loop on the tens of megabytes of a usdz).
std::uint32_t crc32(std::span<const std::uint8_t> data) {
  return static_cast<std::uint32_t>(libdeflate_crc32(0, data.data(), data.size()));
}

std::size_t usdz_archive_bound(const std::vector<ZipEntry>& entries) {
  std::size_t total = 22;
  for (const ZipEntry& e : entries) total += 30 + 46 + 2 * e.name.size() + kAlignment + 4 + e.data.size();
  return total;
}

void write_usdz_archive(const std::vector<ZipEntry>& entries, const ByteSink& sink) {
  if (entries.size() >= 0xffff) throw ProcessingError("usdz: too many files for a zip32 archive");
  if (usdz_archive_bound(entries) > std::numeric_limits<std::uint32_t>::max())
    throw ProcessingError("usdz: archive larger than 4 GiB");

  std::size_t position = 0; // bytes emitted so far
  std::vector<std::uint8_t> out;
  auto flush = [&] {
    sink(out.data(), out.size());
    position += out.size();
    out.clear();
  };
  std::vector<Written> written;
  for (const ZipEntry& e : entries) {
    Written w;
    w.crc = crc32(e.data);
    w.size = static_cast<std::uint32_t>(e.data.size());
    w.header_offset = static_cast<std::uint32_t>(position + out.size());
    // Extra field padding so that the data starts on a 64-byte boundary; a padding field needs at
    // least its 4-byte header.
    const std::size_t data_start = position + out.size() + 30 + e.name.size();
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
    flush();
    sink(e.data.data(), e.data.size());
    position += e.data.size();
    written.push_back(w);
  }
  const auto directory_offset = static_cast<std::uint32_t>(position);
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
  const auto directory_size = static_cast<std::uint32_t>(out.size());
  put32(out, 0x06054b50u);
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<std::uint16_t>(entries.size()));
  put16(out, static_cast<std::uint16_t>(entries.size()));
  put32(out, directory_size);
  put32(out, directory_offset);
  put16(out, 0); // comment length
  flush();
}

std::vector<std::uint8_t> make_usdz_archive(const std::vector<ZipEntry>& entries) {
  std::vector<std::uint8_t> out;
  out.reserve(usdz_archive_bound(entries));
  write_usdz_archive(entries, [&](const std::uint8_t* data, std::size_t size) { out.insert(out.end(), data, data + size); });
  return out;
}

} // namespace quadparam::internal
