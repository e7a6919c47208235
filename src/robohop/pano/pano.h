// Panoramas split into perspective frames (RoboHop Sec. IV-B,
// "PanoContext-Living": a panorama cut into frames with a horizontal
// wrap-around, a pure-rotation traverse whose last frame is associated with
// its first). An equirectangular panorama is resampled into N pinhole views
// at yaws 360 * i / N; the inverse mapping takes frame pixels (segments,
// centroids) back onto the panorama for drawing.
//
// Conventions. Equirectangular panorama of W x H pixels, continuous pixel
// coordinates (pixel (u, v) covers [u, u+1) x [v, v+1)): x in [0, W) is the
// longitude 360 * x / W degrees (0 at the left edge, growing to the right,
// wrapping at the seam), y in [0, H) the latitude 90 - 180 * y / H degrees
// (+90 at the top). A view's optical axis points at longitude yaw and
// latitude pitch; image x grows to the right (longitude grows), y downwards.
// View pixel coordinates are continuous too (pixel centres at i + 0.5).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/fields.h"

namespace robohop {

struct LonLat {
  double lon_deg = 0;  // [0, 360) from the functions below
  double lat_deg = 0;  // [-90, 90]
};

// A pinhole view into a panorama (square pixels, principal point at the
// image centre, no roll).
struct PanoView {
  double yaw_deg = 0;    // longitude of the optical axis
  double pitch_deg = 0;  // latitude of the optical axis, up positive
  double fov_deg = 90;   // horizontal field of view, (0, 180)
  int width = 320;       // pixels
  int height = 240;      // pixels

  double FocalPx() const;  // (width / 2) / tan(fov / 2)
};

// `deg` wrapped into [0, 360).
double WrapDegrees(double deg);

// The direction seen by a view pixel. O(1).
LonLat ViewPixelToLonLat(const PanoView& view, cv::Point2d pixel);
// The view pixel that sees a direction, or nullopt when the direction is at
// or behind the view's image plane; the pixel may lie outside the image.
std::optional<cv::Point2d> LonLatToViewPixel(const PanoView& view, LonLat direction);

// Equirectangular mapping for a panorama of `pano` size (x in [0, W)).
cv::Point2d LonLatToPanoPixel(LonLat direction, cv::Size pano);
LonLat PanoPixelToLonLat(cv::Point2d pixel, cv::Size pano);

struct PanoSplitOptions {
  int frames = 12;            // number of views N
  double fov_deg = 90;        // horizontal field of view
  int width = 320;            // view width in pixels
  int height = 240;           // view height in pixels
  double pitch_deg = 0;       // up positive
  double first_yaw_deg = 0;   // yaw of view 0; view i at first + 360 i / N

  // The fields, once (core/fields.h): ranges, units, doc; the CLI's `pano`
  // flags are derived (--frames, --fov-deg alias --fov, ...).
  template <class V>
  void Describe(V& v) {
    v(frames, {.name = "frames", .range = fields::In(1, 3600), .unit = "frames",
               .doc = "number of frames N (frame i at yaw first_yaw_deg + 360 i / N)"});
    v(fov_deg, {.name = "fov_deg", .range = fields::In(1, 170), .unit = "deg",
                .doc = "horizontal field of view of each frame", .alias = "fov"});
    v(width, {.name = "width", .range = fields::In(16, 8192), .unit = "px", .doc = "frame width"});
    v(height, {.name = "height", .range = fields::In(16, 8192), .unit = "px", .doc = "frame height"});
    v(pitch_deg, {.name = "pitch_deg", .range = fields::In(-80, 80), .unit = "deg",
                  .doc = "pitch of every frame (up positive)", .alias = "pitch"});
    v(first_yaw_deg, {.name = "first_yaw_deg", .unit = "deg",
                      .doc = "yaw of frame 0 (0 = the panorama's left edge)", .alias = "first_yaw"});
  }
  // The declared ranges (CheckRanges); false with "pano option <field> must
  // be in [1, 170], got 180".
  bool IsValid(std::string* error) const;
};

// The N views of a split, view i at yaw WrapDegrees(first + 360 i / N).
// Throws robohop::Error on invalid options.
std::vector<PanoView> PanoViews(const PanoSplitOptions& options);

// Resamples a view out of an equirectangular panorama (any type cv::remap
// takes), bilinearly, wrapping around horizontally at the seam and
// clamping at the poles. Output: view.height x view.width, the panorama's
// type. Throws robohop::Error on an empty panorama. O(view pixels).
cv::Mat RenderPanoView(const cv::Mat& pano, const PanoView& view);

// For every panorama pixel (centre), the view pixel seeing it as cv::remap
// maps (CV_32F, index coordinates: pixel centre (i + 0.5) -> i), or -1 where
// the direction is behind the view. Remapping a view-sized image with
// BORDER_CONSTANT takes it onto the panorama (e.g. a segment mask with
// INTER_NEAREST). O(panorama pixels).
void PanoToViewMaps(const PanoView& view, cv::Size pano, cv::Mat* map_x, cv::Mat* map_y);

// What `robohop pano` writes beside the frames (DIR/pano.json) so that
// figures can be drawn back onto the panorama.
struct PanoSplit {
  std::string panorama;            // path of the panorama image (absolute when written by a split)
  cv::Size pano_size;              // W x H
  std::vector<PanoView> views;     // view i is frame i
  std::vector<std::string> files;  // frame file names, relative to the json's folder
};

// "frame_000.png", "frame_001.png", ... zero-padded to at least 3 digits and
// to the digits of frames - 1, so that name order is frame order.
std::string PanoFrameName(std::size_t index, std::size_t frames);

// JSON: {"panorama", "pano_width", "pano_height", "frames", "fov_deg",
// "pitch_deg", "width", "height", "views": [{"file", "yaw_deg", "pitch_deg",
// "fov_deg", "width", "height"}]}. Write throws robohop::Error naming the file
// when it cannot be written; Read when it is missing or malformed.
void WritePanoSplit(const std::string& path, const PanoSplit& split);
PanoSplit ReadPanoSplit(const std::string& path);

// Reads the panorama, renders the views of `options` and writes them as
// dir/PanoFrameName(i) PNGs plus dir/pano.json (creating dir). A dir that
// already holds image files is refused unless `overwrite`, which first
// removes its frame_*.png files. Throws robohop::Error naming the file or
// option at fault.
PanoSplit SplitPanoramaToFolder(const std::string& pano_path, const std::string& dir,
                                const PanoSplitOptions& options, bool overwrite = false);

}  // namespace robohop
