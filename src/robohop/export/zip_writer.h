// Internal to the export module: CRC-32 (zlib's), stored (uncompressed) zip
// archives written by libzip, and .npy headers. Not part of the public API;
// libzip and zlib stay in the .cc.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "robohop/core/atomic_file.h"
#include "robohop/core/map.h"

namespace robohop::internal {

// CRC-32 (ISO-HDLC, the zip polynomial 0xEDB88320), continued from `crc`
// (0 to start): zlib's crc32.
std::uint32_t Crc32(const void* data, std::size_t n, std::uint32_t crc = 0);

// Stored (method 0) zip entries, written by libzip into `out`'s partial
// file when Finish() is called (libzip adds ZIP64 records where a size or an
// offset needs them). Each entry is given as pieces of memory whose
// concatenation is its content; they are not copied, so they must stay
// valid until Finish() (Keep() holds a buffer that long). With
// `force_zip64`, entry sizes are not announced to libzip, which then writes
// ZIP64 local headers (small archives need none: for tests).
class ZipWriter {
 public:
  struct Piece {
    const void* data;
    std::size_t size;
  };
  explicit ZipWriter(AtomicFile* out, bool force_zip64 = false);
  ~ZipWriter();
  ZipWriter(const ZipWriter&) = delete;
  ZipWriter& operator=(const ZipWriter&) = delete;

  void Add(const std::string& name, const std::vector<Piece>& pieces);
  // `bytes` (a std::vector or std::string), kept until Finish(), as a piece.
  template <class Contiguous>
  Piece Keep(Contiguous bytes) {
    auto kept = std::make_shared<const Contiguous>(std::move(bytes));
    kept_.push_back(kept);
    return {kept->data(), kept->size() * sizeof(typename Contiguous::value_type)};
  }
  // Writes the archive (entries, central directory, end records); call once,
  // last. Throws robohop::Error naming the file on failure.
  void Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<std::shared_ptr<const void>> kept_;
};

// The .npy (format 1.0) header for a little-endian C-order array of numpy
// dtype `descr` (e.g. "<f4") and `shape`, padded so that the data starts at
// a multiple of 64 bytes.
std::string NpyHeader(const std::string& descr, const std::vector<std::uint64_t>& shape);

// ExportNpz with the choice to write ZIP64 local headers even for small
// files (for tests).
void WriteNpz(const TopologicalMap& map, const std::string& path, bool force_zip64);

}  // namespace robohop::internal
