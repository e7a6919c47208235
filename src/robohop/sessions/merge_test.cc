#include "robohop/sessions/merge.h"

#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop::sessions {
namespace {

using testing::ExpectErrorContaining;
using testing::ExpectMapsEqual;
using testing::MakeTestMap;

MergeInput In(TopologicalMap map, const std::string& label) { return MergeInput{std::move(map), label}; }

TopologicalMap TestMap(std::uint32_t seed, int frames = 4, int sessions = 0) {
  return MakeTestMap({.frames = frames, .nodes_per_frame = 3, .sessions = sessions, .seed = seed});
}

// The demo sequence's frames [first, last) mapped as one map, its frames
// named after their place in the sequence (so that two maps of different
// frames get different session ids).
const std::vector<cv::Mat>& DemoImages() {
  static const std::vector<cv::Mat> images = [] {
    simulation::DemoSequenceOptions o;
    o.frames = 24;
    return simulation::RenderDemoSequence(o);
  }();
  return images;
}
TopologicalMap DemoMap(int first, int last) {
  const std::vector<cv::Mat> part(DemoImages().begin() + first, DemoImages().begin() + last);
  TopologicalMap map = BuildMapFromImages(part, MapBuildOptions{});
  for (Frame& f : map.frames) f.source_path = "demo/f" + std::to_string(first + f.id.value) + ".png";
  return map;
}

std::size_t Count(const TopologicalMap& map, EdgeType type) { return map.CountEdges(type); }

TEST(MergeOptions, DefaultsValidAndTheLinkAndStaleGroupsAreDeclared) {
  MergeOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  const std::vector<std::string> names = fields::Names<MergeOptions>();
  EXPECT_NE(std::find(names.begin(), names.end(), "require_connected"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "link.candidate_frames"), names.end());
  o.link.candidate_frames = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("link.candidate_frames"), std::string::npos) << error;
  ExpectErrorContaining([&] { Merger m(o); }, {"link.candidate_frames"});
  // The stale group (sessions/stale.h), declared once there.
  EXPECT_NE(std::find(names.begin(), names.end(), "stale.min_verified_pairs"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "stale.reobserved_similarity"), names.end());
  o = MergeOptions{};
  o.stale.reobserved_offset = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("stale.reobserved_offset"), std::string::npos) << error;
}

