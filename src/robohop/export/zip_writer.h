// Internal to the export module: CRC-32, a writer of
// uncompressed ("stored") zip archives with ZIP64 support, and .npy headers.
// Not part of the public API.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "robohop/core/atomic_file.h"
#include "robohop/core/map.h"

namespace robohop::internal {

// CRC-32 (ISO-HDLC, the zip/zlib polynomial 0xEDB88320), continued from
// `crc` (0 to start). Slicing-by-8, O(n).
std::uint32_t Crc32(const void* data, std::size_t n, std::uint32_t crc = 0);

// Stored (method 0) zip entries, written straight through to `out`. Each
// entry is given as pieces of memory whose concatenation is its content,
// so large arrays are never copied. ZIP64 extra fields and end records are
// written when a size or offset needs them, or always with `force_zip64`.
class ZipWriter {
 public:
  struct Piece {
    const void* data;
    std::size_t size;
  };
  explicit ZipWriter(AtomicFile* out, bool force_zip64 = false)
      : out_(out), force_zip64_(force_zip64) {}
  void Add(const std::string& name, const std::vector<Piece>& pieces);
  // Writes the central directory and end records; call once, last.
  void Finish();

 private:
  struct Entry {
    std::string name;
    std::uint32_t crc = 0;
    std::uint64_t size = 0;
    std::uint64_t offset = 0;
  };
  AtomicFile* out_;
  bool force_zip64_;
  std::vector<Entry> entries_;
};

// The .npy (format 1.0) header for a little-endian C-order array of numpy
// dtype `descr` (e.g. "<f4") and `shape`, padded so that the data starts at
// a multiple of 64 bytes.
std::string NpyHeader(const std::string& descr, const std::vector<std::uint64_t>& shape);

// ExportNpz with the choice to write ZIP64 records even for small files
// (for tests).
void WriteNpz(const TopologicalMap& map, const std::string& path, bool force_zip64);

}  // namespace robohop::internal
