// robohop bench and robohop export: the typed functions, the binary, and the
// edge-list contract (the ids `plan --json` reports are the exported ids).
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>
#include <variant>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "robohop/cli/bench_measure.h"
#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/testing/testing.h"

namespace robohop::cli {
namespace {

const Json& Op(const Json& bench, const std::string& name) {
  for (const Json& op : bench["operations"])
    if (op["name"] == name) return op;
  throw std::runtime_error("no operation " + name);
}

BenchCommand SmallBench() {
  BenchCommand c;
  c.synthetic_nodes = 1000;  // 20 frames of 50
  c.dim = 32;
  c.min_seconds = 0;
  return c;
}

// The typed report: each operation's timing and what it computed, the map's
// sizes and the inputs' conventions.
TEST(Bench, TypedReportOfASyntheticMap) {
  const BenchReport r = RunBench(SmallBench());
  EXPECT_EQ(r.source, "synthetic");
  EXPECT_EQ(r.threads, 1);
  ASSERT_EQ(r.operations.size(), 11u);
  EXPECT_EQ(r.operations.front().name, "generate");
  EXPECT_EQ(r.operations.back().name, "load_map");
  EXPECT_EQ(r.map.nodes, 1000u);
  EXPECT_EQ(r.map.frames, 20u);
  EXPECT_EQ(r.map.dim, 32);
  EXPECT_EQ(r.inputs.source_node, 0u);
  EXPECT_EQ(r.inputs.target_node, 999u);
  EXPECT_EQ(r.inputs.goal_frame, 19u);
  EXPECT_EQ(r.inputs.goal_nodes, 50u);
  EXPECT_EQ(r.inputs.query_nodes, 50);
  EXPECT_FALSE(r.rebuilt_edges_match_stored);  // only for a map file
  EXPECT_TRUE(r.map_file.empty());
  EXPECT_GT(r.peak_rss_bytes, 0.0);
  ASSERT_NE(r.Find("build_edges"), nullptr);
  EXPECT_EQ(r.Find("no such operation"), nullptr);
  const auto& edges = std::get<BenchOperation::Edges>(r.Find("build_edges")->result);
  EXPECT_EQ(edges.intra_edges, r.map.intra_edges);
  EXPECT_EQ(edges.inter_edges, r.map.inter_edges);
  const auto& dt = std::get<BenchOperation::Plan>(r.Find("plan_intra-dt")->result);
  EXPECT_EQ(dt.status, PlanResult::Status::kFound);
  EXPECT_GT(dt.path_nodes, 0u);
  const auto& d = std::get<BenchOperation::Distances>(r.Find("distances_to_goal")->result);
  EXPECT_EQ(d.reached, 1000u);
  EXPECT_LE(d.source, dt.cost);
  const auto& hits = std::get<BenchOperation::Retrieval>(r.Find("retrieval")->result).hits;
  ASSERT_EQ(hits.size(), 50u);
  EXPECT_EQ(hits.front(), static_cast<int>(r.inputs.query_frame) * 50);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(r.Find("save_map")->result));
  for (const BenchOperation& op : r.operations) {
    EXPECT_GE(op.time.runs, 1) << op.name;
    EXPECT_EQ(op.nodes, 1000.0) << op.name;
  }
  // The JSON is written from it.
  const Json j = ResultJson(r);
  EXPECT_EQ(j["operations"].size(), r.operations.size());
  EXPECT_EQ(Op(j, "retrieval")["result"]["hits"], hits);
  EXPECT_EQ(Op(j, "retrieval")["result"]["queries"], 50);
  EXPECT_EQ(Op(j, "plan_intra-dt")["result"]["status"], "found");
  EXPECT_EQ(Op(j, "load_map")["result"], Json::object());
  EXPECT_EQ(j["peak_rss_bytes"].get<double>(), r.peak_rss_bytes);
  EXPECT_FALSE(j.contains("rebuilt_edges_match_stored"));
}

TEST(Bench, SyntheticMapReportsEveryOperation) {
  const BenchReport report = RunBench(SmallBench());
  const Json r = ResultJson(report);
  for (const char* name : {"generate", "build_edges", "aggregate_2_layers", "planner_build_intra-dt",
                           "plan_intra-dt", "planner_build_intra-all", "plan_intra-all",
                           "distances_to_goal", "retrieval", "save_map", "load_map"}) {
    const Json& op = Op(r, name);
    EXPECT_GE(op["seconds"].get<double>(), 0.0) << name;
    EXPECT_GE(op["runs"].get<int>(), 1) << name;
    EXPECT_LE(op["seconds"].get<double>(), op["median_seconds"].get<double>()) << name;
    EXPECT_NEAR(op["seconds_per_node"].get<double>() * 1000, op["seconds"].get<double>(), 1e-12);
  }
  EXPECT_EQ(r["map"]["nodes"], 1000);
  EXPECT_EQ(r["map"]["frames"], 20);
  EXPECT_EQ(r["inputs"]["source_node"], 0);
  EXPECT_EQ(r["inputs"]["target_node"], 999);
  EXPECT_EQ(r["inputs"]["goal_nodes"], 50);
  // Edges were built by the timed operation and are the map's edges.
  const Json& build = Op(r, "build_edges")["result"];
  EXPECT_EQ(build["intra_edges"], r["map"]["intra_edges"]);
  EXPECT_EQ(build["inter_edges"], r["map"]["inter_edges"]);
  EXPECT_GT(r["map"]["inter_edges"].get<int>(), 0);
  // Intra-All never costs more hops than Intra-DT (it has a superset of paths).
  const Json& dt = Op(r, "plan_intra-dt")["result"];
  const Json& all = Op(r, "plan_intra-all")["result"];
  ASSERT_EQ(dt["status"], "found");
  ASSERT_EQ(all["status"], "found");
  EXPECT_LE(all["cost"].get<int>(), dt["cost"].get<int>());
  // Every node of a connected synthetic map reaches the goal frame; goal nodes at 0.
  const Json& d = Op(r, "distances_to_goal")["result"];
  EXPECT_EQ(d["reached"], 1000);
  // The source's distance to the nearest goal node is at most its plan cost
  // to one particular goal node.
  EXPECT_GE(d["source"].get<int>(), 0);
  EXPECT_LE(d["source"].get<int>(), dt["cost"].get<int>());
  EXPECT_GE(d["max"].get<int>(), d["source"].get<int>());
  // Each query segment is in the map, so it retrieves itself.
  const Json& hits = Op(r, "retrieval")["result"]["hits"];
  const int q0 = r["inputs"]["query_frame"].get<int>() * 50;
  ASSERT_EQ(hits.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(hits[i], q0 + i);
  // A 32-dim float descriptor alone is 128 bytes per node; masks add more.
  EXPECT_GT(r["map"]["file_bytes_per_node"].get<double>(), 128.0);
  EXPECT_GT(r["map"]["in_memory_bytes_per_node"].get<double>(), 128.0);
  EXPECT_NE(FormatBench(report).find("bench (synthetic, one thread): 20 frames, 1000 nodes"), std::string::npos);
}

TEST(Bench, RejectsBadArguments) {
  BenchCommand neither;
  EXPECT_THROW(RunBench(neither), Error);
  BenchCommand both = SmallBench();
  both.map = "x.db";
  EXPECT_THROW(RunBench(both), Error);
  BenchCommand one_frame = SmallBench();
  one_frame.synthetic_nodes = 50;
  EXPECT_THROW(RunBench(one_frame), Error);
  BenchCommand missing;
  missing.map = "/nonexistent/robohop.db";
  EXPECT_THROW(RunBench(missing), Error);
}

// bench --save-map, then bench --map on the saved file, export it, and check
// that `plan` ids and edges are the exported ones.
TEST(BenchAndExport, SavedMapExportsWithPlanIds) {
  testing::TempDir tmp;
  BenchCommand c = SmallBench();
  c.save_map = tmp.File("m.db");
  const Json synthetic = ResultJson(RunBench(c));
  EXPECT_THROW(RunBench(c), Error);  // --save-map never overwrites

  BenchCommand on_file;
  on_file.map = c.save_map;
  on_file.min_seconds = 0;
  const BenchReport real_report = RunBench(on_file);
  EXPECT_EQ(real_report.rebuilt_edges_match_stored, std::optional<bool>(true));
  EXPECT_EQ(real_report.source, c.save_map);
  EXPECT_EQ(real_report.operations.front().name, "load_input");
  const Json real = ResultJson(real_report);
  EXPECT_TRUE(real["rebuilt_edges_match_stored"].get<bool>());
  EXPECT_EQ(Op(real, "plan_intra-dt")["result"]["cost"],
            Op(synthetic, "plan_intra-dt")["result"]["cost"]);
  EXPECT_EQ(Op(real, "distances_to_goal")["result"], Op(synthetic, "distances_to_goal")["result"]);

  const ExportReport ex = RunExport({c.save_map, tmp.File("m.edgelist"), ""});
  EXPECT_EQ(ex.format, ExportFormat::kEdgelist);
  std::set<std::tuple<std::uint32_t, std::uint32_t, std::string, int>> edges;
  std::ifstream in(tmp.File("m.edgelist"));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::uint32_t s, t;
    std::string type;
    int w;
    ASSERT_TRUE(f >> s >> t >> type >> w) << line;
    edges.emplace(s, t, type, w);
  }
  EXPECT_EQ(edges.size(), synthetic["map"]["intra_edges"].get<std::size_t>() +
                              synthetic["map"]["inter_edges"].get<std::size_t>());

  PlanCommand p;
  p.map = c.save_map;
  p.endpoints.from_node = synthetic["inputs"]["source_node"].get<std::uint32_t>();
  p.endpoints.to_node = synthetic["inputs"]["target_node"].get<std::uint32_t>();
  const Json plan = ResultJson(RunPlan(p));
  ASSERT_EQ(plan["status"], "found");
  EXPECT_EQ(plan["cost"], Op(synthetic, "plan_intra-dt")["result"]["cost"]);
  int cost = 0;
  for (const Json& e : plan["edges"]) {
    std::uint32_t a = e["source"], b = e["target"];
    if (a > b) std::swap(a, b);
    EXPECT_TRUE(edges.count({a, b, e["type"].get<std::string>(), e["weight"].get<int>()}))
        << a << " " << b;
    cost += e["weight"].get<int>();
  }
  EXPECT_EQ(cost, plan["cost"].get<int>());
  for (std::size_t i = 0; i + 1 < plan["nodes"].size(); ++i) {
    EXPECT_EQ(plan["nodes"][i]["node"], plan["edges"][i]["source"]);
    EXPECT_EQ(plan["nodes"][i + 1]["node"], plan["edges"][i]["target"]);
  }

  for (const char* name : {"m.graphml", "m.npz"}) {
    const ExportReport r = RunExport({c.save_map, tmp.File(name), ""});
    EXPECT_GT(r.bytes, 1000u) << name;
  }
  EXPECT_EQ(RunExport({c.save_map, tmp.File("x.out"), "npz"}).format, ExportFormat::kNpz);
  EXPECT_THROW(RunExport({c.save_map, tmp.File("x.out"), ""}), Error);
  EXPECT_THROW(RunExport({c.save_map, tmp.File("x.out"), "gexf"}), Error);
  // Without --output: the map's path with the format's extension.
  const ExportReport by_format = RunExport({c.save_map, "", "graphml"});
  EXPECT_EQ(by_format.output, tmp.File("m.graphml"));
  EXPECT_THROW(RunExport({c.save_map, "", ""}), Error);
}

TEST(EllipseMask, MatchesThePixelTest) {
  for (auto [cx, cy] : {std::pair{10.f, 8.f}, std::pair{0.f, 0.f}, std::pair{39.f, 29.f},
                        std::pair{20.3f, 15.7f}}) {
    const RleMask m = internal::EllipseMask(30, 40, cx, cy, 6.f, 4.f);
    std::uint64_t sum = 0;
    for (std::uint32_t v : m.counts) sum += v;
    ASSERT_EQ(sum, 30u * 40u);
    const cv::Mat decoded = DecodeMask(m);
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 40; ++x) {
        const float u = (x - cx) / 6.f, v = (y - cy) / 4.f;
        EXPECT_EQ(decoded.at<std::uint8_t>(y, x) != 0, u * u + v * v <= 1.f + 1e-5f)
            << x << "," << y << " centre " << cx << "," << cy;
      }
  }
  // A mask that fills whole columns continues its run across them.
  const RleMask tall = internal::EllipseMask(4, 10, 5.f, 1.5f, 2.f, 100.f);
  EXPECT_EQ(tall.counts.size(), 3u);
}

