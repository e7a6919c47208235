#include "robohop/core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace robohop {

ProgressBar::ProgressBar(std::string label, std::size_t total, int enabled)
    : label_(std::move(label)), total_(total),
      enabled_(enabled < 0 ? isatty(fileno(stderr)) != 0 : enabled != 0) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(std::size_t done) {
  if (!enabled_ || finished_ || total_ == 0) return;
  const int permille = static_cast<int>(1000 * done / total_);
  if (permille == last_permille_) return;
  last_permille_ = permille;
  const int width = 30, filled = permille * width / 1000;
  std::fprintf(stderr, "\r%s [", label_.c_str());
  for (int i = 0; i < width; ++i) std::fputc(i < filled ? '#' : '.', stderr);
  std::fprintf(stderr, "] %zu/%zu", done, total_);
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  if (enabled_ && !finished_ && last_permille_ >= 0) std::fputc('\n', stderr);
  finished_ = true;
}

ProgressCallback ProgressBar::Callback() {
  return [this](std::size_t done, std::size_t) { Update(done); return true; };
}

}  // namespace robohop
