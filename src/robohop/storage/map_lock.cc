// MapWriteLock: flock(2) on "<map>.lock". The lock file is removed on
// release; a process that opened it just before and locks it afterwards
// would hold a lock on an unlinked file, so each acquisition checks that the
// file it locked is still the one at the path, and retries otherwise.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "robohop/core/error.h"
#include "robohop/storage/map_store.h"
#include "robohop/storage/sqlite_database.h"

namespace robohop {
namespace {

using storage_internal::FileName;

// The pid recorded in the lock file, or "" when none is readable yet.
std::string HolderPid(int fd) {
  char buf[32] = {};
  const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
  std::string pid(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  for (char c : pid)
    if (c < '0' || c > '9') return "";
  return pid;
}

}  // namespace

MapWriteLock::MapWriteLock(const std::string& map_path)
    : map_path_(map_path), lock_path_(map_path + ".lock") {
  for (int attempt = 0; attempt < 20; ++attempt) {
    const int fd = open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) {
      const int err = errno;
      throw Error("cannot lock " + FileName(map_path_) + " for writing: cannot create '" +
                  lock_path_ + "': " + std::strerror(err));
    }
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string pid = err == EWOULDBLOCK ? HolderPid(fd) : "";
      close(fd);
      if (err == EWOULDBLOCK)
        throw Error(FileName(map_path_) + " is being written by another robohop process" +
                    (pid.empty() ? std::string() : " (pid " + pid + ")") + ", which holds '" +
                    lock_path_ + "'; run again when it has finished");
      throw Error("cannot lock " + FileName(map_path_) + " for writing ('" + lock_path_ +
                  "'): " + std::strerror(err));
    }
    struct stat locked {}, named {};
    if (fstat(fd, &locked) == 0 && stat(lock_path_.c_str(), &named) == 0 &&
        locked.st_dev == named.st_dev && locked.st_ino == named.st_ino) {
      fd_ = fd;
      const std::string pid = std::to_string(getpid()) + "\n";
      if (ftruncate(fd_, 0) != 0 || pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
        // The pid is for messages only; the lock itself is held.
      }
      return;
    }
    close(fd);  // released and removed by its holder meanwhile: try the new one
  }
  throw Error("cannot lock " + FileName(map_path_) + " for writing: '" + lock_path_ +
              "' keeps being replaced");
}

MapWriteLock::~MapWriteLock() {
  if (fd_ < 0) return;
  unlink(lock_path_.c_str());  // while still holding it; see the file comment
  close(fd_);
}

}  // namespace robohop
