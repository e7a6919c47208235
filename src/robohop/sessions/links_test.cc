#include "robohop/sessions/links.h"

#include <algorithm>
#include <cstdlib>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/keypoints/test_scenes.h"
#include "robohop/localization/retrieval.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/testing/test_maps.h"

namespace robohop::sessions {
namespace {

// `b` appended to `a` as a second session (what a merge does, kept to the
// fields linking reads).
TopologicalMap TwoSessions(const TopologicalMap& a, const TopologicalMap& b) {
  TopologicalMap m = a;
  const std::uint32_t frames = static_cast<std::uint32_t>(a.NumFrames());
  const std::uint32_t nodes = static_cast<std::uint32_t>(a.NumNodes());
  for (Frame f : b.frames) {
    f.id = FrameId(f.id.value + frames);
    f.session = 1;
    m.frames.push_back(f);
  }
  for (Node n : b.nodes) {
    n.id = NodeId(n.id.value + nodes);
    n.frame = FrameId(n.frame.value + frames);
    m.nodes.push_back(n);
  }
  m.segments.insert(m.segments.end(), b.segments.begin(), b.segments.end());
  m.descriptors.conservativeResize(a.descriptors.rows() + b.descriptors.rows(), a.descriptors.cols());
  m.descriptors.bottomRows(b.descriptors.rows()) = b.descriptors;
  m.clip.reset();
  for (Edge e : b.edges) {
    e.source = NodeId(e.source.value + nodes);
    e.target = NodeId(e.target.value + nodes);
    m.edges.push_back(e);
  }
  if (!a.keypoints.empty() && !b.keypoints.empty())
    m.keypoints.insert(m.keypoints.end(), b.keypoints.begin(), b.keypoints.end());
  else
    m.keypoints.clear();
  m.sessions = {Session{.id = std::string(32, 'a'), .name = "first", .build_options_json = a.build_options_json,
                        .descriptor_name = a.descriptor_name},
                Session{.id = std::string(32, 'b'), .name = "second", .build_options_json = b.build_options_json,
                        .descriptor_name = b.descriptor_name}};
  m.Validate();
  return m;
}

std::vector<cv::Mat> Demo(int frames, std::uint32_t seed) {
  simulation::DemoSequenceOptions o;
  o.frames = frames;
  o.seed = seed;
  return simulation::RenderDemoSequence(o);
}

// One sequence, its first half mapped as one session and its second half as
// another.
TopologicalMap SplitSequence(const MapBuildOptions& options, int frames = 24, int split = 12) {
  const std::vector<cv::Mat> images = Demo(frames, 1);
  const std::vector<cv::Mat> first(images.begin(), images.begin() + split), second(images.begin() + split, images.end());
  return TwoSessions(BuildMapFromImages(first, options), BuildMapFromImages(second, options));
}

std::size_t Verified(const LinkResult& r) {
  return static_cast<std::size_t>(
      std::count_if(r.pairs.begin(), r.pairs.end(), [](const FramePairLink& p) { return p.verified; }));
}

void ExpectEqualResults(const LinkResult& x, const LinkResult& y) {
  ASSERT_EQ(x.edges.size(), y.edges.size());
  for (std::size_t i = 0; i < x.edges.size(); ++i) {
    EXPECT_EQ(x.edges[i].source, y.edges[i].source);
    EXPECT_EQ(x.edges[i].target, y.edges[i].target);
    EXPECT_EQ(x.edges[i].similarity, y.edges[i].similarity);
    EXPECT_EQ(x.edges[i].inliers, y.edges[i].inliers);
  }
  ASSERT_EQ(x.pairs.size(), y.pairs.size());
  for (std::size_t i = 0; i < x.pairs.size(); ++i) {
    EXPECT_EQ(x.pairs[i].a, y.pairs[i].a);
    EXPECT_EQ(x.pairs[i].b, y.pairs[i].b);
    EXPECT_EQ(x.pairs[i].inliers, y.pairs[i].inliers);
    EXPECT_EQ(x.pairs[i].verified, y.pairs[i].verified);
  }
}

TEST(LinkOptions, DefaultsValidAndMessagesNameTheField) {
  LinkOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.candidate_frames = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("candidate_frames"), std::string::npos) << error;
  o = LinkOptions{};
  o.prefilter_frames = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("prefilter_frames"), std::string::npos) << error;
  o = LinkOptions{};
  o.match_threshold = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("match_threshold"), std::string::npos) << error;
  o = LinkOptions{};
  o.shift_tolerance = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("shift_tolerance"), std::string::npos) << error;
  o = LinkOptions{};
  fields::SetByName(o, "verification", "keypoints");
  EXPECT_EQ(o.verification, LinkVerification::kKeypoints);
  EXPECT_THROW(fields::SetByName(o, "verification", "magic"), Error);
  // LinkSession refuses them naming the field too.
  const TopologicalMap map = SplitSequence(MapBuildOptions{}, 8, 4);
  o = LinkOptions{};
  o.min_matches = 0;
  testing::ExpectErrorContaining([&] { LinkSession(map, 1, o); }, {"min_matches"});
}