TEST(MapMemoryBytes, CountsDescriptorsAndMasks) {
  TopologicalMap map;
  const std::size_t empty = internal::MapMemoryBytes(map);
  map.descriptors.resize(100, 64);
  EXPECT_GE(internal::MapMemoryBytes(map), empty + 100 * 64 * 4);
}

TEST(ExportCli, BinaryExportsAndBenches) {
  testing::TempDir tmp;
  const std::string bin = ROBOHOP_BIN;
  auto run = [&](const std::string& args) {
    return std::system((bin + " " + args + " >" + tmp.File("out.txt") + " 2>&1").c_str());
  };
  ASSERT_EQ(run("bench --synthetic-nodes 300 --nodes-per-frame 30 --dim 16 --min-seconds 0 --save-map " +
                tmp.File("m.db")), 0);
  ASSERT_EQ(run("export " + tmp.File("m.db") + " -o " + tmp.File("m.txt") + " --format edgelist --json"), 0);
  std::ifstream out(tmp.File("out.txt"));
  std::stringstream ss;
  ss << out.rdbuf();
  const Json r = Json::parse(ss.str());
  EXPECT_EQ(r["nodes"], 300);
  EXPECT_EQ(r["format"], "edgelist");
  EXPECT_NE(run("export " + tmp.File("m.db") + " -o " + tmp.File("m.bin")), 0);  // unknown extension
  EXPECT_NE(run("bench --synthetic-nodes 300 --map " + tmp.File("m.db")), 0);    // both
}

