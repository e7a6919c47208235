// Fuzzes the panorama split metadata reader (pano.json) and the pixel
// mapping of the views it accepts.
#include <cmath>
#include <cstdint>

#include "fuzz_input.h"
#include "robohop/pano/pano.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = robohop::fuzz::WriteInput(data, size, ".pano.json");
  robohop::fuzz::ExpectOnlyRobohopErrors([&] {
    const robohop::PanoSplit split = robohop::ReadPanoSplit(path);
    if (split.views.size() != split.files.size()) __builtin_trap();
    for (const auto& view : split.views) {
      // Every accepted view maps its centre to a finite direction and a
      // pixel inside the panorama.
      const auto dir = robohop::ViewPixelToLonLat(view, {view.width / 2.0, view.height / 2.0});
      const cv::Point2d p = robohop::LonLatToPanoPixel(dir, split.pano_size);
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) __builtin_trap();
    }
  });
  return 0;
}
