#pragma once
// Private: the usdz container (an uncompressed zip archive) of the USD writer.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace quadparam::internal {

//! One file of a zip archive.
struct ZipEntry {
  std::string name;                   //!< path inside the archive, '/' separated, no leading '/'
  std::span<const std::uint8_t> data; //!< file content (not owned)
};

//! Standard CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320) of `data`.
std::uint32_t crc32(std::span<const std::uint8_t> data);

//! A zip archive as usdz requires (usdz specification, "Zip file format"): entries in the given
//! order, stored (compression method 0), no data descriptors, no encryption, every file's data
//! starting at a multiple of 64 bytes from the start of the archive (padding in the local header's
//! extra field, id 0x1986), fixed DOS time stamps (1980-01-01 00:00) for deterministic bytes.
//! \throw ProcessingError when the archive would exceed the 4 GiB / 65535-entry zip32 limits.
std::vector<std::uint8_t> make_usdz_archive(const std::vector<ZipEntry>& entries);

//! Receives consecutive pieces of an archive.
using ByteSink = std::function<void(const std::uint8_t* data, std::size_t size)>;

//! The same archive as make_usdz_archive(), handed to `sink` piece by piece (file data is passed
//! through without copies).
//! \throw ProcessingError as make_usdz_archive().
void write_usdz_archive(const std::vector<ZipEntry>& entries, const ByteSink& sink);

} // namespace quadparam::internal
