// Loading robohop's optional shared-library plugins (the libtorch model
// backend, OpenCV's video and image-format I/O) on first use, so that a
// process pays for libtorch or GDAL only when it runs a command that needs
// them. A plugin exports one C function returning its table of entry points.
//
// Search order for file `name` (e.g. "librobohop_torch.so"):
//  1. the environment variable given (a file path), when set;
//  2. beside the executable or shared library that holds robohop's code, and
//     in its ../lib/robohop (an install prefix: bin/ and lib/robohop/);
//  3. the install prefix robohop was configured with (lib/robohop);
//  4. the build tree it was built in (build/lib/robohop).
#pragma once

#include <string>

namespace robohop {

struct PluginHandle {
  void* library = nullptr;  // dlopen handle; null when not found
  std::string path;         // the file loaded
  std::string error;        // why not: each place tried and dlerror()
};

// Loads (once per process, thread-safe; never unloaded) and returns the
// plugin. Never throws.
const PluginHandle& LoadPlugin(const std::string& name, const std::string& env_var);

// The address of `symbol` in a loaded plugin, null if absent.
void* PluginSymbol(const PluginHandle& plugin, const char* symbol);

}  // namespace robohop