// bench/peer/peer_ops.py (the networkx/scipy/numpy side of the peer
// comparison) on a small export computes what robohop computes.
TEST(PeerOps, AgreesWithRobohopOnASmallMap) {
  if (std::system("/usr/bin/python3 -c 'import numpy, scipy, networkx' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 lacks numpy, scipy or networkx "
                    "(apt install python3-numpy python3-scipy python3-networkx)";
  testing::TempDir tmp;
  BenchCommand c = SmallBench();
  c.save_map = tmp.File("m.db");
  const Json ours = ResultJson(RunBench(c));
  RunExport({c.save_map, tmp.File("m.npz"), ""});
  const std::string cmd = std::string("/usr/bin/python3 ") + ROBOHOP_SOURCE_DIR +
                          "/bench/peer/peer_ops.py " + tmp.File("m.npz") +
                          " --threshold " + std::to_string(ours["inputs"]["inter_threshold"].get<double>()) +
                          " --min-seconds 0 --allpairs-budget 0.01 > " + tmp.File("peer.json");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(tmp.File("peer.json"));
  const Json peer = Json::parse(in);
  const Json& p = peer["operations"];
  EXPECT_EQ(p["build_edges"]["result"]["intra_edges"], Op(ours, "build_edges")["result"]["intra_edges"]);
  EXPECT_EQ(p["build_edges"]["result"]["inter_edges"], Op(ours, "build_edges")["result"]["inter_edges"]);
  EXPECT_TRUE(p["build_edges"]["result"]["inter_match_stored"].get<bool>());
  EXPECT_EQ(p["plan"]["result"]["cost"], Op(ours, "plan_intra-dt")["result"]["cost"]);
  EXPECT_EQ(p["plan_shortest_path"]["result"]["cost"], Op(ours, "plan_intra-dt")["result"]["cost"]);
  for (const char* k : {"reached", "sum", "max", "source"})
    EXPECT_EQ(p["distances_to_goal"]["result"][k], Op(ours, "distances_to_goal")["result"][k]) << k;
  EXPECT_EQ(p["retrieval"]["result"]["hits"], Op(ours, "retrieval")["result"]["hits"]);
  EXPECT_NEAR(p["aggregate_2_layers"]["result"]["h2_sum"].get<double>(),
              Op(ours, "aggregate_2_layers")["result"]["h2_sum"].get<double>(), 1e-3);
  EXPECT_NEAR(p["aggregate_2_layers_dense"]["result"]["h2_sum"].get<double>(),
              Op(ours, "aggregate_2_layers")["result"]["h2_sum"].get<double>(), 1e-3);
  EXPECT_GT(p["all_pairs_precompute"]["seconds"].get<double>(), 0.0);
}

}  // namespace
}  // namespace robohop::cli
