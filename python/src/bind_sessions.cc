// Multi-session maps in Python (issue 26): robohop.merge, `robohop merge`
// in-process (sessions/merge.h), and merge_options().
#include <string>
#include <utility>
#include <vector>

#include <pybind11/stl.h>

#include "bind.h"
#include "bind_options.h"
#include "robohop/core/error.h"
#include "robohop/sessions/merge.h"
#include "robohop/storage/map_store.h"

namespace robohop::python {

namespace {

const std::vector<PyOption>& MergeOptionList() {
  static const std::vector<PyOption> options = PyOptions<sessions::MergeOptions>(Naming::kKeyword);
  return options;
}

}  // namespace

void BindSessions(py::module_& m) {
  m.def(
      "merge",
      [](const py::object& maps, const py::kwargs& kwargs) {
        if (py::isinstance<py::str>(maps) || py::isinstance<TopologicalMap>(maps) || !py::hasattr(maps, "__iter__"))
          throw py::type_error("merge: maps must be a list of robohop.Map or map file paths, got " +
                               std::string(py::str(py::type::of(maps).attr("__name__"))));
        sessions::MergeOptions options;
        SetFromKwargs(options, kwargs, "merge");
        std::string error;
        if (!options.IsValid(&error))
          throw py::value_error("merge: invalid option: " + InKeywords<sessions::MergeOptions>(error));
        // Maps given as objects are copied (Python never changes a Map);
        // paths are loaded with the GIL released.
        std::vector<MapPtr> objects;
        std::vector<std::string> labels, paths;
        const py::object fspath = py::module_::import("os").attr("fspath");
        for (const py::handle item : maps) {
          if (py::isinstance<TopologicalMap>(item)) {
            objects.push_back(item.cast<MapPtr>());
            paths.emplace_back();
            labels.push_back("maps[" + std::to_string(labels.size()) + "]");
          } else if (py::isinstance<py::str>(item) || py::hasattr(item, "__fspath__")) {
            objects.emplace_back();
            paths.push_back(py::str(fspath(item)));
            labels.push_back(paths.back());
          } else {
            throw py::type_error("merge: maps[" + std::to_string(labels.size()) +
                                 "] must be a robohop.Map or a map file path, got " +
                                 std::string(py::str(py::type::of(item).attr("__name__"))));
          }
        }
        if (labels.size() < 2)
          throw py::value_error("merge: give at least two maps (" + std::to_string(labels.size()) + " given)");
        sessions::MergeResult result;
        {
          py::gil_scoped_release release;
          std::vector<sessions::MergeInput> inputs;
          for (std::size_t i = 0; i < labels.size(); ++i) {
            if (objects[i]) {
              std::shared_lock lock(ClipMutex());  // Map.set_clip may replace its CLIP vectors meanwhile
              inputs.push_back({*objects[i], labels[i]});
            } else {
              inputs.push_back({LoadMap(paths[i]), labels[i]});
            }
          }
          result = sessions::MergeMaps(std::move(inputs), options);
        }
        const py::object warn = py::module_::import("warnings").attr("warn");
        for (const std::string& w : result.report.warnings) warn("robohop.merge: " + w, py::arg("stacklevel") = 2);
        if (!result.report.Connected()) {
          std::string list;
          for (const std::uint32_t s : result.report.disconnected_sessions) {
            const sessions::MergedSession& d = result.report.sessions[s];
            list += (list.empty() ? "" : ", ") + (d.name.empty() ? d.id : d.name) + " (" + d.input_label + ")";
          }
          warn("robohop.merge: no cross-session edge joins " + list +
                   " to the first session (require_connected=True refuses such a merge)",
               py::arg("stacklevel") = 2);
        }
        return std::make_shared<TopologicalMap>(std::move(result.map));
      },
      py::arg("maps"),
      ("merge(maps, **options) -> Map: `robohop merge` in-process. `maps`: robohop.Map objects or map file\n"
       "paths, in order; their sessions are appended one after another (the first map's node ids kept,\n"
       "every node key kept) and each appended session is linked to the sessions before it by\n"
       "cross-session edges. Maps whose descriptor, descriptor dimension, processing size or segmenter\n"
       "differ, or a session already merged, raise robohop.Error naming both. CLIP vectors and keypoints\n"
       "are kept when every map has them alike, else left out with a warning; sessions left unjoined to\n"
       "the first warn too (require_connected=True raises instead). The options, as `robohop merge`'s\n"
       "flags (merge_options()):" +
       OptionsHelp(MergeOptionList()))
          .c_str());
  m.def(
      "merge_options", [] { return OptionDicts(MergeOptionList()); },
      "Every keyword of merge as a dict (as map_options()): from the C++ declaration\n"
      "(sessions::MergeOptions::Describe: the link.* options of LinkSession and require_connected).");
}

}  // namespace robohop::python
