// The `robohop._robohop._bench` submodule: the C++ side of
// bench/python_overhead.py. It times the library's calls in a C++ loop on
// the very objects Python uses, so the benchmark compares `Planner.plan` /
// `Planner.distances_to` through Python with the C++ calls side by side in
// one process. Not part of the public API.
#include <chrono>

#include <pybind11/stl.h>

#include "bind.h"
#include "robohop/simulation/synthetic_map.h"

namespace robohop::python {

namespace {

template <typename F>
std::vector<double> TimeRuns(int runs, F&& f) {
  if (runs < 1) throw py::value_error("runs: must be >= 1, got " + std::to_string(runs));
  std::vector<double> seconds;
  seconds.reserve(static_cast<std::size_t>(runs));
  py::gil_scoped_release release;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return seconds;
}

}  // namespace

void BindBench(py::module_& m) {
  py::module_ b = m.def_submodule("_bench", "C++ timings for bench/python_overhead.py (not public API).");
  b.def(
      "synthetic_map",
      [](int frames, int nodes_per_frame, int dim, std::uint32_t seed) {
        SyntheticMapOptions o;
        o.frames = frames;
        o.nodes_per_frame = nodes_per_frame;
        o.descriptor_dim = dim;
        o.seed = seed;
        std::string error;
        if (!o.IsValid(&error)) throw py::value_error("invalid synthetic map option: " + error);
        py::gil_scoped_release release;
        return std::make_shared<TopologicalMap>(MakeSyntheticMap(o));
      },
      py::arg("frames"), py::kw_only(), py::arg("nodes_per_frame") = 50, py::arg("dim") = 8, py::arg("seed") = 1,
      "A synthetic map (simulation/synthetic_map.h, edges built) of frames x nodes_per_frame nodes.");
  b.def(
      "plan_seconds",
      [](const PyPlanner& p, const py::object& sources, const py::object& targets, int runs) {
        const auto s = NodeIdsArg(sources, "sources", p.map->NumNodes());
        const auto t = NodeIdsArg(targets, "targets", p.map->NumNodes());
        return TimeRuns(runs, [&] {
          PlanResult r = p.planner->Plan(s, t);
          asm volatile("" : : "g"(r.nodes.data()) : "memory");
        });
      },
      py::arg("planner"), py::arg("sources"), py::arg("targets"), py::arg("runs"),
      "Seconds of each of `runs` C++ calls Planner::Plan(sources, targets) on planner's own planner.");
  b.def(
      "distances_seconds",
      [](const PyPlanner& p, const py::object& goals, int runs) {
        const auto g = NodeIdsArg(goals, "goals", p.map->NumNodes());
        return TimeRuns(runs, [&] {
          std::vector<int> d = p.planner->DistancesTo(g, -1);
          asm volatile("" : : "g"(d.data()) : "memory");
        });
      },
      py::arg("planner"), py::arg("goals"), py::arg("runs"),
      "Seconds of each of `runs` C++ calls Planner::DistancesTo(goals) on planner's own planner.");
}

}  // namespace robohop::python
