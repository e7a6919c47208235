// FNV-1a, 128 bits (the offset basis and prime of the FNV specification):
// the one hash behind the ids and checksums a map file records (storage's
// ImplicitSession id, mapping's image list checksum). Not cryptographic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace robohop {

class Fnv128 {
 public:
  void Bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= p[i];
      h_ *= kPrime;
    }
  }
  // A 64-bit integer, little-endian.
  void Int(std::uint64_t v) {
    unsigned char le[8];
    for (int i = 0; i < 8; ++i) le[i] = static_cast<unsigned char>(v >> (8 * i));
    Bytes(le, sizeof le);
  }
  // Length first: no two sequences of texts hash alike by concatenation.
  void Text(const std::string& s) {
    Int(s.size());
    Bytes(s.data(), s.size());
  }
  // 32 lower-case hex digits.
  std::string Hex() const {
    char out[33];
    std::snprintf(out, sizeof out, "%016llx%016llx", static_cast<unsigned long long>(h_ >> 64),
                  static_cast<unsigned long long>(h_ & ~std::uint64_t{0}));
    return out;
  }

 private:
  using U128 = unsigned __int128;
  static constexpr U128 kPrime = (U128{1} << 88) | 0x13B;  // 2^88 + 2^8 + 0x3b
  U128 h_ = (U128{0x6c62272e07bb0142ULL} << 64) | 0x62b821756295c58dULL;
};

}  // namespace robohop
