// robohop bench: times each map operation on one thread, on a synthetic map
// of any size or on a map file, with memory per node and file size per node.
#include <algorithm>
#include <filesystem>
#include <numeric>

#include <unistd.h>

#include <fmt/format.h>

#include "robohop/cli/bench_measure.h"
#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/graph/aggregation.h"
#include "robohop/graph/edges.h"
#include "robohop/localization/retrieval.h"
#include "robohop/simulation/synthetic_map.h"
#include "robohop/storage/map_store.h"

namespace robohop::cli {
namespace fs = std::filesystem;
namespace {

using internal::Measure;
using internal::Measured;

// Records each timed operation, and the process's peak RSS after it.
class Recorder {
 public:
  explicit Recorder(BenchReport* report) : report_(report) {}
  void Add(const std::string& name, const Measured& m, BenchOperation::Result result = {}) {
    report_->operations.push_back({name, m, nodes_, std::move(result)});
    report_->peak_rss_bytes = std::max(report_->peak_rss_bytes, internal::PeakRssBytes());
  }
  void SetNodes(std::size_t nodes) { nodes_ = static_cast<double>(std::max<std::size_t>(nodes, 1)); }

 private:
  BenchReport* report_;
  double nodes_ = 1;
};

void AddEllipseMasks(TopologicalMap* map) {
  for (std::size_t i = 0; i < map->NumNodes(); ++i) {
    const Node& n = map->nodes[i];
    const Frame& f = map->frames[n.frame.value];
    map->segments[i] = MakeSegment(internal::EllipseMask(f.height, f.width, n.x, n.y, 18.f, 12.f));
  }
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> EndpointPairs(std::vector<Edge> edges) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  out.reserve(edges.size());
  for (const Edge& e : edges) out.emplace_back(e.source.value, e.target.value);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

BenchReport RunBench(const BenchCommand& c) {
  const bool synthetic = c.map.empty();
  Require(synthetic != (c.synthetic_nodes == 0),
          "give exactly one of --map and --synthetic-nodes");
  Require(c.min_seconds >= 0, "--min-seconds must be >= 0");
  TopologicalMap map;
  BenchReport out;
  GraphOptions& graph = out.inputs.graph;
  Recorder report(&out);
  if (synthetic) {
    Require(c.nodes_per_frame >= 1, "--nodes-per-frame must be >= 1");
    Require(c.dim >= 1, "--dim must be >= 1");
    const std::uint64_t frames =
        (c.synthetic_nodes + static_cast<std::uint64_t>(c.nodes_per_frame) - 1) / c.nodes_per_frame;
    Require(frames >= 2 && frames < (1u << 31),
            fmt::format("--synthetic-nodes {}: need at least two frames of --nodes-per-frame {}",
                        c.synthetic_nodes, c.nodes_per_frame));
    SyntheticMapOptions o;
    o.frames = static_cast<int>(frames);
    o.nodes_per_frame = c.nodes_per_frame;
    o.descriptor_dim = c.dim;
    o.seed = c.seed;
    o.build_edges = false;  // timed below
    report.SetNodes(frames * static_cast<std::uint64_t>(c.nodes_per_frame));
    report.Add("generate", Measure([&] {
                 map = MakeSyntheticMap(o);
                 if (c.masks) AddEllipseMasks(&map);
               }, 0, 1));
    out.source = "synthetic";
  } else {
    report.Add("load_input", Measure([&] { map = LoadMap(c.map); }, 0, 1));
    // Maps that record no build options (synthetic ones) used the defaults.
    graph = BuildOptionsOf(map).graph;
    out.source = c.map;
  }
  report.SetNodes(map.NumNodes());
  Require(map.NumFrames() >= 2, "bench: the map needs at least two frames");
  const std::uint32_t last_frame = static_cast<std::uint32_t>(map.NumFrames() - 1);

  // Intra (Delaunay or complete) and inter (Eq. 1) edges from the map's
  // centroids and descriptors.
  std::vector<Edge> built;
  std::size_t intra_count = 0;
  // (Each Measure runs before its result is read: C++ leaves the order of
  // evaluation of function arguments unspecified.)
  const Measured build = Measure([&] {
    built = BuildIntraEdges(map, graph.intra_mode);
    intra_count = built.size();
    std::vector<Edge> inter = BuildInterEdges(map, graph);
    built.insert(built.end(), inter.begin(), inter.end());
  }, c.min_seconds);
  report.Add("build_edges", build, BenchOperation::Edges{intra_count, built.size() - intra_count});
  if (synthetic) {
    map.edges = std::move(built);
  } else {
    out.rebuilt_edges_match_stored = EndpointPairs(built) == EndpointPairs(map.edges);
    built = {};
  }

  double h2_checksum = 0;
  // H^1 and H^2 (AggregateLayers: no copy of H^0, like the numpy side).
  std::vector<Matrix> h;
  const Measured aggregate = Measure([&] {
    h = {};
    h = AggregateLayers(map.descriptors, map.edges, 2);
  }, c.min_seconds);
  h2_checksum = h.back().cast<double>().sum();
  h = {};
  report.Add("aggregate_2_layers", aggregate, BenchOperation::Aggregation{h2_checksum});

  const std::pair<NodeId, NodeId> first = map.FrameNodes(FrameId(0));
  const std::pair<NodeId, NodeId> last = map.FrameNodes(FrameId(last_frame));
  Require(first.first < first.second && last.first < last.second,
          "bench: the first and last frames must have nodes");
  const NodeId source = first.first;
  const NodeId target(last.second.value - 1);
  std::unique_ptr<Planner> dt;
  for (PlanMode mode : {PlanMode::kIntraDt, PlanMode::kIntraAll}) {
    const std::string name = PlanModeName(mode);
    std::unique_ptr<Planner> planner;
    report.Add("planner_build_" + name, Measure([&] {
                 planner = std::make_unique<Planner>(map, mode);
               }, c.min_seconds));
    PlanResult plan;
    const Measured m = Measure([&] { plan = planner->Plan({source}, {target}); }, c.min_seconds);
    report.Add("plan_" + name, m, BenchOperation::Plan{plan.status, plan.cost, plan.nodes.size()});
    if (mode == PlanMode::kIntraDt) dt = std::move(planner);
  }

  const std::vector<NodeId> goals = dt->NodesOfFrame(FrameId(last_frame));
  std::vector<int> dist;
  const Measured distances = Measure([&] { dist = dt->DistancesTo(goals); }, c.min_seconds);
  std::size_t reached = 0;
  std::uint64_t dist_sum = 0;
  int dist_max = 0;
  for (int d : dist) {
    if (d == Planner::kUnreachable) continue;
    ++reached;
    dist_sum += static_cast<std::uint64_t>(d);
    dist_max = std::max(dist_max, d);
  }
  report.Add("distances_to_goal", distances,
             BenchOperation::Distances{reached, dist_sum, dist_max,
                                       dist[source.value] == Planner::kUnreachable ? -1 : dist[source.value]});

  const FrameId query_frame(last_frame / 2);
  const auto [q_lo, q_hi] = map.FrameNodes(query_frame);
  const Matrix queries = map.descriptors.middleRows(q_lo.value, q_hi.value - q_lo.value);
  std::vector<RetrievalHit> hits;
  const Measured retrieval =
      Measure([&] { hits = RetrieveBest(queries, map.descriptors); }, c.min_seconds);
  BenchOperation::Retrieval retrieved;
  for (const RetrievalHit& h : hits) retrieved.hits.push_back(h.index);
  report.Add("retrieval", retrieval, std::move(retrieved));

  const bool keep = !c.save_map.empty();
  const std::string path = keep ? c.save_map
                                : (fs::temp_directory_path() /
                                   fmt::format("robohop_bench_{}.db", ::getpid())).string();
  Require(!keep || !fs::exists(path), path + ": file exists (--save-map never overwrites)");
  report.Add("save_map", Measure([&] { SaveNewMap(map, path); }, 0, 1));
  const double file_bytes = static_cast<double>(fs::file_size(path));
  report.Add("load_map", Measure([&] { TopologicalMap back = LoadMap(path); }, 0, 1));
  if (!keep) fs::remove(path);

  out.map = {map.NumFrames(),
             map.NumNodes(),
             map.CountEdges(EdgeType::kIntra),
             map.CountEdges(EdgeType::kInter),
             static_cast<long>(map.descriptors.cols()),
             static_cast<double>(internal::MapMemoryBytes(map)),
             file_bytes};
  if (keep) out.map_file = path;
  out.inputs.source_node = source.value;
  out.inputs.target_node = target.value;
  out.inputs.goal_frame = last_frame;
  out.inputs.goal_nodes = goals.size();
  out.inputs.query_frame = query_frame.value;
  out.inputs.query_nodes = static_cast<long>(queries.rows());
  return out;
}

const BenchOperation* BenchReport::Find(const std::string& name) const {
  for (const BenchOperation& op : operations)
    if (op.name == name) return &op;
  return nullptr;
}

namespace {

struct ResultJsonOf {
  Json operator()(std::monostate) const { return Json::object(); }
  Json operator()(const BenchOperation::Edges& e) const {
    return {{"intra_edges", e.intra_edges}, {"inter_edges", e.inter_edges}};
  }
  Json operator()(const BenchOperation::Aggregation& a) const { return {{"h2_sum", a.h2_sum}}; }
  Json operator()(const BenchOperation::Plan& p) const {
    return {{"status", p.status == PlanResult::Status::kFound ? "found" : "unreachable"},
            {"cost", p.cost},
            {"path_nodes", p.path_nodes}};
  }
  Json operator()(const BenchOperation::Distances& d) const {
    return {{"reached", d.reached}, {"sum", d.sum}, {"max", d.max}, {"source", d.source}};
  }
  Json operator()(const BenchOperation::Retrieval& r) const {
    return {{"queries", r.hits.size()}, {"hits", r.hits}};
  }
};

}  // namespace

Json ResultJson(const BenchReport& r) {
  Json out;
  out["source"] = r.source;
  if (r.rebuilt_edges_match_stored) out["rebuilt_edges_match_stored"] = *r.rebuilt_edges_match_stored;
  Json ops = Json::array();
  for (const BenchOperation& op : r.operations) {
    const Measured& m = op.time;
    ops.push_back({{"name", op.name},
                   {"seconds", m.seconds},
                   {"median_seconds", m.median_seconds},
                   {"first_seconds", m.first_seconds},
                   {"cpu_seconds", m.cpu_seconds},
                   {"seconds_per_node", m.seconds / op.nodes},
                   {"runs", m.runs},
                   {"peak_rss_delta_bytes", m.peak_rss_delta},
                   {"peak_rss_delta_bytes_per_node", m.peak_rss_delta / op.nodes},
                   {"peak_exact", m.peak_exact},
                   {"result", std::visit(ResultJsonOf{}, op.result)}});
  }
  const double n = static_cast<double>(r.map.nodes);
  const BenchReport::Inputs& in = r.inputs;
  out["map"] = {{"frames", r.map.frames},
                {"nodes", r.map.nodes},
                {"intra_edges", r.map.intra_edges},
                {"inter_edges", r.map.inter_edges},
                {"dim", r.map.dim},
                {"in_memory_bytes", r.map.in_memory_bytes},
                {"in_memory_bytes_per_node", r.map.in_memory_bytes / n},
                {"file_bytes", r.map.file_bytes},
                {"file_bytes_per_node", r.map.file_bytes / n}};
  if (!r.map_file.empty()) out["map_file"] = r.map_file;
  out["inputs"] = {{"source_node", in.source_node},
                   {"target_node", in.target_node},
                   {"goal_frame", in.goal_frame},
                   {"goal_nodes", in.goal_nodes},
                   {"query_frame", in.query_frame},
                   {"query_nodes", in.query_nodes},
                   {"intra_mode", IntraModeName(in.graph.intra_mode)},
                   {"inter_window", in.graph.inter_window},
                   {"inter_threshold", in.graph.inter_threshold},
                   {"fallback_edge", in.graph.fallback_edge},
                   {"close_loop", in.graph.close_loop},
                   {"associate_all", in.graph.associate_all}};
  out["operations"] = ops;
  out["peak_rss_bytes"] = r.peak_rss_bytes;
  out["peak_rss_bytes_per_node"] = r.peak_rss_bytes / n;
  out["threads"] = r.threads;
  return out;
}

std::string FormatBench(const BenchReport& r) {
  const BenchReport::MapSize& m = r.map;
  const double n = static_cast<double>(m.nodes);
  std::string out = fmt::format(
      "bench ({}, one thread): {} frames, {} nodes, {}-dim descriptors, {} intra + {} inter edges\n", r.source,
      m.frames, m.nodes, m.dim, m.intra_edges, m.inter_edges);
  out += fmt::format("  {:<24} {:>11} {:>11} {:>5} {:>13} {:>10}\n", "operation", "time [ms]",
                     "ns/node", "runs", "peak +MiB", "B/node");
  for (const BenchOperation& op : r.operations) {
    const Measured& t = op.time;
    out += fmt::format("  {:<24} {:>11.3f} {:>11.1f} {:>5} {:>12.1f}{} {:>10.1f}\n", op.name, t.seconds * 1e3,
                       t.seconds / op.nodes * 1e9, t.runs, t.peak_rss_delta / (1 << 20),
                       t.peak_exact ? " " : "+", t.peak_rss_delta / op.nodes);
  }
  out += fmt::format(
      "  map file {:.1f} MiB ({:.0f} B/node), in memory {:.1f} MiB ({:.0f} B/node), "
      "process peak RSS {:.1f} MiB ({:.0f} B/node)\n",
      m.file_bytes / (1 << 20), m.file_bytes / n, m.in_memory_bytes / (1 << 20), m.in_memory_bytes / n,
      r.peak_rss_bytes / (1 << 20), r.peak_rss_bytes / n);
  if (r.rebuilt_edges_match_stored)
    out += fmt::format("  rebuilt edges match the stored ones: {}\n", *r.rebuilt_edges_match_stored ? "yes" : "no");
  if (!r.map_file.empty()) out += fmt::format("  map saved to {}\n", r.map_file);
  return out;
}

}  // namespace robohop::cli
