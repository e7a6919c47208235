// The `robohop._robohop` extension: errors, argument helpers, maps, map
// building, planning and localization. Navigation and the simulator are in
// bind_nav.cc. Everything here wraps the library's public headers; nothing
// is re-implemented. Long calls release the GIL.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include <opencv2/imgproc.hpp>
#include <pybind11/stl.h>

#include "bind.h"
#include "bind_options.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/rle.h"
#include "robohop/localization/localizer.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/models/factory.h"
#include "robohop/navigation/navigator.h"
#include "robohop/planning/planner.h"
#include "robohop/report/report.h"
#include "robohop/storage/map_store.h"

namespace robohop::python {

namespace {

std::string TypeName(const py::handle& obj) { return py::str(py::type::of(obj).attr("__name__")); }

std::string DtypeName(const py::array& a) { return py::str(a.dtype()); }

// An ndarray (lists and tuples are converted first), or TypeError.
py::array ArrayArg(const py::handle& obj, const char* name) {
  if (py::isinstance<py::array>(obj)) return py::reinterpret_borrow<py::array>(obj);
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    return py::module_::import("numpy").attr("asarray")(obj);
  }
  throw py::type_error(std::string(name) + ": expected a numpy array, got " + TypeName(obj));
}

std::string PathArg(const py::handle& obj, const char* name) {
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  try {
    return py::module_::import("os").attr("fspath")(obj).cast<std::string>();
  } catch (const py::error_already_set&) {
    throw py::type_error(std::string(name) + ": expected a path (str or os.PathLike), got " + TypeName(obj));
  }
}

std::vector<std::string> PathsArg(const py::handle& obj, const char* name) {
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) return {PathArg(obj, name)};
  std::vector<std::string> out;
  for (const py::handle item : py::iter(obj)) out.push_back(PathArg(item, name));
  return out;
}

// What Python's map build keywords add to MapBuildOptions' declaration (its
// Describe, bind_options.h), for the keywords it took before: masks_dir and
// descriptors_dir (their declared aliases are the CLI's --masks and
// --descriptors), device (all three devices, as the CLI's --device) and
// resize=True (size_policy='resize', as --resize).
const PyExtras<MapBuildOptions>& MapExtras() {
  static const PyExtras<MapBuildOptions> extras = [] {
    PyExtras<MapBuildOptions> e;
    e.aliases = {{"masks_dir", "segmenter.masks_dir"}, {"descriptors_dir", "describer.descriptors_dir"}};
    const MapBuildOptions d;
    e.setters.push_back(
        {{"device", {}, "segmenter.device describer.device clip.device",
          {"device", fields::TypeName<Device>(), fields::NameOf(d.segmenter.device), fields::EnumChoices<Device>(), "",
           "the device all the models run on (sets segmenter_device, describer_device and clip_device)"},
          options_detail::PyLiteral(d.segmenter.device)},
         [](MapBuildOptions& o, const py::handle& v, const std::string& keyword) {
           for (const char* field : {"segmenter.device", "describer.device", "clip.device"})
             SetField(o, field, v, keyword);
         }});
    e.setters.push_back(
        {{"resize", {}, "size_policy",
          {"resize", "bool", "false", "", "", "True: size_policy='resize' (images of another size are resized)"}, "False"},
         [](MapBuildOptions& o, const py::handle& v, const std::string& keyword) {
           bool resize = false;
           options_detail::FromPython(resize, v, keyword);
           o.size_policy = resize ? SizePolicy::kResize : SizePolicy::kRefuse;
         }});
    return e;
  }();
  return extras;
}

const std::vector<PyOption>& MapOptions() {
  static const std::vector<PyOption> options = PyOptions<MapBuildOptions>(Naming::kKeyword, MapExtras());
  return options;
}

// Map build options from keyword arguments (MapBuilder, build_map): the
// declared fields by keyword or alias, and MapExtras'.
MapBuildOptions OptionsFromKwargs(const py::kwargs& kwargs, const std::string& what) {
  MapBuildOptions o;
  const std::vector<std::string> set = SetFromKwargs(o, kwargs, what, MapExtras());
  // As `robohop map`: the Eq. 1 threshold defaults per descriptor.
  if (std::find(set.begin(), set.end(), "graph.inter_threshold") == set.end())
    o.graph.inter_threshold = DefaultInterThreshold(o.describer.method);
  std::string error;
  if (!o.IsValid(&error)) throw py::value_error("invalid map option: " + InKeywords<MapBuildOptions>(error));
  return o;
}

// The keywords' part of MapBuilder's and build_map's docstrings.
const std::string& MapOptionsHelp() {
  static const std::string help =
      "\nThe options (robohop.map_options() lists them; the CLI's `robohop map` flags, --NAME in kebab-case):" +
      OptionsHelp(MapOptions());
  return help;
}

// One frame from arrays, through FrameProcessor: the image prepared as the
// CLI prepares it (resized to `size`, the options' exposure and photometric
// normalization), with the caller's masks and descriptors or the configured
// segmenter and describer for what is left out; then CLIP vectors, stuff
// removal and keypoints when the options ask for them.
struct FrameMaker {
  MapBuildOptions options;
  std::unique_ptr<FrameProcessor> processor;

  // Called holding the owner's ObjectLock: the processor is not thread-safe.
  FrameObservation Make(const cv::Mat& bgr, const py::object& masks, const py::object& descriptors,
                        cv::Size size, const std::string& path) {
    if (masks.is_none() && !descriptors.is_none())
      throw py::value_error("descriptors: given without masks (give both, or masks alone)");
    try {  // before the masks are resized to `size` (PrepareImage checks it again)
      RequireProcessableSize(bgr.size(), size, "image");
    } catch (const Error& e) {
      throw py::value_error(e.what());
    }
    std::vector<Segment> segments;
    std::optional<Matrix> own;
    if (!masks.is_none()) {
      segments = MasksArg(masks, "masks", bgr.size(), size);
      if (!descriptors.is_none()) own = DescriptorsArg(descriptors, "descriptors", static_cast<long>(segments.size()));
    }
    if (!processor) processor = std::make_unique<FrameProcessor>(options);
    py::gil_scoped_release release;
    if (masks.is_none()) return processor->ProcessImage(bgr, path, size);
    return processor->Complete(processor->PrepareImage(bgr, path, size), std::move(segments), std::move(own), path);
  }
};

struct PyMapBuilder {
  FrameMaker maker;
  std::vector<FrameObservation> frames;
  std::optional<bool> own_masks, own_descriptors;  // fixed by the first frame
  cv::Size map_size;
  ObjectLock lock;  // add_frame and build: the processor and the frames
};

