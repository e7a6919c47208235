// Reading and writing images with errors that name the file.
//
// JPEG, PNG, WebP and TIFF are decoded here with libjpeg-turbo, libpng,
// libwebp and libtiff directly (OpenCV's imgcodecs pulls GDAL, HDF5 and a
// hundred more libraries into every process: see docs/MODULES.md). Other
// formats (BMP, PPM/PGM) go through the OpenCV I/O plugin
// (librobohop_opencv_io.so), loaded on first use. Every decoder checks the
// declared size against kMaxImagePixels before allocating.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop {

// Largest image accepted, in pixels (width x height): 2^28 (16384 x 16384).
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 28;

// Expands inputs into an ordered list of image files: a directory gives its
// image files (by extension: jpg jpeg png bmp tif tiff webp ppm pgm) sorted
// by name; a file is taken as is. Throws robohop::Error for a missing path or
// a directory with no images.
std::vector<std::string> ListImages(const std::vector<std::string>& inputs);

// Throws robohop::Error "<what>: no such file" / "is a directory, not a
// file" / "is a character device, not a file" (block device, FIFO, socket)
// unless `path` is (or links to) a regular file. `what` names the input as
// the user gave it ("--bag drive.bag").
void RequireRegularFile(const std::string& path, const std::string& what);

// Whether `path` has an image file extension ListImages accepts
// (case-insensitive).
bool HasImageExtension(const std::string& path);

// Reads a BGR 8-bit image (CV_8UC3; grey images are expanded, alpha is
// dropped, 16-bit samples keep their high byte, as cv::imread(IMREAD_COLOR)
// does). Throws robohop::Error naming the file when it cannot be read or
// decoded, is corrupt or truncated, or is larger than kMaxImagePixels.
cv::Mat ReadImage(const std::string& path);

// A raw pixel buffer (a ROS sensor_msgs/Image) to BGR 8-bit: encodings
// bgr8, rgb8, bgra8, rgba8, mono8, 8UC1, 8UC3, mono16 and 16UC1 (high byte
// kept); `step` bytes per row. Throws robohop::Error naming `what` with the
// encoding, or the sizes when the buffer is too small.
cv::Mat RawImageToBgr(const std::string& encoding, std::uint32_t width, std::uint32_t height, std::size_t step,
                      const std::uint8_t* data, std::size_t size, const std::string& what);

// Reads an image as stored: 8- or 16-bit, 1 (grey), 3 (BGR) or 4 (BGRA)
// channels, as cv::imread(IMREAD_UNCHANGED) does, for PNG; other formats as
// ReadImage. Throws like ReadImage.
cv::Mat ReadImageUnchanged(const std::string& path);

// Decodes a JPEG, PNG or WebP image held in memory (an upload, a ROS
// CompressedImage) to BGR 8-bit (CV_8UC3) like ReadImage; `what` names it in
// messages. Throws robohop::Error for other formats, empty or corrupt data,
// or more than `max_pixels` (<= kMaxImagePixels) pixels, checked from the
// header before the pixels are allocated.
cv::Mat DecodeImage(const std::vector<std::uint8_t>& bytes, const std::string& what,
                    std::uint64_t max_pixels = kMaxImagePixels);

// PNG bytes of a CV_8UC1/3/4 (grey, BGR, BGRA) or CV_16UC1 image. Throws
// robohop::Error for other types or an empty image.
std::vector<std::uint8_t> EncodePng(const cv::Mat& image);

// Writes `image` atomically (a temporary file renamed over `path`, so a
// failed or interrupted write never leaves a truncated file) as PNG (any
// type EncodePng takes) or, for a .jpg/.jpeg path, as JPEG (CV_8UC1/3,
// quality 95). `what` names the option or purpose in messages (e.g.
// "--record"). Throws robohop::Error naming the file on any failure.
void WriteImage(const std::string& path, const cv::Mat& image, const std::string& what = "image");

}  // namespace robohop
