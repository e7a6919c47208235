// Internal to the cli module (and bench/bench_storage.cc): timing and memory measurement for `robohop
// bench`, a map's in-memory size, and synthetic segment masks.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <limits>
#include <vector>

#include "robohop/core/map.h"

namespace robohop::cli::internal {

// Resident memory of this process, in bytes (Linux /proc; 0 elsewhere).
double CurrentRssBytes();
// Peak resident memory since the last ResetPeakRss() (or process start).
double PeakRssBytes();
// Resets the kernel's peak-RSS mark (Linux >= 4.0, /proc/self/clear_refs);
// false when unsupported, in which case PeakRssBytes() is the process peak.
bool ResetPeakRss();
// Returns free heap memory to the kernel (glibc malloc_trim; no-op elsewhere).
void TrimHeap();
// CPU time of the calling thread, in seconds (POSIX CLOCK_THREAD_CPUTIME_ID).
double ThreadCpuSeconds();

struct Measured {
  double seconds = 0;           // fastest run (the least disturbed by other load)
  double median_seconds = 0;    // median run
  double first_seconds = 0;     // the first run (cold: fresh memory, cold caches)
  double cpu_seconds = 0;       // least thread CPU time of a run (preemption on a shared
                                // machine left out; cache and memory contention not)
  int runs = 0;                 // runs timed
  double peak_rss_delta = 0;    // bytes: peak RSS during the first run minus RSS before it
  bool peak_exact = true;       // false: the kernel peak could not be reset (a lower bound)
};

// Runs `f` once, measuring its peak memory, then again until it has run
// `min_runs` times (3 when the first run took under 1 s, 2 under `long_run`
// seconds, else 1) and `min_seconds` in total, at most `max_runs` times.
// Reports the fastest and the median run. Repeating slow operations matters
// on VMs where the first touch of fresh memory is slow (the hypervisor backs
// guest pages lazily): a second run measures the operation, not the paging.
// peer_ops.py times the Python side the same way.
template <class F>
Measured Measure(F&& f, double min_seconds, int min_runs = 3, int max_runs = 15,
                 double long_run = 60.0) {
  using Clock = std::chrono::steady_clock;
  Measured m;
  // Return freed memory first, so the RSS delta counts what `f` allocates.
  TrimHeap();
  const double before = CurrentRssBytes();
  m.peak_exact = ResetPeakRss();
  const double peak_before = m.peak_exact ? before : PeakRssBytes();
  std::vector<double> times;
  double total = 0;
  int want = min_runs;
  m.cpu_seconds = std::numeric_limits<double>::infinity();
  do {
    const double c0 = ThreadCpuSeconds();
    const auto t0 = Clock::now();
    f();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    m.cpu_seconds = std::min(m.cpu_seconds, ThreadCpuSeconds() - c0);
    if (times.empty()) {
      m.peak_rss_delta = std::max(0.0, PeakRssBytes() - peak_before);
      want = std::min(want, s < 1.0 ? 3 : s < long_run ? 2 : 1);
    }
    times.push_back(s);
    total += s;
  } while ((total < min_seconds || static_cast<int>(times.size()) < want) &&
           static_cast<int>(times.size()) < max_runs);
  m.first_seconds = times.front();
  std::sort(times.begin(), times.end());
  m.seconds = times.front();
  m.median_seconds = times[times.size() / 2];
  m.runs = static_cast<int>(times.size());
  return m;
}

// Bytes the map holds in memory: frames, nodes, segments with their RLE
// counts, descriptors, CLIP vectors, edges (capacities, not sizes). O(N).
std::size_t MapMemoryBytes(const TopologicalMap& map);

// COCO RLE (column-major) of the filled axis-aligned ellipse with centre
// (cx, cy) and semi-axes (ax, ay) pixels, clipped to height x width.
// O(width of the ellipse).
RleMask EllipseMask(int height, int width, float cx, float cy, float ax, float ay);

}  // namespace robohop::cli::internal
