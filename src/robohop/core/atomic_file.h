// Output files that appear whole or not at all: the project's one atomic
// file writer (exports, map files; PNG writers should use it too).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace robohop {

// A file written under a partial name unique to this writer, beside `path`
// ("<path>.partial-<pid>-<n>", created exclusively, so two writers never
// share or delete each other's), then renamed to `path` by Commit(): readers
// see the old file or the whole new one, never a half-written file. The
// partial file is removed when the object dies uncommitted. Every failure
// throws robohop::Error naming the file and the system's reason (errno as it
// was at the failing call: "No space left on device", ...).
class AtomicFile {
 public:
  // What Commit() does when `path` exists by then.
  enum class Existing {
    kReplace,  // rename over it (atomically)
    kKeep,     // refuse: Error saying `path` appeared meanwhile; it is left alone
  };
  // Throws when `path` is a directory or its folder is missing or unwritable.
  explicit AtomicFile(const std::string& path, Existing existing = Existing::kReplace);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Appends `n` bytes (buffered). Not after Commit().
  void Write(const void* data, std::size_t n);
  void Write(const std::string& s) { Write(s.data(), s.size()); }
  std::uint64_t Position() const { return position_; }
  // Flushes and fsyncs what Write() wrote, closes the partial file and
  // renames it to path() (see Existing); then fsyncs the folder. Call once.
  void Commit();

  const std::string& path() const { return path_; }
  // The partial file, created empty: for writers that fill it themselves
  // (SQLite) instead of calling Write(). They must have closed it before
  // Commit().
  const std::string& partial_path() const { return partial_; }

 private:
  std::string path_, partial_;
  Existing existing_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
  std::uint64_t position_ = 0;
};

}  // namespace robohop