TEST(MergeMaps, AppendsSessionsKeepingTheFirstMapsIdsAndEveryKey) {
  const TopologicalMap a = TestMap(1, 4), b = TestMap(2, 5);
  const MergeResult r = MergeMaps({In(a, "runs/a.db"), In(b, "runs/b.db")}, MergeOptions{});
  const TopologicalMap& m = r.map;
  ASSERT_EQ(m.NumSessions(), 2u);
  ASSERT_EQ(m.NumFrames(), 9u);
  ASSERT_EQ(m.NumNodes(), a.NumNodes() + b.NumNodes());
  // Records made for maps without: storage's, named by the files' stems.
  EXPECT_EQ(m.sessions[0].id, ImplicitSession(a, "runs/a.db").id);
  EXPECT_EQ(m.sessions[0].name, "a");
  EXPECT_EQ(m.sessions[1].name, "b");
  EXPECT_EQ(m.sessions[1].descriptor_dim, b.descriptors.cols());
  // The first map's ids and content are unchanged.
  for (std::size_t i = 0; i < a.NumNodes(); ++i) {
    EXPECT_EQ(m.nodes[i].frame, a.nodes[i].frame);
    EXPECT_EQ(m.nodes[i].x, a.nodes[i].x);
    EXPECT_TRUE(m.descriptors.row(static_cast<Eigen::Index>(i)) == a.descriptors.row(static_cast<Eigen::Index>(i)));
    EXPECT_EQ(m.segments[i].mask, a.segments[i].mask);
  }
  for (std::size_t i = 0; i < a.edges.size(); ++i) {
    EXPECT_EQ(m.edges[i].source, a.edges[i].source);
    EXPECT_EQ(m.edges[i].target, a.edges[i].target);
  }
  // Every node key is its key in its own map; the second map's nodes come after.
  for (std::size_t i = 0; i < b.NumNodes(); ++i) {
    const NodeId n(static_cast<std::uint32_t>(a.NumNodes() + i));
    EXPECT_EQ(m.KeyOf(n), (NodeKey{1, static_cast<std::uint32_t>(i)}));
    EXPECT_EQ(m.NodeOf({1, static_cast<std::uint32_t>(i)}), n);
    EXPECT_EQ(m.nodes[n.value].frame.value, b.nodes[i].frame.value + a.NumFrames());
    EXPECT_TRUE(m.descriptors.row(n.value) == b.descriptors.row(static_cast<Eigen::Index>(i)));
  }
  for (std::size_t i = 0; i < a.NumNodes(); ++i)
    EXPECT_EQ(m.KeyOf(NodeId(static_cast<std::uint32_t>(i))), (NodeKey{0, static_cast<std::uint32_t>(i)}));
  // Intra and inter edges stay in their session; only links cross.
  for (const Edge& e : m.edges) {
    const std::uint32_t sa = m.frames[m.nodes[e.source.value].frame.value].session;
    const std::uint32_t sb = m.frames[m.nodes[e.target.value].frame.value].session;
    EXPECT_EQ(sa != sb, e.type == EdgeType::kCrossSession);
  }
  EXPECT_EQ(Count(m, EdgeType::kIntra), Count(a, EdgeType::kIntra) + Count(b, EdgeType::kIntra));
  EXPECT_EQ(Count(m, EdgeType::kInter), Count(a, EdgeType::kInter) + Count(b, EdgeType::kInter));
  EXPECT_EQ(r.report.added_cross_session_edges, Count(m, EdgeType::kCrossSession));
  EXPECT_EQ(r.report.inputs, 2u);
  EXPECT_EQ(r.report.sessions_out, 2u);
  ASSERT_EQ(r.report.sessions.size(), 2u);
  EXPECT_FALSE(r.report.sessions[0].linked);
  EXPECT_TRUE(r.report.sessions[1].linked);
  EXPECT_EQ(r.report.sessions[1].input_label, "runs/b.db");
  EXPECT_EQ(r.report.sessions[1].frames, 5u);
  EXPECT_EQ(r.report.nodes, m.NumNodes());
  EXPECT_NO_THROW(m.Validate());
}

TEST(MergeMaps, MultiSessionInputsKeepTheirSessionsEdgesAndStaleMarks) {
  TopologicalMap a = TestMap(3, 4);
  TopologicalMap bc = TestMap(4, 6, 2);  // two sessions, cross-session edges between them
  bc.stale_nodes = {{NodeId(1), 1, 1}, {NodeId(10), 1, 0}};
  const std::size_t bc_cross = Count(bc, EdgeType::kCrossSession);
  ASSERT_GT(bc_cross, 0u);
  const MergeResult r = MergeMaps({In(a, "a.db"), In(bc, "bc.db")}, MergeOptions{});
  const TopologicalMap& m = r.map;
  ASSERT_EQ(m.NumSessions(), 3u);
  EXPECT_EQ(m.sessions[1].id, bc.sessions[0].id);
  EXPECT_EQ(m.sessions[2].id, bc.sessions[1].id);
  EXPECT_EQ(m.sessions[2].name, "session-1");
  const std::uint32_t offset = static_cast<std::uint32_t>(a.NumNodes());
  ASSERT_EQ(m.stale_nodes.size(), 2u);
  EXPECT_EQ(m.stale_nodes[0].node, NodeId(1 + offset));
  EXPECT_EQ(m.stale_nodes[0].last_seen_session, 2u);
  EXPECT_EQ(m.stale_nodes[1].node, NodeId(10 + offset));
  EXPECT_EQ(m.stale_nodes[1].stale_in_session, 1u);
  // Its own cross edges kept (with their inliers), none added between its sessions.
  std::size_t kept = 0;
  for (const SessionPairEdges& p : r.report.cross_session_edges) {
    if (p.a == 1 && p.b == 2) {
      EXPECT_EQ(p.edges, bc_cross);
      EXPECT_EQ(p.added, 0u);
      kept = p.edges;
    } else {
      EXPECT_EQ(p.a, 0u);  // added links go to the first input's session
      EXPECT_EQ(p.edges, p.added);
    }
  }
  EXPECT_EQ(kept, bc_cross);
  for (std::size_t i = 0; i < bc.edges.size(); ++i) {
    const Edge& e = m.edges[a.edges.size() + i];
    EXPECT_EQ(e.source.value, bc.edges[i].source.value + offset);
    EXPECT_EQ(e.inliers, bc.edges[i].inliers);
    EXPECT_EQ(e.type, bc.edges[i].type);
  }
  EXPECT_TRUE(r.report.sessions[2].linked);
  // Keys within each session unchanged.
  for (std::uint32_t i = 0; i < bc.NumNodes(); ++i) {
    const NodeKey k = bc.KeyOf(NodeId(i));
    EXPECT_EQ(m.KeyOf(NodeId(i + offset)), (NodeKey{k.session + 1, k.index}));
  }
}