TEST(LinkSession, ASplitSequenceIsLinkedAtTheSplit) {
  const TopologicalMap map = SplitSequence(MapBuildOptions{});
  const LinkResult r = LinkSession(map, 1, LinkOptions{});
  EXPECT_EQ(r.frames, 12u);
  ASSERT_FALSE(r.edges.empty());
  bool at_split = false;
  for (const FramePairLink& p : r.pairs) {
    EXPECT_LT(p.a.value, 12u);
    EXPECT_GE(p.b.value, 12u);
    EXPECT_FALSE(p.keypoints);  // a classical map has none
    at_split = at_split || (p.a.value == 11 && p.b.value == 12 && p.verified);
  }
  EXPECT_TRUE(at_split);
  // The camera moves sideways through one scene, so frames further apart
  // overlap too; but most edges join frames within 8 of each other, and no
  // edge joins the first and the last frames.
  std::size_t close = 0;
  for (const Edge& e : r.edges) {
    const std::uint32_t a = map.nodes[e.source.value].frame.value, b = map.nodes[e.target.value].frame.value;
    close += b - a <= 8;
    EXPECT_FALSE(a < 2 && b > 21) << "frames " << a << " and " << b;
  }
  EXPECT_GE(static_cast<double>(close), 0.8 * static_cast<double>(r.edges.size()));
  for (const Edge& e : r.edges) {
    EXPECT_EQ(e.type, EdgeType::kCrossSession);
    EXPECT_LT(e.source, e.target);
    EXPECT_EQ(map.frames[map.nodes[e.source.value].frame.value].session, 0u);
    EXPECT_EQ(map.frames[map.nodes[e.target.value].frame.value].session, 1u);
    EXPECT_GE(e.inliers, static_cast<std::uint32_t>(LinkOptions{}.min_matches));
  }
  // Added to the map, the edges validate, and linking again gives the same:
  // the map's cross-session edges take no part.
  TopologicalMap linked = map;
  linked.edges.insert(linked.edges.end(), r.edges.begin(), r.edges.end());
  EXPECT_NO_THROW(linked.Validate());
  ExpectEqualResults(r, LinkSession(linked, 1, LinkOptions{}));
  EXPECT_TRUE(LinkSession(map, 0, LinkOptions{}).edges.empty());
  testing::ExpectErrorContaining([&] { LinkSession(map, 2, LinkOptions{}); }, {"session 2", "2 sessions"});
}

// The demo scenes of two seeds share their floor and back wall (one
// texture each): the other session is a walk along a random texture.
std::vector<cv::Mat> TextureWalk(int frames) {
  const cv::Mat scene = keypoints::testing::Texture(320 + 20 * frames, 240, 5);
  std::vector<cv::Mat> out;
  for (int i = 0; i < frames; ++i) out.push_back(keypoints::testing::View(scene, 20 * i, 320));
  return out;
}

TEST(LinkSession, UnrelatedSessionsStayApart) {
  const MapBuildOptions options;
  const TopologicalMap map =
      TwoSessions(BuildMapFromImages(Demo(12, 1), options), BuildMapFromImages(TextureWalk(12), options));
  LinkOptions o;
  o.vote_threshold = 0.0;  // every node votes: candidates for every frame, left to the verification
  const LinkResult r = LinkSession(map, 1, o);
  EXPECT_EQ(r.pairs.size(), 12u * static_cast<std::size_t>(o.candidate_frames));
  EXPECT_LE(Verified(r), 1u);
  EXPECT_LE(r.frames_linked, 1u);
}