// The options a builder's map records: the segmenter and describer that
// made its frames, SegmenterMethod::kCallerMasks /
// DescriberMethod::kCallerDescriptors for what the caller gave (issue 24:
// they read felzenszwalb and classical).
MapBuildOptions RecordedOptions(const PyMapBuilder& b) {
  MapBuildOptions o = b.maker.options;
  if (b.own_masks.value_or(false)) o.segmenter.method = SegmenterMethod::kCallerMasks;
  if (b.own_descriptors.value_or(false)) o.describer.method = DescriberMethod::kCallerDescriptors;
  return o;
}

struct PyPlan {
  MapPtr map;
  PlanResult result;
  PlanMode mode;
};

// The file each Map was loaded from (Map.load), so that a Localizer of it
// searches the retrieval index `robohop index` stored there (issue 28). A
// map changed since is told by the index's fingerprint and checksum.
std::string LoadedFrom(const MapPtr& map, const std::string* set = nullptr) {
  static std::mutex mutex;
  static std::map<const TopologicalMap*, std::pair<std::weak_ptr<TopologicalMap>, std::string>> files;
  std::lock_guard<std::mutex> lock(mutex);
  std::erase_if(files, [](const auto& f) { return f.second.first.expired(); });
  if (set) files[map.get()] = {map, *set};
  const auto it = files.find(map.get());
  return it == files.end() || it->second.first.lock() != map ? std::string() : it->second.second;
}

struct PyLocalizer {
  MapPtr map;
  LocalizerOptions options;
  std::unique_ptr<Localizer> localizer;
  FrameMaker maker;
  ObjectLock lock;  // localize: the maker's processor
};

// RequireMapSize (the CLI's rule for an image joining or localized against
// a map) as a ValueError naming `image`.
void MapSizeArg(const MapBuildOptions& options, cv::Size source, cv::Size map_size, const std::string& remedy) {
  try {
    RequireMapSize(options, source, map_size, "image", remedy);
  } catch (const Error& e) {
    throw py::value_error(e.what());
  }
}

// PlanMode by its declared names (planning/planner.h), as the CLI's --mode.
PlanMode ModeArg(const std::string& mode) {
  const auto names = EnumNames(PlanMode{});
  std::string expected;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (mode == names[i].name) return names[i].value;
    expected += (i == 0 ? "'" : i + 1 == names.size() ? " or '" : ", '") + std::string(names[i].name) + "'";
  }
  throw py::value_error("mode: expected " + expected + ", got '" + mode + "'");
}

void CheckFrame(const TopologicalMap& map, long frame, const char* name) {
  if (frame < 0 || static_cast<std::size_t>(frame) >= map.NumFrames())
    throw py::value_error(std::string(name) + ": frame " + std::to_string(frame) + " out of range (the map has " +
                          std::to_string(map.NumFrames()) + " frames)");
}

void CheckNode(const TopologicalMap& map, long node, const char* name) {
  if (node < 0 || static_cast<std::size_t>(node) >= map.NumNodes())
    throw py::value_error(std::string(name) + ": node " + std::to_string(node) + " out of range (the map has " +
                          std::to_string(map.NumNodes()) + " nodes)");
}

template <typename T, typename F>
py::array_t<T> PerNode(const TopologicalMap& map, F&& f) {
  std::vector<T> v(map.NumNodes());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = f(i);
  return OwnedArray<T>(std::move(v));
}

template <typename T, typename F>
py::array_t<T> PerEdge(const TopologicalMap& map, F&& f) {
  std::vector<T> v(map.edges.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = f(map.edges[i]);
  return OwnedArray<T>(std::move(v));
}

py::object LocalizationDict(const QueryLocalization& q, const TopologicalMap& map) {
  // As `localize --json` writes it (with the session it localized in; the
  // matches' keys are Map.key_of's).
  (void)map;
  return JsonToPython(report::LocalizationJson(q).dump());
}

}  // namespace

cv::Mat ImageArg(const py::handle& obj, const char* name, bool rgb) {
  const py::array a = ArrayArg(obj, name);
  if (!a.dtype().is(py::dtype::of<std::uint8_t>()))
    throw py::type_error(std::string(name) + ": expected a uint8 array, got dtype " + DtypeName(a));
  if (a.ndim() != 3 || a.shape(2) != 3 || a.shape(0) < 1 || a.shape(1) < 1)
    throw py::value_error(std::string(name) + ": expected shape (H, W, 3), got " +
                          std::string(py::str(a.attr("shape"))));
  const auto c = py::array_t<std::uint8_t, py::array::c_style>::ensure(a);
  const cv::Mat view(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_8UC3,
                     const_cast<std::uint8_t*>(c.data()));
  cv::Mat out;
  if (rgb) cv::cvtColor(view, out, cv::COLOR_RGB2BGR);
  else out = view.clone();
  return out;
}

std::vector<NodeId> NodeIdsArg(const py::handle& obj, const char* name, std::size_t num_nodes) {
  // One pass from the caller's ints or array to checked ids: no numpy for
  // ints and lists of ints, no intermediate copy of an integer array.
  std::vector<NodeId> out;
  const auto add = [&](long long id) {
    if (id < 0 || static_cast<unsigned long long>(id) >= num_nodes)
      throw py::value_error(std::string(name) + ": node " + std::to_string(id) + " out of range (the map has " +
                            std::to_string(num_nodes) + " nodes)");
    out.push_back(NodeId(static_cast<std::uint32_t>(id)));
  };
  // A Python int (not bool); false for anything else. Out of long long's
  // range counts as out of the map's range.
  const auto add_int = [&](PyObject* o) {
    if (!PyLong_Check(o) || PyBool_Check(o)) return false;
    int overflow = 0;
    const long long id = PyLong_AsLongLongAndOverflow(o, &overflow);
    if (overflow != 0)
      throw py::value_error(std::string(name) + ": node " + std::string(py::str(o)) + " out of range (the map has " +
                            std::to_string(num_nodes) + " nodes)");
    add(id);
    return true;
  };
  if (py::isinstance<py::bool_>(obj)) throw py::type_error(std::string(name) + ": expected node ids, got bool");
  if (add_int(obj.ptr())) return out;
  if (PyList_Check(obj.ptr()) || PyTuple_Check(obj.ptr())) {
    const Py_ssize_t n = PySequence_Fast_GET_SIZE(obj.ptr());
    PyObject** items = PySequence_Fast_ITEMS(obj.ptr());
    out.reserve(static_cast<std::size_t>(n));
    Py_ssize_t i = 0;
    while (i < n && add_int(items[i])) ++i;
    if (i == n) {
      if (out.empty()) throw py::value_error(std::string(name) + ": no node ids given");
      return out;
    }
    out.clear();  // numpy integers or other items: as an array below
  } else if (py::hasattr(obj, "__index__") && !py::isinstance<py::array>(obj)) {
    add(py::int_(py::reinterpret_borrow<py::object>(obj)).cast<long long>());
    return out;
  }
  const py::array a = ArrayArg(obj, name);
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u' && !(a.size() == 0))
    throw py::type_error(std::string(name) + ": expected integer node ids, got dtype " + DtypeName(a));
  if (a.ndim() > 1) throw py::value_error(std::string(name) + ": expected a 1-D sequence of node ids");
  if (a.size() == 0) throw py::value_error(std::string(name) + ": no node ids given");
  const auto c = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(a);
  out.reserve(static_cast<std::size_t>(c.size()));
  for (const long long* p = c.data(); p != c.data() + c.size(); ++p) add(*p);
  return out;
}

