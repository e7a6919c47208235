#include "robohop/core/plugin.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

namespace robohop {

namespace fs = std::filesystem;

namespace {

// The file holding this function: the executable, or a shared library
// (the Python module, a ROS node's library) robohop was linked into.
std::string SelfPath() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&SelfPath), &info) != 0 && info.dli_fname != nullptr &&
      info.dli_fname[0] != '\0') {
    std::error_code ec;
    const fs::path p = fs::canonical(info.dli_fname, ec);
    if (!ec) return p.string();
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.string();
}

std::vector<std::string> Candidates(const std::string& name, const std::string& env_var) {
  std::vector<std::string> out;
  if (const char* env = std::getenv(env_var.c_str()); env != nullptr && env[0] != '\0') {
    out.push_back(env);
    return out;  // an explicit choice is the only one tried
  }
  const std::string self = SelfPath();
  if (!self.empty()) {
    const fs::path dir = fs::path(self).parent_path();
    out.push_back((dir / name).string());
    out.push_back((dir / ".." / "lib" / "robohop" / name).lexically_normal().string());
  }
#ifdef ROBOHOP_PLUGIN_INSTALL_DIR
  out.push_back((fs::path(ROBOHOP_PLUGIN_INSTALL_DIR) / name).string());
#endif
#ifdef ROBOHOP_PLUGIN_BUILD_DIR
  out.push_back((fs::path(ROBOHOP_PLUGIN_BUILD_DIR) / name).string());
#endif
  return out;
}

PluginHandle Open(const std::string& name, const std::string& env_var) {
  PluginHandle h;
  h.error = name + " was not found or did not load; tried";
  for (const std::string& path : Candidates(name, env_var)) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      h.error += "\n  " + path + " (absent)";
      continue;
    }
    dlerror();
    h.library = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (h.library != nullptr) {
      h.path = path;
      h.error.clear();
      return h;
    }
    const char* why = dlerror();
    h.error += "\n  " + path + " (" + (why ? why : "dlopen failed") + ")";
  }
  h.error += "\n(set " + env_var + "=/path/to/" + name + " to choose the file)";
  return h;
}

}  // namespace

const PluginHandle& LoadPlugin(const std::string& name, const std::string& env_var) {
  static std::mutex mu;
  static std::map<std::string, std::unique_ptr<PluginHandle>> loaded;
  std::lock_guard<std::mutex> lock(mu);
  auto& slot = loaded[name];
  if (!slot) slot = std::make_unique<PluginHandle>(Open(name, env_var));
  return *slot;
}

void* PluginSymbol(const PluginHandle& plugin, const char* symbol) {
  return plugin.library == nullptr ? nullptr : dlsym(plugin.library, symbol);
}

}  // namespace robohop
