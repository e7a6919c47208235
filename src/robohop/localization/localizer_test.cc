#include "robohop/localization/localizer.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/simulation/demo_sequence.h"

namespace robohop {
namespace {

TEST(VoteFrame, MostVotesThenSimilarity) {
  std::vector<NodeMatch> m = {{0, NodeId(1), FrameId(4), 0.9f},
                              {1, NodeId(2), FrameId(5), 0.6f},
                              {2, NodeId(3), FrameId(5), 0.6f},
                              {3, NodeId(4), FrameId(4), 0.2f}};
  int votes = 0;
  // Two votes each; frame 5 has the larger similarity sum (1.2 vs 1.1).
  EXPECT_EQ(VoteFrame(m, &votes), FrameId(5));
  EXPECT_EQ(votes, 2);
  m.push_back({4, NodeId(5), FrameId(4), 0.1f});  // a third vote for frame 4
  EXPECT_EQ(VoteFrame(m, &votes), FrameId(4));
  EXPECT_EQ(votes, 3);
  EXPECT_FALSE(VoteFrame({}).has_value());
}

TEST(LocalizerOptions, DefaultsValidAndRangesChecked) {
  LocalizerOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.layers = 9;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("layers"), std::string::npos);
  o.layers = 2;
  o.match_threshold = 1.5f;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("match_threshold"), std::string::npos);
}

// Map the even frames of a rendered sequence, localize the odd ones: each
// must land within one frame of its true neighbours.
TEST(Localizer, LocalizesInterleavedFramesOfADemoSequence) {
  simulation::DemoSequenceOptions demo;
  demo.frames = 24;
  const std::vector<cv::Mat> images = simulation::RenderDemoSequence(demo);
  std::vector<cv::Mat> map_images, query_images;
  for (std::size_t i = 0; i < images.size(); ++i) (i % 2 ? query_images : map_images).push_back(images[i]);
  MapBuildOptions options;
  const TopologicalMap map = BuildMapFromImages(map_images, options);
  FrameProcessor processor(options);
  std::vector<FrameObservation> queries;
  for (const cv::Mat& q : query_images) queries.push_back(processor.ProcessImage(q, ""));
  LocalizerOptions lo;
  const auto results = Localizer(map, lo).Localize(queries);
  ASSERT_EQ(results.size(), query_images.size());
  int correct = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    // Query i sits between map frames i and i+1.
    if (results[i].frame && results[i].frame->value + 1 >= i && results[i].frame->value <= i + 2)
      ++correct;
  }
  EXPECT_GE(correct, static_cast<int>(results.size()) * 3 / 4);
}

TEST(Localizer, IdenticalImageLocalizesToItself) {
  simulation::DemoSequenceOptions demo;
  demo.frames = 8;
  const std::vector<cv::Mat> images = simulation::RenderDemoSequence(demo);
  MapBuildOptions options;
  const TopologicalMap map = BuildMapFromImages(images, options);
  FrameProcessor processor(options);
  const auto results = Localizer(map, {}).Localize({processor.ProcessImage(images[5], "q.png")});
  ASSERT_TRUE(results[0].frame.has_value());
  EXPECT_EQ(*results[0].frame, FrameId(5));
  EXPECT_EQ(results[0].path, "q.png");
  EXPECT_GT(results[0].votes, 0);
}

// Issue 26: a query localizes in the session of its frame, by index, id and name.
TEST(Localizer, SaysTheSessionItLocalizedIn) {
  simulation::DemoSequenceOptions demo;
  demo.frames = 6;
  const std::vector<cv::Mat> images = simulation::RenderDemoSequence(demo);
  MapBuildOptions options;
  TopologicalMap map = BuildMapFromImages(images, options);
  // Frames 3-5 become a second session (their window edges to 0-2 dropped).
  map.sessions.push_back(Session{.id = NewSessionId(), .name = "second", .descriptor_name = map.descriptor_name,
                                 .descriptor_dim = map.descriptors.cols()});
  for (std::size_t f = 3; f < map.NumFrames(); ++f) map.frames[f].session = 1;
  std::erase_if(map.edges, [&](const Edge& e) {
    return map.frames[map.nodes[e.source.value].frame.value].session !=
           map.frames[map.nodes[e.target.value].frame.value].session;
  });
  ASSERT_NO_THROW(map.Validate());
  FrameProcessor processor(options);
  const auto results =
      Localizer(map, {}).Localize({processor.ProcessImage(images[4], "q.png"), processor.ProcessImage(images[1], "p.png")});
  ASSERT_EQ(results[0].frame, FrameId(4));
  EXPECT_EQ(results[0].session, 1u);
  EXPECT_EQ(results[0].session_id, map.sessions[1].id);
  EXPECT_EQ(results[0].session_name, "second");
  ASSERT_EQ(results[1].frame, FrameId(1));
  EXPECT_EQ(results[1].session, 0u);
  EXPECT_EQ(results[1].session_id, map.sessions[0].id);
}

}  // namespace
}  // namespace robohop
