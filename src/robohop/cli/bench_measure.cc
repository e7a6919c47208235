#include "robohop/cli/bench_measure.h"

#include <sys/resource.h>
#include <malloc.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>

namespace robohop::cli::internal {

double ThreadCpuSeconds() {
  timespec t{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0) return 0;
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double CurrentRssBytes() {
  std::ifstream statm("/proc/self/statm");
  long long pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return 0;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

double PeakRssBytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) * 1024.0;  // kB
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

bool ResetPeakRss() {
  std::FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (f == nullptr) return false;
  const bool ok = std::fputs("5", f) >= 0;
  return std::fclose(f) == 0 && ok;
}

void TrimHeap() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

std::size_t MapMemoryBytes(const TopologicalMap& map) {
  std::size_t bytes = sizeof(TopologicalMap);
  bytes += map.frames.capacity() * sizeof(Frame);
  for (const Frame& f : map.frames) bytes += f.source_path.capacity() > 15 ? f.source_path.capacity() : 0;
  bytes += map.nodes.capacity() * sizeof(Node);
  bytes += map.segments.capacity() * sizeof(Segment);
  for (const Segment& s : map.segments) bytes += s.mask.counts.capacity() * sizeof(std::uint32_t);
  bytes += static_cast<std::size_t>(map.descriptors.size()) * sizeof(float);
  if (map.clip) bytes += static_cast<std::size_t>(map.clip->size()) * sizeof(float);
  bytes += map.edges.capacity() * sizeof(Edge);
  bytes += map.descriptor_name.capacity() + map.build_options_json.capacity();
  return bytes;
}

RleMask EllipseMask(int height, int width, float cx, float cy, float ax, float ay) {
  RleMask m;
  m.height = height;
  m.width = width;
  std::uint64_t pos = 0;  // column-major pixel index where the current run of zeros starts
  const int x0 = std::max(0, static_cast<int>(std::ceil(cx - ax)));
  const int x1 = std::min(width - 1, static_cast<int>(std::floor(cx + ax)));
  for (int x = x0; x <= x1; ++x) {
    const float u = (static_cast<float>(x) - cx) / ax;
    const float h = ay * std::sqrt(std::max(0.f, 1.f - u * u));
    const int y0 = std::max(0, static_cast<int>(std::ceil(cy - h)));
    const int y1 = std::min(height - 1, static_cast<int>(std::floor(cy + h)));
    if (y1 < y0) continue;
    const std::uint64_t start = static_cast<std::uint64_t>(x) * height + y0;
    const std::uint64_t run = static_cast<std::uint64_t>(y1 - y0 + 1);
    if (!m.counts.empty() && start == pos && m.counts.size() % 2 == 0) {
      m.counts.back() += static_cast<std::uint32_t>(run);  // continues the previous ones run
    } else {
      m.counts.push_back(static_cast<std::uint32_t>(start - pos));
      m.counts.push_back(static_cast<std::uint32_t>(run));
    }
    pos = start + run;
  }
  const std::uint64_t total = static_cast<std::uint64_t>(height) * width;
  if (m.counts.empty() || pos < total) m.counts.push_back(static_cast<std::uint32_t>(total - pos));
  return m;
}

}  // namespace robohop::cli::internal
