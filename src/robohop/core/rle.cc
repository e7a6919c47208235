#include "robohop/core/rle.h"


#include "robohop/core/error.h"

namespace robohop {

RleMask EncodeMask(const cv::Mat& mask) {
  Require(mask.type() == CV_8UC1, "EncodeMask: mask must be CV_8UC1");
  RleMask rle;
  rle.height = mask.rows;
  rle.width = mask.cols;
  bool current = false;  // runs start with zeros
  std::uint32_t run = 0;
  for (int x = 0; x < mask.cols; ++x) {
    for (int y = 0; y < mask.rows; ++y) {
      const bool on = mask.at<std::uint8_t>(y, x) != 0;
      if (on != current) {
        rle.counts.push_back(run);
        run = 0;
        current = on;
      }
      ++run;
    }
  }
  rle.counts.push_back(run);
  return rle;
}

cv::Mat DecodeMask(const RleMask& rle) {
  Require(rle.height >= 0 && rle.width >= 0,
          "DecodeMask: negative mask size " + std::to_string(rle.height) + "x" +
              std::to_string(rle.width));
  cv::Mat mask(rle.height, rle.width, CV_8UC1, cv::Scalar(0));
  std::int64_t pos = 0;
  const std::int64_t total = static_cast<std::int64_t>(rle.height) * rle.width;
  bool on = false;
  for (std::uint32_t run : rle.counts) {
    if (on) {
      for (std::int64_t p = pos; p < pos + run && p < total; ++p) {
        mask.at<std::uint8_t>(static_cast<int>(p % rle.height),
                              static_cast<int>(p / rle.height)) = 255;
      }
    }
    pos += run;
    on = !on;
  }
  return mask;
}

std::int64_t MaskArea(const RleMask& rle) {
  std::int64_t area = 0;
  for (std::size_t i = 1; i < rle.counts.size(); i += 2) area += rle.counts[i];
  return area;
}

// pycocotools rleToString: each count (delta-coded against counts[i-2] for
// i > 2) is written 5 bits at a time, with bit 0x20 meaning "more follows",
// offset by 48 into printable ASCII.
std::string CompressCounts(const std::vector<std::uint32_t>& counts) {
  std::string out;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    long long x = counts[i];
    if (i > 2) x -= static_cast<long long>(counts[i - 2]);
    bool more = true;
    while (more) {
      char c = static_cast<char>(x & 0x1f);
      x >>= 5;
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      out.push_back(static_cast<char>(c + 48));
    }
  }
  return out;
}

std::vector<std::uint32_t> DecompressCounts(const std::string& text) {
  std::vector<std::uint32_t> counts;
  std::size_t p = 0;
  while (p < text.size()) {
    long long x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      Require(p < text.size(), "RLE counts string is truncated");
      const int c = static_cast<unsigned char>(text[p]) - 48;
      Require(c >= 0 && c < 64, "RLE counts string has an invalid character");
      x |= static_cast<long long>(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      Require(k < 13, "RLE counts string has an over-long value");
      if (!more && (c & 0x10)) x |= -1LL << (5 * k);
    }
    // |x| < 2^33 before the delta is added, so the sum cannot overflow.
    Require(x > -(1LL << 33) && x < (1LL << 33), "RLE counts string has an out-of-range value");
    if (counts.size() > 2) x += counts[counts.size() - 2];
    Require(x >= 0 && x <= 0xffffffffLL,
            "RLE counts string decodes to a run outside [0, 2^32)");
    counts.push_back(static_cast<std::uint32_t>(x));
  }
  return counts;
}

void ValidateRle(const RleMask& rle, const std::string& what, const InputLimits& limits) {
  // The messages are built only for a mask that breaks a rule (maps load and
  // save millions of valid masks).
  if (rle.height <= 0 || rle.width <= 0)
    throw Error(what + ": mask size must be positive, got " + std::to_string(rle.height) + "x" +
                std::to_string(rle.width));
  if (rle.height > limits.max_mask_side || rle.width > limits.max_mask_side)
    throw Error(what + ": mask size " + std::to_string(rle.height) + "x" + std::to_string(rle.width) +
                " exceeds the limit of " + std::to_string(limits.max_mask_side) +
                " pixels per side (InputLimits.max_mask_side)");
  const std::uint64_t pixels = static_cast<std::uint64_t>(rle.height) * static_cast<std::uint64_t>(rle.width);
  if (pixels > static_cast<std::uint64_t>(limits.max_mask_pixels))
    throw Error(what + ": mask size " + std::to_string(rle.height) + "x" + std::to_string(rle.width) +
                " exceeds the limit of " + std::to_string(limits.max_mask_pixels) +
                " pixels (InputLimits.max_mask_pixels)");
  // Stops at the first excess: a huge list of huge runs cannot overflow.
  std::uint64_t sum = 0;
  for (const std::uint32_t c : rle.counts) {
    sum += c;  // sum <= pixels + 2^32 < 2^64: no overflow
    if (sum > pixels) break;
  }
  if (sum != pixels)
    throw Error(what + ": RLE counts sum to " + (sum > pixels ? "more than " : std::string()) +
                std::to_string(sum) + " but the mask has " + std::to_string(pixels) + " pixels");
}

}  // namespace robohop
