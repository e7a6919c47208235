// How a file-system entry that is not a regular file is named in messages.
#pragma once

#include <filesystem>

namespace robohop {

// "a directory", "a symbolic link", "a character device", "a block device",
// "a FIFO", "a socket"; nullptr for a regular file and for any other type
// (none, not_found, unknown). One wording for RequireRegularFile
// (core/image_io.h) and CheckNewMapPath (storage/map_store.h).
inline const char* FileTypeName(std::filesystem::file_type type) {
  using T = std::filesystem::file_type;
  switch (type) {
    case T::directory: return "a directory";
    case T::symlink: return "a symbolic link";
    case T::character: return "a character device";
    case T::block: return "a block device";
    case T::fifo: return "a FIFO";
    case T::socket: return "a socket";
    default: return nullptr;
  }
}

}  // namespace robohop