TEST(MergeMaps, MergingTwoThenAThirdEqualsMergingThreeAtOnce) {
  // Three overlapping stretches of one sequence: each links to the ones
  // before it (real linking, not a stub).
  const TopologicalMap a = DemoMap(0, 8), b = DemoMap(5, 14), c = DemoMap(11, 20);
  const MergeResult ab = MergeMaps({In(a, "a.db"), In(b, "b.db")}, MergeOptions{});
  const MergeResult ab_c = MergeMaps({In(ab.map, "ab.db"), In(c, "c.db")}, MergeOptions{});
  const MergeResult abc = MergeMaps({In(a, "a.db"), In(b, "b.db"), In(c, "c.db")}, MergeOptions{});
  EXPECT_GT(ab.report.added_cross_session_edges, 0u);
  EXPECT_GT(ab_c.report.added_cross_session_edges, 0u);
  ExpectMapsEqual(abc.map, ab_c.map);
  EXPECT_EQ(Count(abc.map, EdgeType::kCrossSession), Count(ab_c.map, EdgeType::kCrossSession));
  // Node keys and session ids: those of each input.
  ASSERT_EQ(abc.map.NumSessions(), 3u);
  // (BuildMap gives a map its session record; a map without gets storage's.)
  EXPECT_EQ(abc.map.sessions[2].id, c.sessions.empty() ? ImplicitSession(c, "c.db").id : c.sessions[0].id);
  for (std::uint32_t i = 0; i < c.NumNodes(); ++i)
    EXPECT_EQ(abc.map.NodeOf({2, i}), NodeId(static_cast<std::uint32_t>(a.NumNodes() + b.NumNodes()) + i));
  EXPECT_TRUE(abc.report.Connected());
  EXPECT_EQ(abc.report.session_groups.size(), 1u);
}

TEST(MergeMaps, ASplitSequenceIsLinkedAtTheSplitAndRoundTripsThroughAFile) {
  const TopologicalMap a = DemoMap(0, 12), b = DemoMap(12, 24);
  const MergeResult r = MergeMaps({In(a, "first.db"), In(b, "second.db")}, MergeOptions{});
  ASSERT_GT(r.report.added_cross_session_edges, 0u);
  // Links join frames at the split (which frames link is LinkSession's, tested in links_test.cc).
  bool at_split = false;
  for (const Edge& e : r.map.edges) {
    if (e.type != EdgeType::kCrossSession) continue;
    const int fa = static_cast<int>(r.map.nodes[e.source.value].frame.value);
    const int fb = static_cast<int>(r.map.nodes[e.target.value].frame.value);
    at_split = at_split || (fa >= 9 && fb <= 14);
    EXPECT_GT(e.inliers, 0u);
  }
  EXPECT_TRUE(at_split);
  ASSERT_EQ(r.report.cross_session_edges.size(), 1u);
  EXPECT_EQ(r.report.cross_session_edges[0].edges, r.report.added_cross_session_edges);
  EXPECT_TRUE(r.report.disconnected_sessions.empty());
  testing::TempDir dir;
  SaveNewMap(r.map, dir.File("merged.db"));
  ExpectMapsEqual(r.map, LoadMap(dir.File("merged.db")));
}

