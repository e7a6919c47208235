#include "robohop/mapping/map_builder.h"
#include "robohop/description/test_illumination.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <set>
#include <tuple>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

std::vector<std::string> WriteDemo(const testing::TempDir& dir, int frames) {
  DemoSequenceOptions demo;
  demo.frames = frames;
  std::vector<std::string> paths;
  const auto images = RenderDemoSequence(demo);
  for (std::size_t i = 0; i < images.size(); ++i) {
    paths.push_back(dir.File("frame_" + std::to_string(100 + i) + ".png"));
    cv::imwrite(paths.back(), images[i]);
  }
  return paths;
}

std::set<std::tuple<std::uint32_t, std::uint32_t, int>> EdgeSet(const TopologicalMap& m) {
  std::set<std::tuple<std::uint32_t, std::uint32_t, int>> s;
  for (const Edge& e : m.edges) s.insert({e.source.value, e.target.value, int(e.type)});
  return s;
}

TEST(MapBuildOptions, DefaultsValidAndJsonRoundTrip) {
  MapBuildOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.graph.inter_threshold = 0.42f;
  o.graph.intra_mode = IntraMode::kComplete;
  o.processing_width = 200;
  o.size_policy = SizePolicy::kResize;
  const MapBuildOptions back = MapBuildOptions::FromJson(o.ToJson());
  EXPECT_EQ(back.ToJson(), o.ToJson());
  o.processing_width = -3;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("processing_width"), std::string::npos);
  EXPECT_THROW(MapBuildOptions::FromJson("{not json"), Error);
}

// Issue 14: with automatic exposure, a darkened image (linear scaling of its
// values, as a shorter exposure gives) is segmented and described like the
// original; without it, it is not.
TEST(FrameProcessor, AutomaticExposureUndoesADarkening) {
  DemoSequenceOptions demo;
  demo.frames = 2;
  const cv::Mat image = RenderDemoSequence(demo)[0];
  cv::Mat dark;
  image.convertTo(dark, CV_8UC3, 0.3);
  struct Comparison {
    double image_difference;  // mean absolute difference of the processed images
    double best_similarity;   // mean over dark segments of the best cosine to a day segment
  };
  auto compare = [&](const MapBuildOptions& options) {
    FrameProcessor processor(options);
    const FrameObservation a = processor.ProcessImage(image, "day.png");
    const FrameObservation b = processor.ProcessImage(dark, "dark.png");
    const Matrix similarity = b.descriptors * a.descriptors.transpose();
    return Comparison{cv::mean(cv::abs(a.image - b.image))[0] + cv::mean(cv::abs(b.image - a.image))[0],
                      static_cast<double>(similarity.rowwise().maxCoeff().mean())};
  };
  MapBuildOptions on;
  on.exposure_percentile = 95;
  const Comparison with = compare(on), without = compare(MapBuildOptions{});
  EXPECT_LT(with.image_difference, 4.0);  // 8-bit levels; the darkening quantized the values
  EXPECT_GT(without.image_difference, 30.0);
  EXPECT_GT(with.best_similarity, 0.97);
  EXPECT_GT(with.best_similarity, without.best_similarity);
  // The option is stored with the map; old maps (no key) read as off.
  EXPECT_EQ(MapBuildOptions::FromJson(on.ToJson()).exposure_percentile, 95);
  EXPECT_EQ(MapBuildOptions::FromJson("{}").exposure_percentile, 0);
  std::string error;
  on.exposure_percentile = 101;
  EXPECT_FALSE(on.IsValid(&error));
  EXPECT_NE(error.find("exposure_percentile"), std::string::npos);
}

// Issue 14: with photometric normalisation, an image under a darker
// exposure, a colour cast and a gamma change is segmented and described like
// the original; the option is stored with the map, off for old maps.
TEST(FrameProcessor, PhotometricNormalizationUndoesACastAndGamma) {
  DemoSequenceOptions demo;
  demo.frames = 2;
  const cv::Mat image = RenderDemoSequence(demo)[0];
  const cv::Mat changed = testing::ChangeGainsAndGamma(image, {0.5, 0.4, 0.25}, 1.5);  // B, G, R gains
  auto best_similarity = [&](const MapBuildOptions& options) {
    FrameProcessor processor(options);
    const FrameObservation a = processor.ProcessImage(image, "day.png");
    const FrameObservation b = processor.ProcessImage(changed, "changed.png");
    return static_cast<double>((b.descriptors * a.descriptors.transpose()).rowwise().maxCoeff().mean());
  };
  MapBuildOptions on;
  on.normalize_photometry = true;
  const double with = best_similarity(on), without = best_similarity(MapBuildOptions{});
  EXPECT_GT(with, 0.95) << with << " vs " << without;  // 8-bit quantization of the darkened values
  EXPECT_GT(with, without + 0.05) << with << " vs " << without;
  EXPECT_TRUE(MapBuildOptions::FromJson(on.ToJson()).normalize_photometry);
  EXPECT_FALSE(MapBuildOptions::FromJson("{}").normalize_photometry);
}

