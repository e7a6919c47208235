// Progress reporting for long jobs: a bar on a terminal (stderr is a TTY),
// nothing when piped. A callback type lets library code report and cancel.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace robohop {

// Called with (done, total); returns false to cancel the job.
using ProgressCallback = std::function<bool(std::size_t done, std::size_t total)>;

class ProgressBar {
 public:
  // `enabled` < 0: decide from isatty(stderr); 0: off; 1: on.
  ProgressBar(std::string label, std::size_t total, int enabled = -1);
  ~ProgressBar();
  void Update(std::size_t done);
  void Finish();
  ProgressCallback Callback();

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_;
  bool finished_ = false;
  int last_permille_ = -1;
};

}  // namespace robohop
