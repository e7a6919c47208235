// Shared helpers of the Python bindings (python/src/*.cc): argument checks
// that raise TypeError / ValueError naming the argument, numpy views and
// conversions, and the holder types the two binding units share.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "robohop/core/map.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/planning/planner.h"
#include "robohop/queries/text_encoder.h"

namespace robohop::python {

namespace py = pybind11;

// Maps are shared by Python objects (planners, navigators, numpy views);
// the one thing Python changes in a map is its CLIP vectors (Map.set_clip).
using MapPtr = std::shared_ptr<TopologicalMap>;

// Guards every map's `clip`: Map.set_clip replaces it holding the GIL and
// this lock exclusively; code that reads it with the GIL released (queries,
// Map.save) holds the lock shared. Taken only with the GIL released, and no
// Python runs while it is held (encoders are called before), so it cannot
// deadlock with the GIL.
std::shared_mutex& ClipMutex();

// One bound object's calls that use its mutable state with the GIL released
// (a FrameProcessor's workspace, a builder's frames, a renderer), run one at
// a time: Python threads sharing the object wait, they never race (issue 24:
// FelzenszwalbLabels' workspace crashed under two threads). Hold waits for
// the lock with the GIL released (the holder may need the GIL back to
// finish: taking the lock while holding the GIL could deadlock), and a call
// made from inside the object's own call on the same thread (a callback)
// raises RuntimeError instead of deadlocking.
class ObjectLock {
 public:
  class Hold {
   public:
    Hold(ObjectLock& lock, const char* what);  // the GIL held; `what` names the object in errors
    ~Hold();
    Hold(const Hold&) = delete;
    Hold& operator=(const Hold&) = delete;

   private:
    ObjectLock& lock_;
  };

 private:
  std::mutex mutex_;
  std::atomic<std::thread::id> owner_{};
};

// For objects that are one sequence's state and documented as not
// thread-safe (robohop.Navigator: one episode): a call while another call on
// the same object is in flight (another thread's, or a callback's) raises
// RuntimeError naming the object and the rule instead of racing. Taken and
// released with the GIL held (it is the GIL that orders the flag).
class ExclusiveUse {
 public:
  class Hold {
   public:
    Hold(ExclusiveUse& use, const char* what);
    ~Hold() { use_.busy_ = false; }
    Hold(const Hold&) = delete;
    Hold& operator=(const Hold&) = delete;

   private:
    ExclusiveUse& use_;
  };

 private:
  bool busy_ = false;
};

// A robohop.Planner: the map it plans on and the library's planner.
struct PyPlanner {
  MapPtr map;
  std::unique_ptr<Planner> planner;
  PlanMode mode;
};

// robohop.TextEncoder: a Python callable as the text side of CLIP queries.
// Not batched: called once per text with a str, returning a (D,) or (1, D)
// float array; batched: called with a list[str], returning (N, D). Anything
// numpy.asarray converts is accepted (a CPU torch tensor too). Encode needs
// the GIL (it takes it); the callable's exceptions propagate unchanged.
class PyTextEncoder : public TextEncoder {
 public:
  PyTextEncoder(py::object fn, bool batched) : fn_(std::move(fn)), batched_(batched) {}
  Matrix Encode(const std::vector<std::string>& texts) override;  // rows l2-normalized
  int Dim() const override { return dim_; }  // 0 until the first call
  bool batched() const { return batched_; }
  const py::object& fn() const { return fn_; }

 private:
  Matrix Rows(const py::handle& result, std::size_t texts);
  py::object fn_;
  bool batched_;
  int dim_ = 0;
};

// The `encoder` argument: a robohop.TextEncoder, or any callable (wrapped,
// not batched). TypeError otherwise.
std::shared_ptr<PyTextEncoder> EncoderArg(const py::handle& obj, const char* name);

// Embeddings computed before a library call, served to it as a TextEncoder
// (so the call runs with the GIL released and no Python under ClipMutex).
class PreparedEncoder : public TextEncoder {
 public:
  PreparedEncoder(std::vector<std::string> texts, Matrix rows) : texts_(std::move(texts)), rows_(std::move(rows)) {}
  Matrix Encode(const std::vector<std::string>& texts) override;
  int Dim() const override { return static_cast<int>(rows_.cols()); }

 private:
  std::vector<std::string> texts_;
  Matrix rows_;
};

// Checks (GIL held) that `map` has CLIP vectors (robohop.Error) of
// dimension `dim` (ValueError naming `name`).
void CheckClipDim(const TopologicalMap& map, long dim, const char* name);

// An optional (N,) bool array of nodes to leave out; empty when None.
// TypeError for another dtype, ValueError for another shape.
std::vector<bool> ExcludeArg(const py::handle& obj, const char* name, std::size_t num_nodes);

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

// Module parts, defined in bind_map.cc, bind_nav.cc, bind_query.cc, bind_bench.cc.
void BindMap(py::module_& m);
void BindNavigation(py::module_& m);
void BindQueries(py::module_& m);
void BindBench(py::module_& m);
void BindSessions(py::module_& m);  // bind_sessions.cc: merge

}  // namespace robohop::python
