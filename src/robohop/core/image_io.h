// Reading image sequences from disk with errors that name the file.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop {

// Expands inputs into an ordered list of image files: a directory gives its
// image files (by extension: jpg jpeg png bmp tif tiff webp ppm pgm) sorted
// by name; a file is taken as is. Throws robohop::Error for a missing path or
// a directory with no images.
std::vector<std::string> ListImages(const std::vector<std::string>& inputs);

// Whether `path` has an image file extension ListImages accepts
// (case-insensitive).
bool HasImageExtension(const std::string& path);

// Reads a BGR 8-bit image; throws robohop::Error naming the file when it
// cannot be read or decoded.
cv::Mat ReadImage(const std::string& path);

}  // namespace robohop