std::vector<Segment> MasksArg(const py::handle& obj, const char* name, cv::Size image_size, cv::Size size) {
  const py::array a = ArrayArg(obj, name);
  const std::string shape = py::str(a.attr("shape"));
  std::vector<cv::Mat> masks;  // CV_8U at image_size
  if (a.ndim() == 3) {
    const char kind = a.dtype().kind();
    if (kind != 'b' && !a.dtype().is(py::dtype::of<std::uint8_t>()))
      throw py::type_error(std::string(name) + ": (K, H, W) masks must be bool or uint8, got dtype " + DtypeName(a));
    if (a.shape(1) != image_size.height || a.shape(2) != image_size.width)
      throw py::value_error(std::string(name) + ": shape " + shape + " does not match the image (" +
                            std::to_string(image_size.height) + ", " + std::to_string(image_size.width) + ")");
    const auto c = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
    const std::size_t plane = static_cast<std::size_t>(image_size.area());
    for (py::ssize_t k = 0; k < a.shape(0); ++k)
      masks.push_back(cv::Mat(image_size, CV_8U, const_cast<std::uint8_t*>(c.data()) + k * plane) != 0);
  } else if (a.ndim() == 2) {
    const char kind = a.dtype().kind();
    if (kind != 'i' && kind != 'u')
      throw py::type_error(std::string(name) + ": an (H, W) label image must be integer, got dtype " + DtypeName(a));
    if (a.shape(0) != image_size.height || a.shape(1) != image_size.width)
      throw py::value_error(std::string(name) + ": shape " + shape + " does not match the image (" +
                            std::to_string(image_size.height) + ", " + std::to_string(image_size.width) + ")");
    const auto c = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>::ensure(a);
    const cv::Mat labels(image_size, CV_32S, const_cast<std::int32_t*>(c.data()));
    std::vector<int> values(c.data(), c.data() + c.size());
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());
    for (int v : values)
      if (v >= 0) masks.push_back(labels == v);
  } else {
    throw py::value_error(std::string(name) + ": expected (K, H, W) masks or an (H, W) label image, got shape " + shape);
  }
  if (masks.empty()) throw py::value_error(std::string(name) + ": no segments");
  std::vector<Segment> out;
  for (std::size_t k = 0; k < masks.size(); ++k) {
    cv::Mat m = masks[k];
    if (m.size() != size) cv::resize(masks[k], m, size, 0, 0, cv::INTER_NEAREST);
    Segment s = MakeSegment(EncodeMask(m));
    if (s.area == 0) throw py::value_error(std::string(name) + ": mask " + std::to_string(k) + " is empty");
    out.push_back(std::move(s));
  }
  return out;
}

Matrix DescriptorsArg(const py::handle& obj, const char* name, long rows) {
  const py::array a = ArrayArg(obj, name);
  if (!a.dtype().is(py::dtype::of<float>()) && !a.dtype().is(py::dtype::of<double>()))
    throw py::type_error(std::string(name) + ": expected a float32 (or float64) array, got dtype " + DtypeName(a));
  if (a.ndim() != 2 || a.shape(1) < 1 || (rows >= 0 && a.shape(0) != rows))
    throw py::value_error(std::string(name) + ": expected shape (" + (rows >= 0 ? std::to_string(rows) : "K") +
                          ", D), got " + std::string(py::str(a.attr("shape"))));
  const auto c = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  Matrix m = Eigen::Map<const Matrix>(c.data(), a.shape(0), a.shape(1));
  if (!m.allFinite()) throw py::value_error(std::string(name) + ": contains NaN or infinity");
  NormalizeRows(m);
  return m;
}

py::array_t<float> MatrixCopy(const Matrix& m) {
  py::array_t<float> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  if (m.size() > 0) std::copy(m.data(), m.data() + m.size(), a.mutable_data());
  return a;
}

py::array MatCopy(const cv::Mat& mat) {
  std::vector<py::ssize_t> shape{mat.rows, mat.cols};
  if (mat.channels() > 1) shape.push_back(mat.channels());
  py::array a;
  switch (mat.depth()) {
    case CV_8U: a = py::array_t<std::uint8_t>(shape); break;
    case CV_16U: a = py::array_t<std::uint16_t>(shape); break;
    case CV_32S: a = py::array_t<std::int32_t>(shape); break;
    case CV_32F: a = py::array_t<float>(shape); break;
    default: throw Error("internal: unsupported image type for numpy");
  }
  const cv::Mat c = mat.isContinuous() ? mat : mat.clone();
  std::memcpy(a.mutable_data(), c.data, c.total() * c.elemSize());
  return a;
}

