// The one atomic-file writer: a file written under a unique temporary name
// beside `path` and renamed over `path` by Commit(), so a reader sees the
// old file or the whole new one, never a part. Uncommitted (an exception,
// an early return), the temporary file is removed.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace robohop {

class AtomicFile {
 public:
  // Creates `path`.partial-XXXXXX beside `path`. Throws robohop::Error
  // naming the file when it cannot.
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Throw robohop::Error naming the file on any I/O failure (a full disk
  // included).
  void Write(const void* data, std::size_t n);
  void Write(const std::string& s) { Write(s.data(), s.size()); }
  std::uint64_t Position() const { return position_; }
  // Flushes, closes and renames over `path`.
  void Commit();
  const std::string& path() const { return path_; }
  const std::string& partial_path() const { return partial_; }

 private:
  std::string path_, partial_;
  std::FILE* file_ = nullptr;
  std::uint64_t position_ = 0;
};

}  // namespace robohop
