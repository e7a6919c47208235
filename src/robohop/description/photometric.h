// Photometric normalisation of an image (issue 14: illumination robustness
// of the classical descriptor, developed on synthetic changes only).
//
// Model: a change of exposure, of white balance (a colour cast) and of gamma
// maps each 8-bit channel value v_c to about (k_c v_c)^g, a per-channel gain
// k_c and one gamma g; in the log domain log v_c -> g log v_c + g log k_c, an
// affine map with a per-channel offset and a slope shared by the channels.
// Percentiles commute with monotone maps, so this normalisation
//   n_c = (log v_c - median_c) / spread,
//   spread = mean over c of (log P_high(v_c) - log P_low(v_c)),
//   out_c = 255 exp(target_log_median + target_log_spread n_c),
// undoes any such change (up to clipping, 8-bit quantization and noise):
// grey-world white balance and exposure through the medians, gamma through
// the spread. Applied as one lookup table per channel.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace robohop {

struct PhotometricNormalizationOptions {
  double low_percentile = 5;    // spread from these percentiles of each channel,
  double high_percentile = 95;  // 0 <= low < high <= 100
  // The targets: the 8-bit level each channel's median becomes, (0, 255),
  // and the mean log(P_high / P_low) after normalisation (natural log, > 0;
  // 2.4 is the median Gardens Point day image's own, an 11:1 ratio). Chosen
  // on synthetic changes of day_right frames 0-99 (README, issue 14).
  double target_median = 100;
  double target_log_spread = 2.4;
  // Added to the 8-bit value before the log, so that black and noise near it
  // do not blow up, levels, [0.5, 64].
  double dark_offset = 2;

  bool IsValid(std::string* error) const;
};

// `bgr` (CV_8UC3) normalised as above; an image whose spread is 0 (flat) is
// only white-balanced. Throws robohop::Error for invalid options or another
// image type.
cv::Mat NormalizePhotometry(const cv::Mat& bgr, const PhotometricNormalizationOptions& options = {});
// The per-channel lookup table (1x256, CV_8UC3) NormalizePhotometry applies
// to `bgr`, computed from `bgr`: cv::LUT with it normalises another view of
// the same frame (e.g. the frame at its own size) exactly as `bgr`.
cv::Mat PhotometricLut(const cv::Mat& bgr, const PhotometricNormalizationOptions& options = {});

}  // namespace robohop