// The describer variant is chosen by name, named in the map and stored in
// its build options (queries are described as the map was); frames described
// by the other variant are not appended to it.
TEST(MapBuilder, IlluminationDescriberIsStoredWithTheMap) {
  testing::TempDir dir;
  const auto paths = WriteDemo(dir, 3);
  MapBuildOptions illum;
  illum.describer.method = "classical-illum";
  const TopologicalMap map = BuildMap({paths[0], paths[1]}, illum);
  EXPECT_EQ(map.descriptor_name, "classical-illum-v1");
  EXPECT_EQ(MapBuildOptions::FromJson(map.build_options_json).describer.method, "classical-illum");
  try {
    BuildMap({paths[2]}, MapBuildOptions{}, {}, &map);
    ADD_FAILURE() << "appended classical-v1 frames to a classical-illum-v1 map";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'classical-illum-v1'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(BuildMap({paths[2]}, illum, {}, &map).NumFrames(), 3u);
}

TEST(MapBuilder, DemoSequenceGivesConnectedMap) {
  testing::TempDir dir;
  const auto paths = WriteDemo(dir, 10);
  const TopologicalMap map = BuildMap(paths, MapBuildOptions{});
  EXPECT_EQ(map.NumFrames(), 10u);
  EXPECT_GT(map.NumNodes(), 10u * 5);
  EXPECT_EQ(map.frames[0].width, 320);
  EXPECT_EQ(map.frames[3].source_path, paths[3]);
  // Every consecutive frame pair has at least one inter edge (Eq. 1 or fallback).
  for (std::uint32_t f = 0; f + 1 < map.NumFrames(); ++f) {
    const bool linked = std::any_of(map.edges.begin(), map.edges.end(), [&](const Edge& e) {
      return e.type == EdgeType::kInter && map.nodes[e.source.value].frame == FrameId(f) &&
             map.nodes[e.target.value].frame == FrameId(f + 1);
    });
    EXPECT_TRUE(linked) << "frames " << f << " and " << f + 1;
  }
  EXPECT_NO_THROW(map.Validate());
}

TEST(MapBuilder, AppendingEqualsBuildingAtOnce) {
  testing::TempDir dir;
  const auto paths = WriteDemo(dir, 8);
  const MapBuildOptions options;
  const TopologicalMap full = BuildMap(paths, options);
  const TopologicalMap head = BuildMap({paths.begin(), paths.begin() + 5}, options);
  const TopologicalMap appended = BuildMap({paths.begin() + 5, paths.end()}, options, {}, &head);
  ASSERT_EQ(appended.NumNodes(), full.NumNodes());
  EXPECT_TRUE(appended.descriptors.isApprox(full.descriptors));
  EXPECT_EQ(EdgeSet(appended), EdgeSet(full));
}

TEST(MapBuilder, AppendingToAClosedLoopIsRefused) {
  testing::TempDir dir;
  const auto paths = WriteDemo(dir, 6);
  MapBuildOptions options;
  options.graph.close_loop = true;
  const TopologicalMap head = BuildMap({paths.begin(), paths.begin() + 5}, options);
  EXPECT_GT(head.CountEdges(EdgeType::kInter), 0u);
  try {
    BuildMap({paths.begin() + 5, paths.end()}, options, {}, &head);
    FAIL() << "append to a closed loop accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--close-loop"), std::string::npos) << e.what();
  }
}

TEST(MapBuilder, MixedSizesRefusedUnlessResize) {
  testing::TempDir dir;
  cv::Mat a(240, 320, CV_8UC3, cv::Scalar(40, 90, 200)), b(300, 320, CV_8UC3, cv::Scalar(40, 90, 200));
  cv::rectangle(a, cv::Rect(50, 50, 100, 100), cv::Scalar(200, 30, 30), cv::FILLED);
  cv::rectangle(b, cv::Rect(50, 50, 100, 100), cv::Scalar(200, 30, 30), cv::FILLED);
  cv::imwrite(dir.File("a.png"), a);
  cv::imwrite(dir.File("b.png"), b);
  try {
    BuildMap({dir.File("a.png"), dir.File("b.png")}, MapBuildOptions{});
    FAIL() << "mixed sizes accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("b.png"), std::string::npos) << e.what();
  }
  MapBuildOptions resize;
  resize.size_policy = SizePolicy::kResize;
  const TopologicalMap map = BuildMap({dir.File("a.png"), dir.File("b.png")}, resize);
  EXPECT_EQ(map.frames[1].width, map.frames[0].width);
  EXPECT_EQ(map.frames[1].height, map.frames[0].height);
}

TEST(MapBuilder, ImageWithNoSegmentsIsAnError) {
  testing::TempDir dir;
  cv::imwrite(dir.File("empty.png"), cv::Mat(60, 80, CV_8UC3, cv::Scalar(9, 9, 9)));
  std::ofstream(dir.File("empty.json")) << "[]";
  MapBuildOptions o;
  o.segmenter.method = "coco-rle";
  o.segmenter.masks_dir = dir.path().string();
  try {
    BuildMap({dir.File("empty.png")}, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("empty.png"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no segments"), std::string::npos);
  }
}

TEST(MapBuilder, ParallelProcessingKeepsOrderAndReportsFirstError) {
  testing::TempDir dir;
  auto paths = WriteDemo(dir, 6);
  const auto one = ProcessImageFiles(paths, MapBuildOptions{}, {}, {}, 1);
  const auto two = ProcessImageFiles(paths, MapBuildOptions{}, {}, {}, 2);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].frame.source_path, two[i].frame.source_path);
    EXPECT_TRUE(one[i].descriptors.isApprox(two[i].descriptors));
  }
  std::ofstream(dir.File("broken.png")) << "garbage";
  paths.insert(paths.begin() + 3, dir.File("broken.png"));
  try {
    ProcessImageFiles(paths, MapBuildOptions{}, {}, {}, 2);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.png"), std::string::npos);
  }
}

}  // namespace
}  // namespace robohop
