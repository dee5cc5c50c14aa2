#pragma once
// Key of an undirected edge between two vertex indices (>= 0) for hash maps and sorting, shared by
// the library's stages (not installed): the smaller index in the high 32 bits.
#include <cstdint>
#include <utility>

namespace quadparam::internal {

inline std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

} // namespace quadparam::internal
