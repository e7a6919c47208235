#include "robohop/core/atomic_file.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2, RENAME_NOREPLACE (glibc >= 2.28)
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "robohop/core/error.h"
#include "robohop/core/fault_point.h"

namespace robohop {
namespace fs = std::filesystem;
namespace {

std::string Quoted(const std::string& path) { return "'" + path + "'"; }

// Renames `from` to `to` without ever replacing an existing `to`: returns 0,
// or the errno (EEXIST when `to` exists).
int RenameNoReplace(const std::string& from, const std::string& to) {
#ifdef RENAME_NOREPLACE
  if (renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return errno;
#endif
  // File systems without RENAME_NOREPLACE: link() never replaces either.
  if (link(from.c_str(), to.c_str()) != 0) return errno;
  unlink(from.c_str());
  return 0;
}

void SyncFolder(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  const int fd = open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // best effort: the rename itself has happened
  fsync(fd);
  close(fd);
}

std::atomic<unsigned> g_sequence{0};

}  // namespace

AtomicFile::AtomicFile(const std::string& path, Existing existing)
    : path_(path), existing_(existing) {
  std::error_code ec;
  Require(!fs::is_directory(path, ec),
          Quoted(path) + " is a directory; cannot write a file there");
  // A fresh name per writer: pid and a per-process sequence number, retried
  // on the (unlikely) clash with a leftover of an earlier process.
  for (int attempt = 0;; ++attempt) {
    partial_ = path + ".partial-" + std::to_string(getpid()) + "-" +
               std::to_string(g_sequence.fetch_add(1));
    const int fd = open(partial_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      close(fd);
      break;
    }
    const int err = errno;
    if (err != EEXIST || attempt >= 100)
      throw Error("cannot write " + Quoted(partial_) + " (for " + Quoted(path) +
                  "): " + std::strerror(err));
  }
}

AtomicFile::~AtomicFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_) unlink(partial_.c_str());
}

void AtomicFile::Write(const void* data, std::size_t n) {
  Require(!committed_, Quoted(path_) + ": write after commit");
  if (n == 0) return;
  if (file_ == nullptr) {
    file_ = std::fopen(partial_.c_str(), "wb");
    Require(file_ != nullptr, "cannot write " + Quoted(partial_) + ": " + std::strerror(errno));
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  }
  if (std::fwrite(data, 1, n, file_) != n) {
    const int err = errno;
    throw Error("cannot write " + Quoted(partial_) + ": " + std::strerror(err));
  }
  position_ += n;
}

void AtomicFile::Commit() {
  Require(!committed_, Quoted(path_) + ": committed twice");
  if (file_ != nullptr) {
    int err = 0;
    if (std::fflush(file_) != 0 || fsync(fileno(file_)) != 0) err = errno;
    if (std::fclose(file_) != 0 && err == 0) err = errno;
    file_ = nullptr;
    if (err != 0) throw Error("cannot write " + Quoted(partial_) + ": " + std::strerror(err));
  } else {
    // Filled by another writer (or empty): make its bytes durable too.
    const int fd = open(partial_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || fsync(fd) != 0) {
      const int err = errno;
      if (fd >= 0) close(fd);
      throw Error("cannot write " + Quoted(partial_) + ": " + std::strerror(err));
    }
    close(fd);
  }
  FaultPoint();
  int err = 0;
  if (existing_ == Existing::kReplace) {
    if (std::rename(partial_.c_str(), path_.c_str()) != 0) err = errno;
  } else {
    err = RenameNoReplace(partial_, path_);
  }
  if (err == EEXIST)
    throw Error(Quoted(path_) + " appeared while it was being written; it was left as it is "
                "and the new file discarded");
  if (err != 0)
    throw Error("cannot rename " + Quoted(partial_) + " to " + Quoted(path_) + ": " +
                std::strerror(err));
  committed_ = true;
  FaultPoint();
  SyncFolder(path_);
}

}  // namespace robohop
