// The viewer's static page (web/), embedded in the binary at build time by
// cmake/EmbedFiles.cmake: the page is served from these bytes only, so no
// request path reaches the file system.
#pragma once

#include <cstddef>
#include <string>

namespace robohop::server {

struct WebAsset {
  const char* path;          // "/index.html", "/viewer.js", ...
  const char* content_type;  // "text/html; charset=utf-8", ...
  const unsigned char* data;
  std::size_t size;
};

extern const WebAsset kWebAssets[];
extern const std::size_t kNumWebAssets;

// The asset served at `path` ("/" is "/index.html"), or null. Exact match
// against the embedded table. O(assets).
const WebAsset* FindWebAsset(const std::string& path);

}  // namespace robohop::server
