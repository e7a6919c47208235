#include "robohop/core/atomic_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "robohop/core/error.h"

namespace robohop {

namespace {

std::string Reason(int error) {
  return error == ENOSPC ? "no space left on the device" : std::strerror(error);
}

}  // namespace

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
  Require(!path.empty(), "cannot write a file with an empty name");
  std::string templ = path + ".partial-XXXXXX";
  std::vector<char> name(templ.begin(), templ.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  Require(fd >= 0, "cannot write '" + path + "': " + Reason(errno));
  partial_ = name.data();
  // mkstemp creates 0600; give the file the permissions a plain create would.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  file_ = ::fdopen(fd, "wb");
  if (file_ == nullptr) {
    const int e = errno;
    ::close(fd);
    std::error_code ignored;
    std::filesystem::remove(partial_, ignored);
    throw Error("cannot write '" + path + "': " + Reason(e));
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile() {
  if (file_ != nullptr) {
    std::fclose(file_);
    std::error_code ignored;
    std::filesystem::remove(partial_, ignored);
  }
}

void AtomicFile::Write(const void* data, std::size_t n) {
  Require(file_ != nullptr, "'" + path_ + "': write after commit");
  if (n == 0) return;
  Require(std::fwrite(data, 1, n, file_) == n, "cannot write '" + path_ + "': " + Reason(errno));
  position_ += n;
}

void AtomicFile::Commit() {
  Require(file_ != nullptr, "'" + path_ + "': committed twice");
  bool ok = std::fflush(file_) == 0;
  int e = errno;
  ok = ok && ::fsync(::fileno(file_)) == 0;
  if (ok) e = 0; else if (e == 0) e = errno;
  ok = (std::fclose(file_) == 0) && ok;
  if (!ok && e == 0) e = errno;
  file_ = nullptr;
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(partial_, ec);
    throw Error("cannot write '" + path_ + "': " + Reason(e));
  }
  std::filesystem::rename(partial_, path_, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(partial_, ignored);
    throw Error("cannot write '" + path_ + "': " + ec.message());
  }
}

}  // namespace robohop
