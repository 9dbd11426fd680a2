#pragma once
// FNV-1a, 64 bits (Fowler, Noll, Vo): a fast, stable, non-cryptographic hash of bytes, for
// telling files and records apart ("has this G-code changed", "is this the same design").
// Not for hash tables (mesh/hash_mix.h) nor for anything an adversary may choose.

#include <cstdint>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace rolypoly {

class Fnv1a64 {
 public:
  void add(std::string_view bytes) {
    std::uint64_t h = h_;
    for (const char c : bytes) {
      h ^= static_cast<unsigned char>(c);
      h *= kPrime;
    }
    h_ = h;
  }
  std::uint64_t value() const { return h_; }
  // "fnv1a64:<16 hex digits>", the form reports and records carry.
  static std::string text(std::uint64_t h) { return fmt::format("fnv1a64:{:016x}", h); }
  std::string text() const { return text(h_); }

 private:
  static constexpr std::uint64_t kOffset = 14695981039346656037ull;
  static constexpr std::uint64_t kPrime = 1099511628211ull;
  std::uint64_t h_ = kOffset;
};

}  // namespace rolypoly