TEST(MergeMaps, RefusesMismatchedMapsNamingBothFilesAndValues) {
  const TopologicalMap a = TestMap(1);
  TopologicalMap other = TestMap(2);
  other.descriptor_name = "dinov2_vits14";
  ExpectErrorContaining([&] { MergeMaps({In(a, "day.db"), In(other, "night.db")}, MergeOptions{}); },
                        {"night.db", "day.db", "'dinov2_vits14'", "'test-descriptor'", "descriptor"});
  other = MakeTestMap({.descriptor_dim = 16, .seed = 2});
  ExpectErrorContaining([&] { MergeMaps({In(a, "day.db"), In(other, "night.db")}, MergeOptions{}); },
                        {"night.db", "day.db", "descriptor dimension 16", "has 8"});
  other = MakeTestMap({.width = 48, .seed = 2});
  ExpectErrorContaining([&] { MergeMaps({In(a, "day.db"), In(other, "night.db")}, MergeOptions{}); },
                        {"night.db", "day.db", "processing size 48x30", "40x30"});
  other = TestMap(2);
  other.build_options_json = R"({"segmenter":{"method":"coco-rle","masks_dir":"m"}})";
  ExpectErrorContaining([&] { MergeMaps({In(a, "day.db"), In(other, "night.db")}, MergeOptions{}); },
                        {"night.db", "day.db", "segmenter 'coco-rle'", "'felzenszwalb'"});
  // The session of a multi-session input is named.
  TopologicalMap two = TestMap(3, 4, 2);
  two.sessions[1].descriptor_name = "npy";
  ExpectErrorContaining([&] { MergeMaps({In(a, "day.db"), In(two, "two.db")}, MergeOptions{}); },
                        {"two.db (session 1)", "'npy'", "day.db"});
}

TEST(MergeMaps, RefusesASessionAlreadyInTheOutputNamingIt) {
  const TopologicalMap a = TestMap(1), bc = TestMap(2, 6, 2);
  ExpectErrorContaining([&] { MergeMaps({In(a, "a.db"), In(a, "copy.db")}, MergeOptions{}); },
                        {"already in the output", ImplicitSession(a, "copy.db").id, "a.db", "copy.db"});
  ExpectErrorContaining([&] { MergeMaps({In(a, "a.db"), In(bc, "bc.db"), In(bc, "bc2.db")}, MergeOptions{}); },
                        {"already in the output", "session-0", bc.sessions[0].id, "bc2.db", "from bc.db"});
  // A merged map merged again with one of its inputs.
  const MergeResult ab = MergeMaps({In(a, "a.db"), In(bc, "bc.db")}, MergeOptions{});
  ExpectErrorContaining([&] { MergeMaps({In(ab.map, "ab.db"), In(bc, "bc.db")}, MergeOptions{}); },
                        {"already in the output", bc.sessions[0].id});
  // The incremental merger refuses it too, and adds nothing.
  Merger merger{MergeOptions{}};
  merger.Add(In(a, "a.db"));
  EXPECT_THROW(merger.Add(In(a, "again.db")), Error);
  EXPECT_EQ(merger.NumSessions(), 1u);
  merger.Add(In(bc, "bc.db"));
  EXPECT_EQ(merger.Finish().map.NumSessions(), 3u);
}

// "m3" (built by appending: GCC 12 warns -Wrestrict on "m" + to_string(i)).
std::string Numbered(std::uint32_t i) {
  std::string name = "m";
  name += std::to_string(i);
  return name;
}

