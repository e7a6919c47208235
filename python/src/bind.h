// Shared helpers of the Python bindings (python/src/*.cc): argument checks
// that raise TypeError / ValueError naming the argument, numpy views and
// conversions, and the holder types the two binding units share.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "robohop/core/map.h"
#include "robohop/mapping/map_builder.h"

namespace robohop::python {

namespace py = pybind11;

// Maps are shared by Python objects (planners, navigators, numpy views);
// Python never mutates a map it did not build.
using MapPtr = std::shared_ptr<TopologicalMap>;

// An (H, W, 3) uint8 image as a BGR cv::Mat owning its pixels (converted
// from RGB when `rgb`). TypeError for another dtype, ValueError for another
// shape; `name` is the argument's name in the message.
cv::Mat ImageArg(const py::handle& obj, const char* name, bool rgb);

// Node ids from an int or a 1-D integer sequence/array, each in [0, num_nodes).
// TypeError for non-integers, ValueError for an empty set or an id out of range.
std::vector<NodeId> NodeIdsArg(const py::handle& obj, const char* name, std::size_t num_nodes);

// Segments from (K, H, W) bool/uint8 masks or an (H, W) integer label image
// (one segment per distinct value >= 0, in increasing order; < 0 is no
// segment), resized (nearest) to `size` when it differs. ValueError for a
// wrong shape, a size other than (height, width), or an empty mask.
std::vector<Segment> MasksArg(const py::handle& obj, const char* name, cv::Size image_size, cv::Size size);

// A (K, D) float32/float64 array as a row-normalized Matrix; K must equal
// `rows` (unless rows < 0).
Matrix DescriptorsArg(const py::handle& obj, const char* name, long rows);

// A 1-D numpy array that takes ownership of `values` (no copy).
template <typename T>
py::array_t<T> OwnedArray(std::vector<T>&& values) {
  auto* heap = new std::vector<T>(std::move(values));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(heap->size())}, {static_cast<py::ssize_t>(sizeof(T))},
                        heap->data(), owner);
}

// A copy of a dense matrix as a (rows, cols) float32 array.
py::array_t<float> MatrixCopy(const Matrix& m);

// A cv::Mat (any of 8U/32S/32F, 1 or 3 channels) copied into a numpy array.
py::array MatCopy(const cv::Mat& mat);

// nlohmann JSON text as Python objects (json.loads).
py::object JsonToPython(const std::string& text);

// Module parts, defined in bind_map.cc and bind_nav.cc.
void BindMap(py::module_& m);
void BindNavigation(py::module_& m);

}  // namespace robohop::python