py::object JsonToPython(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

ObjectLock::Hold::Hold(ObjectLock& lock, const char* what) : lock_(lock) {
  if (lock.owner_.load() == std::this_thread::get_id())
    throw std::runtime_error(std::string(what) + ": called from inside a call on the same object (a callback?); "
                             "its calls run one at a time");
  if (!lock.mutex_.try_lock()) {
    py::gil_scoped_release release;  // the holder may need the GIL to finish
    lock.mutex_.lock();
  }
  lock.owner_ = std::this_thread::get_id();
}

ObjectLock::Hold::~Hold() {
  lock_.owner_ = std::thread::id();
  lock_.mutex_.unlock();
}

ExclusiveUse::Hold::Hold(ExclusiveUse& use, const char* what) : use_(use) {
  if (use.busy_)
    throw std::runtime_error(std::string(what) + ": another call on this object is in flight (another thread's, "
                             "or a callback's); it is one sequence's state and not thread-safe: make one per "
                             "thread, or serialize the calls");
  use.busy_ = true;
}

void BindMap(py::module_& m) {
  py::class_<TopologicalMap, MapPtr>(m, "Map", R"doc(
A segment-based topological map: frames (images), nodes (one per image
segment, with its mask and pixel centroid), level-0 node descriptors and
typed edges (intra-image Delaunay, inter-image Eq. 1 associations).
Coordinates are in the map's processing size. Maps come from Map.load,
MapBuilder.build or build_map; Python does not modify them.)doc")
      .def_static(
          "load",
          [](const py::object& path, bool masks, bool vectors) {
            const std::string p = PathArg(path, "path");
            MapParts parts;
            parts.masks = masks;
            parts.vectors = vectors;
            MapPtr map;
            {
              py::gil_scoped_release release;
              map = std::make_shared<TopologicalMap>(LoadMap(p, parts));
            }
            LoadedFrom(map, &p);
            return map;
          },
          py::arg("path"), py::kw_only(), py::arg("masks") = true, py::arg("vectors") = true,
          "Loads a map file (robohop map's output). masks=False leaves the masks out (Map.mask then raises);\n"
          "vectors=False leaves descriptors and CLIP vectors out (descriptors becomes (N, 0)); both are most\n"
          "of a file and not needed for planning. Raises robohop.Error naming the file when it cannot be read.")
      .def(
          "save",
          [](const TopologicalMap& map, const py::object& path, bool overwrite) {
            const std::string p = PathArg(path, "path");
            py::gil_scoped_release release;
            std::shared_lock lock(ClipMutex());
            SaveNewMap(map, p, overwrite ? AtomicFile::Existing::kReplace : AtomicFile::Existing::kKeep);
          },
          py::arg("path"), py::kw_only(), py::arg("overwrite") = true,
          "Writes the map to a new file atomically (a partial file renamed at the end). overwrite=False\n"
          "refuses (robohop.Error) when a file is already there.")
      .def_property_readonly("num_frames", &TopologicalMap::NumFrames, "Number of frames (images).")
      .def_property_readonly("num_nodes", &TopologicalMap::NumNodes, "Number of nodes (segments).")
      .def_property_readonly("num_edges", [](const TopologicalMap& map) { return map.edges.size(); },
                             "Number of edges (intra and inter).")
      .def_property_readonly(
          "node_frame", [](const TopologicalMap& map) { return PerNode<std::uint32_t>(map, [&](std::size_t i) { return map.nodes[i].frame.value; }); },
          "(N,) uint32: the frame of each node.")
      .def_property_readonly(
          "node_segment", [](const TopologicalMap& map) { return PerNode<std::uint32_t>(map, [&](std::size_t i) { return map.nodes[i].segment_index; }); },
          "(N,) uint32: each node's segment index within its frame.")
      .def_property_readonly(
          "centroid_x", [](const TopologicalMap& map) { return PerNode<float>(map, [&](std::size_t i) { return map.nodes[i].x; }); },
          "(N,) float32: pixel centroid x (column) of each node's mask.")
      .def_property_readonly(
          "centroid_y", [](const TopologicalMap& map) { return PerNode<float>(map, [&](std::size_t i) { return map.nodes[i].y; }); },
          "(N,) float32: pixel centroid y (row) of each node's mask.")
      .def_property_readonly(
          "area", [](const TopologicalMap& map) { return PerNode<std::int64_t>(map, [&](std::size_t i) { return map.segments[i].area; }); },
          "(N,) int64: mask area of each node in pixels.")
      .def_property_readonly(
          "descriptors",
          [](const py::object& self) -> py::array {
            const Matrix& d = self.cast<const TopologicalMap&>().descriptors;
            const auto rows = static_cast<py::ssize_t>(d.rows()), cols = static_cast<py::ssize_t>(d.cols());
            if (d.size() == 0) return py::array_t<float>({rows, cols});
            py::array_t<float> a({rows, cols}, {cols * static_cast<py::ssize_t>(sizeof(float)), static_cast<py::ssize_t>(sizeof(float))},
                                 d.data(), self);
            py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
            return a;
          },
          "(N, D) float32, read-only: the level-0 node descriptors (rows l2-normalized), a view of the map's\n"
          "own memory (no copy; the array keeps the map alive). (N, 0) when loaded with vectors=False.")
      .def_property_readonly(
          "clip", [](const TopologicalMap& map) -> py::object { return map.clip ? py::object(MatrixCopy(*map.clip)) : py::none(); },
          "(N, C) float32 copy of the per-node CLIP vectors, or None.")
      .def(
          "set_clip",
          [](TopologicalMap& map, const py::object& clip) {
            std::optional<Matrix> value;
            if (!clip.is_none()) value = DescriptorsArg(clip, "clip", static_cast<long>(map.NumNodes()));
            std::unique_lock lock(ClipMutex(), std::defer_lock);
            {
              py::gil_scoped_release release;  // wait for readers without blocking Python
              lock.lock();
            }
            map.clip = std::move(value);  // GIL and lock held: no reader of either kind runs
          },
          py::arg("clip"),
          "Sets the per-node CLIP vectors, for text queries (rank_nodes, select_relational,\n"
          "Navigator.set_goal_text) and saved by Map.save: an (N, C) float32 (or float64) array, one row\n"
          "per node in node order (rows l2-normalized here), e.g. your CLIP image encoder pooled over\n"
          "each node's mask; None removes them. TypeError/ValueError name `clip` for a wrong dtype, shape\n"
          "or NaN. Planners and navigators of the map keep working (they do not use CLIP vectors).")
      .def_property_readonly(
          "edges",
          [](const TopologicalMap& map) {
            py::array_t<std::int64_t> a({static_cast<py::ssize_t>(map.edges.size()), py::ssize_t{2}});
            std::int64_t* p = a.mutable_data();
            for (const Edge& e : map.edges) {
              *p++ = e.source.value;
              *p++ = e.target.value;
            }
            return a;
          },
          "(E, 2) int64: edge endpoints (source < target), in the map's order (as `robohop export`).")
      .def_property_readonly(
          "edge_types", [](const TopologicalMap& map) { return PerEdge<std::uint8_t>(map, [](const Edge& e) { return static_cast<std::uint8_t>(e.type); }); },
          "(E,) uint8: 0 = intra-image, 1 = inter-image (robohop.INTRA, robohop.INTER).")
      .def_property_readonly(
          "edge_weights", [](const TopologicalMap& map) { return PerEdge<std::int32_t>(map, [](const Edge& e) { return e.type == EdgeType::kIntra ? 1 : 0; }); },
          "(E,) int32: planning weight of each edge (intra 1, inter 0).")
      .def_property_readonly(
          "edge_similarities", [](const TopologicalMap& map) { return PerEdge<float>(map, [](const Edge& e) { return e.similarity; }); },
          "(E,) float32: descriptor similarity of inter edges (0 for intra).")
      .def(
          "mask",
          [](const TopologicalMap& map, long node) {
            CheckNode(map, node, "node");
            const RleMask& rle = map.segments[static_cast<std::size_t>(node)].mask;
            Require(rle.height > 0 && rle.width > 0,
                    "node " + std::to_string(node) + ": the map was loaded without masks (Map.load(path, masks=True))");
            const cv::Mat mask = DecodeMask(rle);
            py::array_t<bool> a({static_cast<py::ssize_t>(mask.rows), static_cast<py::ssize_t>(mask.cols)});
            bool* p = a.mutable_data();
            for (int r = 0; r < mask.rows; ++r) {
              const std::uint8_t* row = mask.ptr<std::uint8_t>(r);
              for (int c = 0; c < mask.cols; ++c) *p++ = row[c] != 0;
            }
            return a;
          },
          py::arg("node"), "(H, W) bool: the mask of `node` at the map's processing size.")
      .def(
          "nodes_of_frame",
          [](const TopologicalMap& map, long frame) {
            CheckFrame(map, frame, "frame");
            const auto [first, last] = map.FrameNodes(FrameId(static_cast<std::uint32_t>(frame)));
            std::vector<std::int64_t> v;
            for (std::uint32_t n = first.value; n < last.value; ++n) v.push_back(n);
            return OwnedArray<std::int64_t>(std::move(v));
          },
          py::arg("frame"), "(K,) int64: the nodes of `frame`, in id order.")
      .def(
          "node_of",
          [](const TopologicalMap& map, long frame, long segment) {
            CheckFrame(map, frame, "frame");
            const auto [first, last] = map.FrameNodes(FrameId(static_cast<std::uint32_t>(frame)));
            const long segments = static_cast<long>(last.value - first.value);
            if (segment < 0 || segment >= segments)
              throw py::value_error("segment: frame " + std::to_string(frame) + " has " + std::to_string(segments) +
                                    " segments (0.." + std::to_string(segments - 1) + "), got segment " +
                                    std::to_string(segment));
            return navigation::NodeOfFrameSegment(map, static_cast<std::uint32_t>(frame), static_cast<std::uint32_t>(segment)).value;
          },
          py::arg("frame"), py::arg("segment"), "The node id of segment `segment` of `frame`.")
      .def(
          "frame_size",
          [](const TopologicalMap& map, long frame) {
            CheckFrame(map, frame, "frame");
            const Frame& f = map.frames[static_cast<std::size_t>(frame)];
            return py::make_tuple(f.width, f.height);
          },
          py::arg("frame") = 0, "(width, height) of a frame in pixels (the processing size).")
      .def_property_readonly(
          "frame_paths",
          [](const TopologicalMap& map) {
            std::vector<std::string> v;
            for (const Frame& f : map.frames) v.push_back(f.source_path);
            return v;
          },
          "The source image path of each frame ('' when built from arrays).")
      .def_property_readonly("descriptor_name", [](const TopologicalMap& map) { return map.descriptor_name; },
                             "The describer that made the descriptors (e.g. 'classical-v1', 'npy').")
      .def_property_readonly(
          "build_options",
          [](const TopologicalMap& map) -> py::object {
            return map.build_options_json.empty() ? py::object(py::dict()) : JsonToPython(map.build_options_json);
          },
          "The options the map was built with, as a dict (what `robohop info` prints).")
      .def(
          "summary",
          [](const TopologicalMap& map) {
            return JsonToPython(report::MapSummaryJson(report::Summarize(map)).dump());
          },
          "What the map holds, as a dict with the keys of `robohop info --json` and the viewer's /api/info\n"
          "(frames, nodes, intra_edges, inter_edges, descriptor_name, descriptor_dim, has_clip, clip_dim,\n"
          "keypoints, frame_size, build_options); schema_version only comes from `robohop info`, which reads the file.")
      .def_property_readonly(
          "sessions",
          [](const TopologicalMap& map) {
            // The summary's session entries (report::MapSummaryJson), with each one's build options.
            report::Json sessions = report::MapSummaryJson(report::Summarize(map))["sessions"];
            for (std::size_t s = 0; s < sessions.size(); ++s) {
              const std::string options = s < map.sessions.size() ? map.sessions[s].build_options_json : "";
              report::Json parsed = report::Json::parse(options, nullptr, /*allow_exceptions=*/false);
              sessions[s]["build_options"] = parsed.is_discarded() ? report::Json::object() : parsed;
            }
            return JsonToPython(sessions.dump());
          },
          "The traversals the map holds (issue 26), in frame order: a list of dicts with id (32 hex digits;\n"
          "'' for a map made in memory), name, created, source, first_frame, frames, first_node, nodes,\n"
          "descriptor_name, descriptor_dim (the entries of summary()['sessions']) and build_options.")
      .def(
          "key_of",
          [](const TopologicalMap& map, std::int64_t node) {
            if (node < 0 || node >= static_cast<std::int64_t>(map.NumNodes()))
              throw py::index_error("node " + std::to_string(node) + " is out of range (the map has " +
                                    std::to_string(map.NumNodes()) + " nodes)");
            return JsonToPython(report::NodeKeyJson(map, NodeId(static_cast<std::uint32_t>(node))).dump());
          },
          py::arg("node"),
          "The node's stable key, as plan and localize report it: {'session': its session's id, 'index': its\n"
          "index among that session's nodes}; a merge never changes it.")
      .def(
          "node_of_key",
          [](const TopologicalMap& map, const std::string& session, std::int64_t index) {
            for (std::uint32_t s = 0; s < map.NumSessions(); ++s) {
              if (map.SessionId(s) != session) continue;
              const auto [first, last] = map.SessionNodes(s);
              if (index < 0 || index >= static_cast<std::int64_t>(last.value - first.value))
                throw py::index_error("index " + std::to_string(index) + " is out of range: session " + session +
                                      " has " + std::to_string(last.value - first.value) + " nodes");
              return static_cast<std::int64_t>(first.value + index);
            }
            throw py::key_error("no session '" + session + "' in this map");
          },
          py::arg("session"), py::arg("index"),
          "The node id of a stable key (key_of's inverse): its session's id and its index in the session.\n"
          "Raises KeyError for a session the map does not hold, IndexError for an index past its nodes.")
      .def("validate", &TopologicalMap::Validate, "Raises robohop.Error describing the first inconsistency.")
      .def("__repr__", [](const TopologicalMap& map) {
        return "<robohop.Map: " + std::to_string(map.NumFrames()) + " frames, " + std::to_string(map.NumNodes()) +
               " nodes, " + std::to_string(map.edges.size()) + " edges, descriptor '" + map.descriptor_name + "'>";
      });

  static const std::string builder_doc = R"doc(
Builds a map from images in memory, with your own segments and descriptors
or the built-in (or configured) segmenter and describer.

    builder = robohop.MapBuilder(processing_width=320, threshold=0.9)
    for image, masks, desc in frames:
        builder.add_frame(image, masks=masks, descriptors=desc)
    m = builder.build()

Options are keywords: each map build option by its declared name with '.'
-> '_' (segmenter_min_area_fraction, `robohop map --segmenter-min-area-fraction`)
or its older name (min_area, `--min-area`); an unknown one raises TypeError
listing them, a value of the wrong type TypeError, one out of its range or
choices ValueError, naming the keyword as given. graph_inter_threshold
(threshold) defaults per descriptor (with your own descriptors the classical
default: pass one tuned for them).)doc" + MapOptionsHelp();
  py::class_<PyMapBuilder>(m, "MapBuilder", builder_doc.c_str())
      .def(py::init([](const py::kwargs& kwargs) {
             auto b = std::make_unique<PyMapBuilder>();
             b->maker.options = OptionsFromKwargs(kwargs, "MapBuilder");
             return b;
           }),
           "MapBuilder(**options): see the class docstring for the options (robohop.map_options()).")
      .def(
          "add_frame",
          [](PyMapBuilder& b, const py::object& image, const py::object& masks, const py::object& descriptors,
             bool rgb, const std::string& path) {
            const ObjectLock::Hold hold(b.lock, "MapBuilder.add_frame");
            const cv::Mat bgr = ImageArg(image, "image", rgb);
            MapSizeArg(b.maker.options, bgr.size(), b.map_size, "MapBuilder(resize=True) resizes it anyway");
            const cv::Size size =
                b.map_size.empty() ? ProcessingSize(bgr.size(), b.maker.options.processing_width) : b.map_size;
            const bool own_masks = !masks.is_none(), own_descriptors = !descriptors.is_none();
            if (b.own_masks && *b.own_masks != own_masks)
              throw py::value_error("masks: every frame of a map must be segmented the same way (all with your "
                                    "masks, or all by the segmenter), so that its build options say how");
            if (b.own_descriptors && *b.own_descriptors != own_descriptors)
              throw py::value_error("descriptors: every frame of a map must be described the same way (all with "
                                    "your descriptors, or all by the describer)");
            FrameObservation obs = b.maker.Make(bgr, masks, descriptors, size, path);
            if (!b.frames.empty() && obs.descriptors.cols() != b.frames.front().descriptors.cols())
              throw py::value_error("descriptors: dimension " + std::to_string(obs.descriptors.cols()) +
                                    " differs from the first frame's " +
                                    std::to_string(b.frames.front().descriptors.cols()));
            obs.image.release();
            b.own_masks = own_masks;
            b.own_descriptors = own_descriptors;
            b.map_size = size;
            const std::size_t k = obs.segments.size();
            b.frames.push_back(std::move(obs));
            return k;
          },
          py::arg("image"), py::arg("masks") = py::none(), py::arg("descriptors") = py::none(), py::kw_only(),
          py::arg("rgb") = false, py::arg("path") = "",
          R"doc(Adds one frame; returns its number of segments.

image: (H, W, 3) uint8, BGR (OpenCV's order) unless rgb=True. It is resized
  (INTER_AREA) to the map's processing size (width option, aspect kept).
masks: (K, H, W) bool/uint8 masks, or an (H, W) integer label image (one
  segment per distinct value >= 0, increasing; negative = no segment), at the
  image's size (resized with nearest neighbour like the COCO-RLE importer);
  None = the configured segmenter (Felzenszwalb by default).
descriptors: (K, D) float32 (or float64), one row per mask, l2-normalized
  here; None = the configured describer (classical by default) on the masks.
Every frame is segmented the same way and described the same way (masks
given for all frames or none, descriptors likewise); the map's
build_options record what was used: segmenter 'caller-masks' and describer
'caller-descriptors' for your own. Calls from several threads run one at a
time.)doc")
      .def_property_readonly("num_frames", [](const PyMapBuilder& b) { return b.frames.size(); },
                             "Frames added so far.")
      .def_property_readonly("options", [](const PyMapBuilder& b) { return JsonToPython(RecordedOptions(b).ToJson()); },
                             "The map build options, as stored in the map (dict; segmenter 'caller-masks' and\n"
                             "describer 'caller-descriptors' once frames came with your masks and descriptors).")
      .def(
          "build",
          [](PyMapBuilder& b) {
            const ObjectLock::Hold hold(b.lock, "MapBuilder.build");
            Require(!b.frames.empty(), "no frames to map (MapBuilder.add_frame first)");
            std::string name;
            if (*b.own_descriptors) name = "npy";
            else name = b.maker.processor->DescriptorName();
            const MapBuildOptions recorded = RecordedOptions(b);
            const std::string options = recorded.ToJson();
            py::gil_scoped_release release;
            auto map = std::make_shared<TopologicalMap>(MapOfObservations(b.frames));
            map->descriptor_name = name;
            map->build_options_json = options;
            // One session (issue 26): a fresh id each build, named by session_name, its images from memory.
            map->sessions = {NewMapSession(recorded, "", "", name, map->descriptors.cols())};
            BuildEdges(*map, b.maker.options.graph, FrameId(0), b.maker.options.keypoints);
            map->Validate();
            return map;
          },
          "Joins the frames with intra- and inter-image edges and returns the Map (the builder keeps its\n"
          "frames: more may be added and build called again).");

  m.def(
      "build_map",
      [](const py::object& paths, const py::kwargs& kwargs) {
        const std::vector<std::string> inputs = PathsArg(paths, "paths");
        const MapBuildOptions options = OptionsFromKwargs(kwargs, "build_map");
        py::gil_scoped_release release;
        return std::make_shared<TopologicalMap>(BuildMap(ListImages(inputs), options));
      },
      py::arg("paths"),
      "build_map(paths, **options) -> Map: `robohop map PATHS...` in-process: image files and folders\n"
      "(a folder's images sorted by name), options as MapBuilder's (robohop.map_options()). Runs on all\n"
      "hardware threads.");
  m.def(
      "map_options", [] { return OptionDicts(MapOptions()); },
      "Every keyword of MapBuilder and build_map as a dict: name (the keyword: the declared name with '.'\n"
      "-> '_'), aliases (older keywords it takes too), field (the declared name, the key of\n"
      "Map.build_options), type, default (text), range (or choices), unit, doc; then device and resize,\n"
      "which set the fields named in `field`. From the C++ declaration (MapBuildOptions::Describe).");

  m.def(
      "localizer_options", [] { return OptionDicts(PyOptions<LocalizerOptions>(Naming::kKeyword)); },
      "Every keyword of Localizer as a dict (as map_options()): from the C++ declaration\n"
      "(LocalizerOptions::Describe); the names are `robohop localize`'s flags.");

  py::class_<PyPlan>(m, "PlanResult", "A shortest segment-level path: tracks (runs of inter edges) joined by hops.")
      .def_property_readonly("status", [](const PyPlan& p) { return p.result.status == PlanResult::Status::kFound ? "found" : "unreachable"; },
                             "'found' or 'unreachable'.")
      .def_property_readonly("found", [](const PyPlan& p) { return p.result.status == PlanResult::Status::kFound; },
                             "status == 'found' (also the truth value of the result).")
      .def("__bool__", [](const PyPlan& p) { return p.result.status == PlanResult::Status::kFound; })
      .def_property_readonly("cost", [](const PyPlan& p) { return p.result.cost; }, "Number of intra-image hops.")
      .def_property_readonly(
          "nodes",
          [](const PyPlan& p) {
            std::vector<std::int64_t> v;
            for (NodeId n : p.result.nodes) v.push_back(n.value);
            return OwnedArray<std::int64_t>(std::move(v));
          },
          "(K,) int64: the path's nodes, source .. target.")
      .def_property_readonly(
          "edges",
          [](const PyPlan& p) {
            py::list out;
            for (std::size_t i = 0; i < p.result.edges.size(); ++i)
              out.append(py::make_tuple(p.result.nodes[i].value, p.result.nodes[i + 1].value,
                                        EdgeTypeName(p.result.edges[i].type), p.result.edges[i].weight));
            return out;
          },
          "[(source, target, 'intra'|'inter'|'cross-session', weight)]: edges[i] joins nodes[i] and nodes[i + 1] "
          "(cross-session: images of two sessions of a merged map).")
      .def_property_readonly(
          "tracks",
          [](const PyPlan& p) {
            py::list out;
            for (const SegmentTrack& t : p.result.tracks) out.append(py::make_tuple(t.first_step, t.last_step));
            return out;
          },
          "[(first_step, last_step)]: segment tracks as inclusive index ranges into nodes.")
      .def("to_dict", [](const PyPlan& p) { return JsonToPython(report::PlanJson(*p.map, p.result, p.mode).dump()); },
           "The plan as `robohop plan --json` reports it (report::PlanJson), as a dict.")
      .def("to_json", [](const PyPlan& p) { return report::PlanJson(*p.map, p.result, p.mode).dump(); },
           "The plan as `robohop plan --json` reports it (report::PlanJson), as a JSON string.")
      .def("__repr__", [](const PyPlan& p) {
        return "<robohop.PlanResult " + std::string(p.result.status == PlanResult::Status::kFound ? "found" : "unreachable") +
               ": cost " + std::to_string(p.result.cost) + ", " + std::to_string(p.result.nodes.size()) + " nodes, " +
               std::to_string(p.result.tracks.size()) + " tracks>";
      });

  py::class_<PyPlanner>(m, "Planner", R"doc(
Segment-level shortest paths over a map (0-1 BFS: inter edges cost 0, intra
hops 1). mode: 'intra-dt' (the map's edges), 'intra-all' (any two segments of
an image one hop apart) or 'da-all' (the DA-All baseline). Keeps the map
alive; thread-safe; calls release the GIL.)doc")
      .def(py::init([](MapPtr map, const std::string& mode, int da_all_window) {
             if (!map) throw py::type_error("map: expected a robohop.Map");
             const PlanMode m = ModeArg(mode);
             auto p = std::make_unique<PyPlanner>();
             p->map = map;
             p->mode = m;
             py::gil_scoped_release release;
             p->planner = std::make_unique<Planner>(*map, m, da_all_window);
             return p;
           }),
           py::arg("map"), py::arg("mode") = "intra-dt", py::kw_only(), py::arg("da_all_window") = 3,
           "Planner(map, mode='intra-dt'|'intra-all'|'da-all', *, da_all_window=3 (frames DA-All joins)).")
      .def_property_readonly("mode", [](const PyPlanner& p) { return PlanModeName(p.mode); },
                             "The planning mode ('intra-dt', 'intra-all' or 'da-all').")
      .def(
          "plan",
          [](const PyPlanner& p, const py::object& sources, const py::object& targets) {
            const auto s = NodeIdsArg(sources, "sources", p.map->NumNodes());
            const auto t = NodeIdsArg(targets, "targets", p.map->NumNodes());
            PyPlan out{p.map, {}, p.mode};
            {
              py::gil_scoped_release release;
              out.result = p.planner->Plan(s, t);
            }
            return out;
          },
          py::arg("sources"), py::arg("targets"),
          "Cheapest path from any of `sources` to any of `targets` (node ids: an int or a sequence), one\n"
          "multi-source search. Unreachable is a result (status 'unreachable'), not an error.")
      .def(
          "distances_to",
          [](const PyPlanner& p, const py::object& goals) {
            const auto g = NodeIdsArg(goals, "goals", p.map->NumNodes());
            std::vector<int> d;
            {
              py::gil_scoped_release release;
              d = p.planner->DistancesTo(g, -1);  // -1 written by the search's own pass: no second one
            }
            return OwnedArray<int>(std::move(d));  // numpy owns the vector: no copy
          },
          py::arg("goals"), "(N,) int32: hops from every node to the nearest goal; -1 where unreachable.")
      .def(
          "nodes_of_frame",
          [](const PyPlanner& p, long frame) {
            CheckFrame(*p.map, frame, "frame");
            std::vector<std::int64_t> v;
            for (NodeId n : p.planner->NodesOfFrame(FrameId(static_cast<std::uint32_t>(frame)))) v.push_back(n.value);
            return OwnedArray<std::int64_t>(std::move(v));
          },
          py::arg("frame"), "(K,) int64: the nodes of `frame` (for plans between frames, as --from-frame).");

  py::class_<PyLocalizer>(m, "Localizer", R"doc(
Localization by node retrieval (`robohop localize`): query segments'
aggregated descriptors are matched to the map's (Eq. 2 over `layers`);
matches above `threshold` (default per descriptor, 0.97 classical, and for a
map of your own descriptors too: pass one tuned for them) vote for a map frame. Queries are segmented and described as the map's frames were
(its build options), or bring your own masks and descriptors (a map built
with yours, segmenter 'caller-masks' / describer 'caller-descriptors', needs
them: robohop.Error says so). Threads may share one: localize calls run one
at a time, localize_files calls in parallel.)doc")
      .def(py::init([](MapPtr map, const py::kwargs& kwargs) {
             if (!map) throw py::type_error("map: expected a robohop.Map");
             Require(map->NumFrames() > 0, "the map has no frames");
             Require(map->descriptors.cols() > 0, "the map was loaded without vectors (Map.load(path, vectors=True))");
             // The declared localizer options (LocalizerOptions::Describe);
             // threshold=None (or left out) is the map's descriptor's default.
             py::kwargs given;
             for (const auto& [key, value] : kwargs) {
               const std::string k = py::str(key);
               if ((k == "threshold" || k == "match_threshold") && value.is_none()) continue;
               given[key] = value;
             }
             LocalizerOptions base;
             const std::vector<std::string> set = SetFromKwargs(base, given, "Localizer");
             const bool threshold_given =
                 std::find(set.begin(), set.end(), "match_threshold") != set.end();
             auto l = std::make_unique<PyLocalizer>();
             l->map = map;
             l->maker.options = BuildOptionsOf(*map);
             l->options = LocalizerOptionsForMap(l->maker.options, base,  // as `robohop localize`
                                                 threshold_given ? std::optional<float>(base.match_threshold)
                                                                 : std::nullopt);
             std::string error;
             if (!l->options.IsValid(&error))
               throw py::value_error("invalid localizer option: " + InKeywords<LocalizerOptions>(error));
             std::vector<std::string> warnings;
             {
               py::gil_scoped_release release;
               // The index `robohop index` stored in the file the map was loaded from, when current.
               l->localizer = std::make_unique<Localizer>(*map, l->options, LoadedFrom(map),
                                                          [&](const std::string& w) { warnings.push_back(w); });
             }
             for (const std::string& w : warnings)
               if (PyErr_WarnEx(PyExc_RuntimeWarning, w.c_str(), 1) != 0) throw py::error_already_set();
             return l;
           }),
           py::arg("map"),
           ("Localizer(map, **options): the localizer options as declared (LocalizerOptions; the names are\n"
            "`robohop localize`'s flags; threshold=None is the map's descriptor's default):" +
            OptionsHelp(PyOptions<LocalizerOptions>(Naming::kKeyword)))
               .c_str())
      .def_property_readonly(
          "index",
          [](const PyLocalizer& l) {
            py::dict d;
            d["method"] = l.localizer->IndexMethod();
            d["stored"] = l.localizer->IndexFromStore();
            return d;
          },
          "The whole-map retrieval searched: {'method': 'exact' or the FAISS factory, 'stored': whether it is the\n"
          "index `robohop index` stored in the file the map was loaded from}.")
      .def_property_readonly("threshold", [](const PyLocalizer& l) { return l.options.match_threshold; },
                             "Cosine similarity a match must exceed (default per descriptor).")
      .def_property_readonly("layers", [](const PyLocalizer& l) { return l.options.layers; },
                             "Eq. 2 aggregation layers of query and map descriptors.")
      .def(
          "localize_files",
          [](PyLocalizer& l, const py::object& paths, bool resize) {
            const std::vector<std::string> inputs = PathsArg(paths, "paths");
            MapBuildOptions build = l.maker.options;
            if (resize) build.size_policy = SizePolicy::kResize;
            std::vector<QueryLocalization> results;
            {
              py::gil_scoped_release release;
              const auto queries = ProcessImageFiles(ListImages(inputs), build,
                                                     {l.map->frames[0].width, l.map->frames[0].height});
              results = l.localizer->Localize(queries);
            }
            py::list out;
            for (const auto& r : results) out.append(LocalizationDict(r, *l.map));
            return out;
          },
          py::arg("paths"), py::kw_only(), py::arg("resize") = false,
          "Localizes image files/folders; a list of dicts, the entries of `robohop localize --json`'s\n"
          "'images' (path, frame (None when not localized), votes, segments, matches).")
      .def(
          "localize",
          [](PyLocalizer& l, const py::object& image, const py::object& masks, const py::object& descriptors, bool rgb,
             bool resize) {
            const ObjectLock::Hold hold(l.lock, "Localizer.localize");
            const cv::Mat bgr = ImageArg(image, "image", rgb);
            const cv::Size size{l.map->frames[0].width, l.map->frames[0].height};
            if (!resize) MapSizeArg(l.maker.options, bgr.size(), size, "Localizer.localize(..., resize=True) resizes it anyway");
            std::vector<FrameObservation> q;
            q.push_back(l.maker.Make(bgr, masks, descriptors, size, ""));
            std::vector<QueryLocalization> r;
            {
              py::gil_scoped_release release;
              r = l.localizer->Localize(q);
            }
            return LocalizationDict(r.at(0), *l.map);
          },
          py::arg("image"), py::arg("masks") = py::none(), py::arg("descriptors") = py::none(), py::kw_only(),
          py::arg("rgb") = false, py::arg("resize") = false,
          "Localizes one image (resized to the map's size) with optional masks and descriptors as in\n"
          "MapBuilder.add_frame; a dict as localize_files' entries. An image of another aspect ratio\n"
          "(another size when the map keeps native sizes) raises ValueError unless resize=True, as\n"
          "`robohop localize` refuses it without --resize.");

  m.def(
      "read_image",
      [](const py::object& path, bool rgb) {
        const std::string p = PathArg(path, "path");
        cv::Mat image;
        {
          py::gil_scoped_release release;
          image = ReadImage(p);
          if (rgb) cv::cvtColor(image, image, cv::COLOR_BGR2RGB);
        }
        return MatCopy(image);
      },
      py::arg("path"), py::kw_only(), py::arg("rgb") = false,
      "(H, W, 3) uint8: an image file decoded as robohop decodes it (BGR unless rgb=True).");
  m.def(
      "write_image",
      [](const py::object& path, const py::object& image, bool rgb) {
        const std::string p = PathArg(path, "path");
        const cv::Mat bgr = ImageArg(image, "image", rgb);
        py::gil_scoped_release release;
        WriteImage(p, bgr);
      },
      py::arg("path"), py::arg("image"), py::kw_only(), py::arg("rgb") = false,
      "Writes an (H, W, 3) uint8 image (BGR unless rgb=True) as PNG, or JPEG for .jpg/.jpeg, atomically.");
}

}  // namespace robohop::python

PYBIND11_MODULE(_robohop, m) {
  namespace py = pybind11;
  m.doc() = "robohop's C++ library (segment-based topological maps, planning, localization, navigation).";
  // Classes, functions and the signatures in their docstrings name the
  // package (robohop.Map, robohop.sim.World), not this extension: pybind11
  // takes the module name at definition time.
  const py::object extension_name = m.attr("__name__");
  m.attr("__name__") = "robohop";
  py::register_exception<robohop::Error>(m, "Error", PyExc_RuntimeError);
  m.attr("INTRA") = 0;
  m.attr("INTER") = 1;
#ifdef ROBOHOP_VERSION
  m.attr("__version__") = ROBOHOP_VERSION;
#endif
  robohop::python::BindMap(m);
  robohop::python::BindNavigation(m);
  robohop::python::BindQueries(m);
  robohop::python::BindBench(m);
  robohop::python::BindSessions(m);
  m.attr("__name__") = extension_name;
}
