#include "robohop/core/fault_point.h"

#include <signal.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace robohop {
namespace {

struct Config {
  bool enabled = false;
  std::int64_t kill_at = 0;  // 0: never
  std::int64_t stop_at = 0;  // 0: never
  int sleep_ms = 0;
  const char* count_file = nullptr;
};

std::int64_t EnvInt(const char* name, std::int64_t lo, std::int64_t hi) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return 0;
  std::int64_t x = 0;
  const char* end = v + std::strlen(v);
  const auto [ptr, ec] = std::from_chars(v, end, x);
  if (ec != std::errc() || ptr != end || x < lo || x > hi) {
    std::fprintf(stderr, "robohop: ignoring %s='%s' (expected %lld..%lld)\n", name, v,
                 static_cast<long long>(lo), static_cast<long long>(hi));
    return 0;
  }
  return x;
}

std::atomic<std::int64_t> g_count{0};

void WriteCount() {
  const char* file = std::getenv("ROBOHOP_FAULT_COUNT_FILE");
  if (file == nullptr) return;
  if (std::FILE* f = std::fopen(file, "w")) {
    std::fprintf(f, "%lld\n", static_cast<long long>(g_count.load()));
    std::fclose(f);
  }
}

const Config& GetConfig() {
  static const Config config = [] {
    Config c;
    c.kill_at = EnvInt("ROBOHOP_FAULT_KILL_AT", 1, INT64_MAX);
    c.stop_at = EnvInt("ROBOHOP_FAULT_STOP_AT", 1, INT64_MAX);
    c.sleep_ms = static_cast<int>(EnvInt("ROBOHOP_FAULT_SLEEP_MS", 0, 10000));
    c.count_file = std::getenv("ROBOHOP_FAULT_COUNT_FILE");
    c.enabled = c.kill_at > 0 || c.stop_at > 0 || c.sleep_ms > 0 || c.count_file != nullptr;
    if (c.count_file != nullptr) std::atexit(WriteCount);
    return c;
  }();
  return config;
}

}  // namespace

bool FaultInjectionEnabled() { return GetConfig().enabled; }

void FaultPoint() {
  const Config& c = GetConfig();
  if (!c.enabled) return;
  const std::int64_t n = ++g_count;
  if (c.kill_at == n) raise(SIGKILL);
  if (c.stop_at == n) raise(SIGSTOP);
  if (c.sleep_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(c.sleep_ms));
}

}  // namespace robohop
