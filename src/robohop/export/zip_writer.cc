#include "robohop/export/zip_writer.h"

#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>

#include "robohop/core/error.h"

namespace robohop::internal {
namespace {

static_assert(std::endian::native == std::endian::little, "zip/npy output assumes little endian");

using Tables = std::array<std::array<std::uint32_t, 256>, 8>;

Tables MakeCrcTables() {
  Tables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (std::uint32_t i = 0; i < 256; ++i)
    for (int s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
  return t;
}

// Little-endian field appenders for headers.
void Put16(std::string* s, std::uint32_t v) {
  s->push_back(static_cast<char>(v & 0xFF));
  s->push_back(static_cast<char>((v >> 8) & 0xFF));
}
void Put32(std::string* s, std::uint32_t v) {
  Put16(s, v & 0xFFFF);
  Put16(s, v >> 16);
}
void Put64(std::string* s, std::uint64_t v) {
  Put32(s, static_cast<std::uint32_t>(v & 0xFFFFFFFFu));
  Put32(s, static_cast<std::uint32_t>(v >> 32));
}

constexpr std::uint32_t kMax32 = 0xFFFFFFFFu;
constexpr std::uint32_t kDosDate = (0 << 9) | (1 << 5) | 1;  // 1980-01-01, reproducible output

}  // namespace

std::uint32_t Crc32(const void* data, std::size_t n, std::uint32_t crc) {
  static const Tables t = MakeCrcTables();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  while (n >= 8) {
    std::uint32_t lo, hi;
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    lo ^= crc;
    crc = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^
          t[3][hi & 0xFF] ^ t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
    p += 8;
    n -= 8;
  }
  while (n-- > 0) crc = t[0][(crc ^ *p++) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

void ZipWriter::Add(const std::string& name, const std::vector<Piece>& pieces) {
  Require(name.size() < 0xFFFF, "zip entry name too long: " + name);
  Entry e;
  e.name = name;
  e.offset = out_->Position();
  for (const Piece& p : pieces) {
    e.crc = Crc32(p.data, p.size, e.crc);
    e.size += p.size;
  }
  const bool zip64 = force_zip64_ || e.size >= kMax32 || e.offset >= kMax32;
  std::string h;
  Put32(&h, 0x04034b50);
  Put16(&h, zip64 ? 45 : 20);  // version needed
  Put16(&h, 0);                // flags
  Put16(&h, 0);                // method: stored
  Put16(&h, 0);                // time
  Put16(&h, kDosDate);
  Put32(&h, e.crc);
  Put32(&h, zip64 ? kMax32 : static_cast<std::uint32_t>(e.size));  // compressed size
  Put32(&h, zip64 ? kMax32 : static_cast<std::uint32_t>(e.size));  // uncompressed size
  Put16(&h, static_cast<std::uint32_t>(name.size()));
  Put16(&h, zip64 ? 20 : 0);  // extra length
  h += name;
  if (zip64) {
    Put16(&h, 0x0001);
    Put16(&h, 16);
    Put64(&h, e.size);  // uncompressed
    Put64(&h, e.size);  // compressed
  }
  out_->Write(h);
  for (const Piece& p : pieces) out_->Write(p.data, p.size);
  entries_.push_back(std::move(e));
}

void ZipWriter::Finish() {
  const std::uint64_t cd_offset = out_->Position();
  std::string cd;
  for (const Entry& e : entries_) {
    const bool big_size = force_zip64_ || e.size >= kMax32;
    const bool big_offset = force_zip64_ || e.offset >= kMax32;
    std::string extra;
    if (big_size) {
      Put64(&extra, e.size);  // uncompressed
      Put64(&extra, e.size);  // compressed
    }
    if (big_offset) Put64(&extra, e.offset);
    std::string x;
    if (!extra.empty()) {
      Put16(&x, 0x0001);
      Put16(&x, static_cast<std::uint32_t>(extra.size()));
      x += extra;
    }
    const bool zip64 = !x.empty();
    Put32(&cd, 0x02014b50);
    Put16(&cd, (3 << 8) | (zip64 ? 45 : 20));  // made by: Unix, spec version
    Put16(&cd, zip64 ? 45 : 20);                // version needed
    Put16(&cd, 0);
    Put16(&cd, 0);
    Put16(&cd, 0);
    Put16(&cd, kDosDate);
    Put32(&cd, e.crc);
    Put32(&cd, big_size ? kMax32 : static_cast<std::uint32_t>(e.size));
    Put32(&cd, big_size ? kMax32 : static_cast<std::uint32_t>(e.size));
    Put16(&cd, static_cast<std::uint32_t>(e.name.size()));
    Put16(&cd, static_cast<std::uint32_t>(x.size()));
    Put16(&cd, 0);                // comment length
    Put16(&cd, 0);                // disk number start
    Put16(&cd, 0);                // internal attributes
    Put32(&cd, 0100644u << 16);   // external attributes: a regular file, rw-r--r--
    Put32(&cd, big_offset ? kMax32 : static_cast<std::uint32_t>(e.offset));
    cd += e.name;
    cd += x;
  }
  out_->Write(cd);
  const std::uint64_t cd_size = cd.size();
  const std::uint64_t count = entries_.size();
  const bool zip64_end =
      force_zip64_ || count >= 0xFFFF || cd_size >= kMax32 || cd_offset >= kMax32;
  std::string end;
  if (zip64_end) {
    const std::uint64_t record_offset = out_->Position();
    Put32(&end, 0x06064b50);
    Put64(&end, 44);  // size of the rest of this record
    Put16(&end, (3 << 8) | 45);
    Put16(&end, 45);
    Put32(&end, 0);
    Put32(&end, 0);
    Put64(&end, count);
    Put64(&end, count);
    Put64(&end, cd_size);
    Put64(&end, cd_offset);
    Put32(&end, 0x07064b50);  // locator
    Put32(&end, 0);
    Put64(&end, record_offset);
    Put32(&end, 1);
  }
  Put32(&end, 0x06054b50);
  Put16(&end, 0);
  Put16(&end, 0);
  Put16(&end, zip64_end ? 0xFFFF : static_cast<std::uint32_t>(count));
  Put16(&end, zip64_end ? 0xFFFF : static_cast<std::uint32_t>(count));
  Put32(&end, zip64_end ? kMax32 : static_cast<std::uint32_t>(cd_size));
  Put32(&end, zip64_end ? kMax32 : static_cast<std::uint32_t>(cd_offset));
  Put16(&end, 0);
  out_->Write(end);
}

std::string NpyHeader(const std::string& descr, const std::vector<std::uint64_t>& shape) {
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    dict += std::to_string(shape[i]);
    if (i + 1 < shape.size() || shape.size() == 1) dict += ",";
    if (i + 1 < shape.size()) dict += " ";
  }
  dict += "), }";
  // magic (6) + version (2) + header length (2) + dict + padding + '\n'.
  const std::size_t unpadded = 10 + dict.size() + 1;
  const std::size_t total = (unpadded + 63) / 64 * 64;
  Require(total - 10 <= 0xFFFF, "npy header too long");
  std::string out("\x93NUMPY\x01\x00", 8);
  Put16(&out, static_cast<std::uint32_t>(total - 10));
  out += dict;
  out.append(total - unpadded, ' ');
  out += '\n';
  return out;
}

}  // namespace robohop::internal