TEST(LinkSession, DeterministicWhateverTheThreads) {
  const TopologicalMap map = SplitSequence(MapBuildOptions{});
  LinkOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const LinkResult r = LinkSession(map, 1, one);
  ExpectEqualResults(r, LinkSession(map, 1, two));
  ExpectEqualResults(r, LinkSession(map, 1, one));
}

TEST(LinkSession, APrefilterOfEveryEarlierFrameIsTheExhaustiveSearch) {
  const TopologicalMap map = SplitSequence(MapBuildOptions{});
  LinkOptions exhaustive, all, two;
  exhaustive.prefilter_frames = 0;
  all.prefilter_frames = 12;  // the first session's frames, all of them
  two.prefilter_frames = 2;
  const LinkResult r = LinkSession(map, 1, exhaustive);
  ASSERT_FALSE(r.edges.empty());
  ExpectEqualResults(r, LinkSession(map, 1, all));
  // With two, every candidate is one of the frame's two nearest earlier
  // frames by frame descriptor, and the split is still linked.
  const LinkDescriptors d = ComputeLinkDescriptors(map, two);
  ASSERT_EQ(d.frames.rows(), static_cast<Eigen::Index>(map.NumFrames()));
  const std::vector<std::vector<int>> near = RetrieveTopK(d.frames.bottomRows(12), d.frames, 0, 12, 2);
  const LinkResult few = LinkSession(map, 1, two, d);
  ASSERT_FALSE(few.pairs.empty());
  bool at_split = false;
  for (const FramePairLink& p : few.pairs) {
    const std::vector<int>& n = near[p.b.value - 12];
    EXPECT_NE(std::find(n.begin(), n.end(), static_cast<int>(p.a.value)), n.end())
        << "frame " << p.b.value << " examined frame " << p.a.value;
    at_split = at_split || (p.a.value == 11 && p.b.value == 12 && p.verified);
  }
  EXPECT_TRUE(at_split);
  // Descriptors computed without frame descriptors are refused.
  testing::ExpectErrorContaining([&] { LinkSession(map, 1, two, ComputeLinkDescriptors(map, exhaustive)); },
                                 {"frame descriptors"});
}

TEST(LinkSession, ProgressCountsFramesAndCancels) {
  const TopologicalMap map = SplitSequence(MapBuildOptions{}, 8, 4);
  std::size_t calls = 0, total = 0;
  LinkSession(map, 1, LinkOptions{}, [&](std::size_t, std::size_t t) {
    ++calls;
    total = t;
    return true;
  });
  EXPECT_EQ(calls, 4u);
  EXPECT_EQ(total, 4u);
  testing::ExpectErrorContaining([&] { LinkSession(map, 1, LinkOptions{}, [](std::size_t, std::size_t) { return false; }); },
                                 {"cancelled"});
}

TEST(LinkSession, KeypointMapsAreVerifiedByKeypoints) {
  MapBuildOptions options;
  fields::SetByName(options, "keypoints.method", "sift");
  const TopologicalMap map = SplitSequence(options);
  ASSERT_EQ(map.keypoints.size(), map.NumFrames());
  const LinkResult r = LinkSession(map, 1, LinkOptions{});
  ASSERT_FALSE(r.pairs.empty());
  for (const FramePairLink& p : r.pairs) {
    EXPECT_TRUE(p.keypoints);
    if (p.verified) {
      EXPECT_GE(p.inliers, static_cast<std::uint32_t>(LinkOptions{}.min_inliers));
    }
  }
  EXPECT_GT(Verified(r), 0u);
  // The shift when asked, or when a session has no keypoints; verification
  // keypoints then refused, naming the session.
  LinkOptions shift;
  shift.verification = LinkVerification::kShift;
  for (const FramePairLink& p : LinkSession(map, 1, shift).pairs) EXPECT_FALSE(p.keypoints);
  const TopologicalMap classical = SplitSequence(MapBuildOptions{});
  LinkOptions keypoints;
  keypoints.verification = LinkVerification::kKeypoints;
  testing::ExpectErrorContaining([&] { LinkSession(classical, 1, keypoints); },
                                 {"verification keypoints", "session 0 ('first')"});
}

}  // namespace
}  // namespace robohop::sessions