TEST(MergeMaps, EightMapsAtOnce) {
  std::vector<MergeInput> inputs;
  std::size_t nodes = 0, frames = 0;
  for (std::uint32_t i = 0; i < 8; ++i) {
    inputs.push_back(In(TestMap(10 + i, 3 + static_cast<int>(i % 3)), Numbered(i) + ".db"));
    nodes += inputs.back().map.NumNodes();
    frames += inputs.back().map.NumFrames();
  }
  std::vector<std::size_t> progress;
  const MergeResult r = MergeMaps(std::move(inputs), MergeOptions{}, [&](std::size_t done, std::size_t total) {
    progress.push_back(done);
    EXPECT_LE(done, total);
    return true;
  });
  EXPECT_EQ(r.map.NumSessions(), 8u);
  EXPECT_EQ(r.map.NumNodes(), nodes);
  EXPECT_EQ(r.map.NumFrames(), frames);
  ASSERT_FALSE(progress.empty());
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_EQ(progress.back(), frames - 3);  // every session but the first one was linked
  for (std::uint32_t s = 0; s < 8; ++s) {
    EXPECT_EQ(r.map.sessions[s].name, Numbered(s));
    EXPECT_EQ(r.report.sessions[s].session, s);
  }
  EXPECT_NO_THROW(r.map.Validate());
}

