#pragma once
// The bit mixer the mesh's hash tables share (welding, duplicate triangles, the
// self-intersection grid): the finaliser of MurmurHash3 (Appleby), which spreads every
// input bit over the whole word.

#include <cstdint>

namespace rolypoly::mesh::detail {

inline std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  h ^= h >> 33;
  return h;
}

}  // namespace rolypoly::mesh::detail
