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

class Report {
 public:
  explicit Report(std::size_t nodes) : nodes_(static_cast<double>(std::max<std::size_t>(nodes, 1))) {}
  void Add(const std::string& name, const Measured& m, Json result = Json::object()) {
    ops_.push_back({{"name", name},
                    {"seconds", m.seconds},
                    {"median_seconds", m.median_seconds},
                    {"first_seconds", m.first_seconds},
                    {"seconds_per_node", m.seconds / nodes_},
                    {"runs", m.runs},
                    {"peak_rss_delta_bytes", m.peak_rss_delta},
                    {"peak_rss_delta_bytes_per_node", m.peak_rss_delta / nodes_},
                    {"peak_exact", m.peak_exact},
                    {"result", std::move(result)}});
    peak_ = std::max(peak_, internal::PeakRssBytes());
  }
  void SetNodes(std::size_t nodes) { nodes_ = static_cast<double>(std::max<std::size_t>(nodes, 1)); }
  Json ops() const { return ops_; }
  double peak() const { return peak_; }

 private:
  double nodes_;
  Json ops_ = Json::array();
  double peak_ = 0;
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

Json RunBench(const BenchCommand& c) {
  const bool synthetic = c.map.empty();
  Require(synthetic != (c.synthetic_nodes == 0),
          "give exactly one of --map and --synthetic-nodes");
  Require(c.min_seconds >= 0, "--min-seconds must be >= 0");
  TopologicalMap map;
  GraphOptions graph;
  Report report(0);
  Json out;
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
    out["source"] = "synthetic";
  } else {
    report.Add("load_input", Measure([&] { map = LoadMap(c.map); }, 0, 1));
    // Maps that record no build options (synthetic ones) used the defaults.
    graph = BuildOptionsOf(map).graph;
    out["source"] = c.map;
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
  report.Add("build_edges", build,
             {{"intra_edges", intra_count}, {"inter_edges", built.size() - intra_count}});
  if (synthetic) {
    map.edges = std::move(built);
  } else {
    out["rebuilt_edges_match_stored"] = EndpointPairs(built) == EndpointPairs(map.edges);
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
  report.Add("aggregate_2_layers", aggregate, {{"h2_sum", h2_checksum}});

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
    report.Add("plan_" + name, m,
               {{"status", plan.status == PlanResult::Status::kFound ? "found" : "unreachable"},
                {"cost", plan.cost},
                {"path_nodes", plan.nodes.size()}});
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
             {{"reached", reached}, {"sum", dist_sum}, {"max", dist_max},
              {"source", dist[source.value] == Planner::kUnreachable ? -1 : dist[source.value]}});

  const FrameId query_frame(last_frame / 2);
  const auto [q_lo, q_hi] = map.FrameNodes(query_frame);
  const Matrix queries = map.descriptors.middleRows(q_lo.value, q_hi.value - q_lo.value);
  std::vector<RetrievalHit> hits;
  const Measured retrieval =
      Measure([&] { hits = RetrieveBest(queries, map.descriptors); }, c.min_seconds);
  Json hit_ids = Json::array();
  for (const RetrievalHit& h : hits) hit_ids.push_back(h.index);
  report.Add("retrieval", retrieval, {{"queries", hits.size()}, {"hits", hit_ids}});

  const bool keep = !c.save_map.empty();
  const std::string path = keep ? c.save_map
                                : (fs::temp_directory_path() /
                                   fmt::format("robohop_bench_{}.db", ::getpid())).string();
  Require(!keep || !fs::exists(path), path + ": file exists (--save-map never overwrites)");
  report.Add("save_map", Measure([&] { SaveNewMap(map, path); }, 0, 1));
  const double file_bytes = static_cast<double>(fs::file_size(path));
  report.Add("load_map", Measure([&] { TopologicalMap back = LoadMap(path); }, 0, 1));
  if (!keep) fs::remove(path);

  const double n = static_cast<double>(map.NumNodes());
  const double mem = static_cast<double>(internal::MapMemoryBytes(map));
  out["map"] = {{"frames", map.NumFrames()},
                {"nodes", map.NumNodes()},
                {"intra_edges", map.CountEdges(EdgeType::kIntra)},
                {"inter_edges", map.CountEdges(EdgeType::kInter)},
                {"dim", map.descriptors.cols()},
                {"in_memory_bytes", mem},
                {"in_memory_bytes_per_node", mem / n},
                {"file_bytes", file_bytes},
                {"file_bytes_per_node", file_bytes / n}};
  if (keep) out["map_file"] = path;
  out["inputs"] = {{"source_node", source.value},
                   {"target_node", target.value},
                   {"goal_frame", last_frame},
                   {"goal_nodes", goals.size()},
                   {"query_frame", query_frame.value},
                   {"query_nodes", queries.rows()},
                   {"intra_mode", IntraModeName(graph.intra_mode)},
                   {"inter_window", graph.inter_window},
                   {"inter_threshold", graph.inter_threshold},
                   {"fallback_edge", graph.fallback_edge},
                   {"close_loop", graph.close_loop},
                   {"associate_all", graph.associate_all}};
  out["operations"] = report.ops();
  out["peak_rss_bytes"] = report.peak();
  out["peak_rss_bytes_per_node"] = report.peak() / n;
  out["threads"] = 1;
  return out;
}

std::string FormatBench(const Json& r) {
  const Json& m = r["map"];
  std::string out = fmt::format(
      "bench ({}, one thread): {} frames, {} nodes, {}-dim descriptors, {} intra + {} inter edges\n",
      r["source"].get<std::string>(), m["frames"].get<std::size_t>(), m["nodes"].get<std::size_t>(),
      m["dim"].get<long>(), m["intra_edges"].get<std::size_t>(), m["inter_edges"].get<std::size_t>());
  out += fmt::format("  {:<24} {:>11} {:>11} {:>5} {:>13} {:>10}\n", "operation", "time [ms]",
                     "ns/node", "runs", "peak +MiB", "B/node");
  for (const Json& op : r["operations"]) {
    const double peak = op["peak_rss_delta_bytes"].get<double>();
    out += fmt::format("  {:<24} {:>11.3f} {:>11.1f} {:>5} {:>12.1f}{} {:>10.1f}\n",
                       op["name"].get<std::string>(), op["seconds"].get<double>() * 1e3,
                       op["seconds_per_node"].get<double>() * 1e9, op["runs"].get<int>(),
                       peak / (1 << 20), op["peak_exact"].get<bool>() ? " " : "+",
                       op["peak_rss_delta_bytes_per_node"].get<double>());
  }
  out += fmt::format(
      "  map file {:.1f} MiB ({:.0f} B/node), in memory {:.1f} MiB ({:.0f} B/node), "
      "process peak RSS {:.1f} MiB ({:.0f} B/node)\n",
      m["file_bytes"].get<double>() / (1 << 20), m["file_bytes_per_node"].get<double>(),
      m["in_memory_bytes"].get<double>() / (1 << 20), m["in_memory_bytes_per_node"].get<double>(),
      r["peak_rss_bytes"].get<double>() / (1 << 20), r["peak_rss_bytes_per_node"].get<double>());
  if (r.contains("rebuilt_edges_match_stored"))
    out += fmt::format("  rebuilt edges match the stored ones: {}\n",
                       r["rebuilt_edges_match_stored"].get<bool>() ? "yes" : "no");
  if (r.contains("map_file")) out += fmt::format("  map saved to {}\n", r["map_file"].get<std::string>());
  return out;
}

}  // namespace robohop::cli