TEST(MergeMaps, ReportsComponentsAndDisconnectedSessionsAndRequireConnectedRefuses) {
  // Random maps of unrelated content: nothing links them.
  const TopologicalMap a = TestMap(1), b = TestMap(2), c = TestMap(3);
  MergeResult r = MergeMaps({In(a, "a.db"), In(b, "b.db"), In(c, "c.db")}, MergeOptions{});
  ASSERT_EQ(r.report.added_cross_session_edges, 0u);
  EXPECT_FALSE(r.report.Connected());
  EXPECT_EQ(r.report.disconnected_sessions, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(r.report.session_groups.size(), 3u);
  EXPECT_GE(r.report.components, 3u);
  EXPECT_LE(r.report.largest_component_nodes, a.NumNodes());
  MergeOptions strict;
  strict.require_connected = true;
  ExpectErrorContaining([&] { MergeMaps({In(a, "a.db"), In(b, "b.db"), In(c, "c.db")}, strict); },
                        {"every session connected", "b (", "of b.db", "c (", "of c.db", "a ("});
  // A multi-session input whose two sessions are joined (by its own edges)
  // but not to the first one: both are disconnected, in one group.
  const TopologicalMap bc = TestMap(4, 6, 2);
  r = MergeMaps({In(a, "a.db"), In(bc, "bc.db")}, MergeOptions{});
  EXPECT_EQ(r.report.disconnected_sessions, (std::vector<std::uint32_t>{1, 2}));
  ASSERT_EQ(r.report.session_groups.size(), 2u);
  EXPECT_EQ(r.report.session_groups[1], (std::vector<std::uint32_t>{1, 2}));
  // Linked demo stretches are connected; require_connected passes.
  const MergeResult linked = MergeMaps({In(DemoMap(0, 8), "x.db"), In(DemoMap(4, 12), "y.db")}, strict);
  EXPECT_TRUE(linked.report.Connected());
  EXPECT_EQ(linked.report.session_groups, (std::vector<std::vector<std::uint32_t>>{{0, 1}}));
}

TEST(MergeMaps, KeepsClipAndKeypointsWhenAllHaveThemElseDropsThemWithAWarning) {
  const TopologicalMap ca = MakeTestMap({.clip_dim = 4, .keypoints_per_frame = 5, .seed = 1});
  const TopologicalMap cb = MakeTestMap({.clip_dim = 4, .keypoints_per_frame = 5, .seed = 2});
  MergeResult r = MergeMaps({In(ca, "a.db"), In(cb, "b.db")}, MergeOptions{});
  ASSERT_TRUE(r.map.clip.has_value());
  EXPECT_EQ(r.map.clip->rows(), static_cast<Eigen::Index>(r.map.NumNodes()));
  EXPECT_TRUE(r.map.clip->bottomRows(cb.clip->rows()) == *cb.clip);
  ASSERT_EQ(r.map.keypoints.size(), r.map.NumFrames());
  EXPECT_EQ(r.map.keypoints[ca.NumFrames()].x, cb.keypoints[0].x);
  EXPECT_TRUE(r.report.warnings.empty());
  // One input without them: both left out, the report says why.
  const TopologicalMap plain = TestMap(3);
  r = MergeMaps({In(ca, "a.db"), In(plain, "plain.db"), In(cb, "b.db")}, MergeOptions{});
  EXPECT_FALSE(r.map.clip.has_value());
  EXPECT_TRUE(r.map.keypoints.empty());
  ASSERT_EQ(r.report.warnings.size(), 2u);
  EXPECT_NE(r.report.warnings[0].find("CLIP vectors left out"), std::string::npos);
  EXPECT_NE(r.report.warnings[0].find("plain.db has none"), std::string::npos);
  EXPECT_NE(r.report.warnings[1].find("keypoints left out"), std::string::npos);
  EXPECT_NO_THROW(r.map.Validate());
  // CLIP vectors of another dimension: left out.
  const TopologicalMap wide = MakeTestMap({.clip_dim = 6, .seed = 4});
  r = MergeMaps({In(ca, "a.db"), In(wide, "wide.db")}, MergeOptions{});
  EXPECT_FALSE(r.map.clip.has_value());
  ASSERT_FALSE(r.report.warnings.empty());
  EXPECT_NE(r.report.warnings[0].find("6 dimensions"), std::string::npos) << r.report.warnings[0];
  // No input with them: nothing to warn about.
  r = MergeMaps({In(TestMap(5), "x.db"), In(TestMap(6), "y.db")}, MergeOptions{});
  EXPECT_TRUE(r.report.warnings.empty());
}

TEST(MergeMaps, OldSingleSessionMapFilesMerge) {
  // Files written without session records load as their ImplicitSession.
  testing::TempDir dir;
  const TopologicalMap a = TestMap(1), b = TestMap(2);
  SaveNewMap(a, dir.File("a.db"));
  SaveNewMap(b, dir.File("b.db"));
  const TopologicalMap la = LoadMap(dir.File("a.db")), lb = LoadMap(dir.File("b.db"));
  const MergeResult r = MergeMaps({In(la, dir.File("a.db")), In(lb, dir.File("b.db"))}, MergeOptions{});
  ASSERT_EQ(r.map.NumSessions(), 2u);
  EXPECT_EQ(r.map.sessions[0].id, la.sessions.at(0).id);
  EXPECT_EQ(r.map.sessions[1].id, lb.sessions.at(0).id);
  EXPECT_EQ(r.map.sessions[1].name, "b");
  SaveNewMap(r.map, dir.File("ab.db"));
  ExpectMapsEqual(r.map, LoadMap(dir.File("ab.db")));
}

TEST(MergeCheck, RefusesOnMapsLoadedWithoutVectorsBeforeAnyLinking) {
  testing::TempDir dir;
  const TopologicalMap a = TestMap(1);
  const TopologicalMap wide = MakeTestMap({.descriptor_dim = 16, .seed = 2});
  SaveNewMap(a, dir.File("a.db"));
  SaveNewMap(wide, dir.File("wide.db"));
  MapParts graph;
  graph.masks = false;
  graph.vectors = false;
  MergeCheck check;
  check.Add(LoadMap(dir.File("a.db"), graph), "a.db");
  // The dimension comes from the session record.
  ExpectErrorContaining([&] { check.Add(LoadMap(dir.File("wide.db"), graph), "wide.db"); },
                        {"wide.db", "descriptor dimension 16", "a.db", "8"});
  ExpectErrorContaining([&] { check.Add(LoadMap(dir.File("a.db"), graph), "a2.db"); }, {"already in the output"});
}

TEST(MergeMaps, CancelledByProgress) {
  ExpectErrorContaining([] { MergeMaps({In(TestMap(1), "a.db"), In(TestMap(2), "b.db")}, MergeOptions{},
                                       [](std::size_t, std::size_t) { return false; }); },
                        {"cancelled"});
}

}  // namespace
}  // namespace robohop::sessions
