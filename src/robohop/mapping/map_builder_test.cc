#include "robohop/mapping/map_builder.h"
#include "robohop/description/test_illumination.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <set>
#include <tuple>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

std::vector<std::string> WriteDemo(const testing::TempDir& dir, int frames) {
  simulation::DemoSequenceOptions demo;
  demo.frames = frames;
  std::vector<std::string> paths;
  const auto images = simulation::RenderDemoSequence(demo);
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
  simulation::DemoSequenceOptions demo;
  demo.frames = 2;
  const cv::Mat image = simulation::RenderDemoSequence(demo)[0];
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
  simulation::DemoSequenceOptions demo;
  demo.frames = 2;
  const cv::Mat image = simulation::RenderDemoSequence(demo)[0];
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
  illum.describer.method = DescriberMethod::kClassicalIllum;
  const TopologicalMap map = BuildMap({paths[0], paths[1]}, illum);
  EXPECT_EQ(map.descriptor_name, "classical-illum-v1");
  EXPECT_EQ(MapBuildOptions::FromJson(map.build_options_json).describer.method, DescriberMethod::kClassicalIllum);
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

// Issue 28 item 2: descriptor_storage float16 is recorded in the map's
// build options, so the saved file's rows are halves (read back within half
// precision) and an append to it (the build options of the stored map) stays so.
TEST(MapBuilder, Float16StorageIsRecordedSavedAsHalvesAndKeptByAppends) {
  testing::TempDir dir;
  const auto paths = WriteDemo(dir, 6);
  MapBuildOptions options;
  options.descriptor_storage = "float16";
  const TopologicalMap head = BuildMap({paths.begin(), paths.begin() + 3}, options);
  EXPECT_EQ(BuildOptionsOf(head).descriptor_storage, "float16");
  const std::string path = dir.File("half.db");
  SaveNewMap(head, path);
  const TopologicalMap loaded = LoadMap(path);
  ASSERT_EQ(loaded.descriptors.rows(), head.descriptors.rows());
  EXPECT_FALSE(loaded.descriptors == head.descriptors);  // rounded
  EXPECT_LE((loaded.descriptors - head.descriptors).cwiseAbs().maxCoeff(), std::ldexp(1.0, -11));
  EXPECT_EQ(BuildOptionsOf(loaded).descriptor_storage, "float16");
  const TopologicalMap appended = BuildMap({paths.begin() + 3, paths.end()}, BuildOptionsOf(loaded), {}, &loaded);
  OpenMapStore(path, OpenMode::kReadWrite)->Save(appended, FrameId(3));
  const TopologicalMap all = LoadMap(path);
  ASSERT_EQ(all.NumNodes(), appended.NumNodes());
  const auto first_new = static_cast<Eigen::Index>(loaded.NumNodes());
  const Matrix fresh = appended.descriptors.bottomRows(appended.descriptors.rows() - first_new);
  const Matrix stored = all.descriptors.bottomRows(all.descriptors.rows() - first_new);
  EXPECT_FALSE(stored == fresh);
  EXPECT_LE((stored - fresh).cwiseAbs().maxCoeff(), std::ldexp(1.0, -11));
  MapBuildOptions bad;
  bad.descriptor_storage = "float8";
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("descriptor_storage"), std::string::npos) << error;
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

// Issue 26: a new map is one session (fresh id, created now, the images'
// folder as source and default name, the options and descriptor); appending
// continues the map's last session.
TEST(MapBuilder, ANewMapIsOneSessionAndAppendsContinueTheLast) {
  testing::TempDir dir;
  const auto paths = WriteDemo(dir, 4);
  MapBuildOptions options;
  const TopologicalMap head = BuildMap({paths.begin(), paths.begin() + 3}, options);
  ASSERT_EQ(head.sessions.size(), 1u);
  const Session& s = head.sessions[0];
  EXPECT_EQ(s.id.size(), 32u);
  EXPECT_EQ(s.id.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(s.name, dir.path().filename().string());
  EXPECT_EQ(s.source, dir.path().string());
  ASSERT_EQ(s.created.size(), 20u);  // 2026-12-22T06:30:00Z
  EXPECT_EQ(s.created[10], 'T');
  EXPECT_EQ(s.created.back(), 'Z');
  EXPECT_EQ(s.build_options_json, options.ToJson());
  EXPECT_EQ(s.build_options_json, head.build_options_json);
  EXPECT_EQ(s.descriptor_name, head.descriptor_name);
  EXPECT_EQ(s.descriptor_dim, head.descriptors.cols());
  EXPECT_NE(BuildMap({paths[0]}, options).sessions.at(0).id, s.id);  // fresh every time
  options.session_name = "day_left";
  EXPECT_EQ(BuildMap({paths[0]}, options).sessions.at(0).name, "day_left");
  EXPECT_EQ(BuildMapFromImages({cv::imread(paths[0])}, options, "bag.bag /camera").sessions.at(0).source,
            "bag.bag /camera");
  EXPECT_EQ(BuildOptionsOf(head, 0).ToJson(), BuildOptionsOf(head).ToJson());

  // Appending to a map of two sessions continues the second, with its options.
  TopologicalMap two = head;
  two.frames[2].session = 1;
  Session second = s;
  second.id = NewSessionId();
  second.name = "night";
  MapBuildOptions night;
  night.graph.inter_window = 2;
  second.build_options_json = night.ToJson();
  two.sessions.push_back(second);
  two.edges.erase(std::remove_if(two.edges.begin(), two.edges.end(),
                                 [&](const Edge& e) {
                                   return e.type == EdgeType::kInter && two.nodes[e.target.value].frame == FrameId(2);
                                 }),
                  two.edges.end());
  ASSERT_NO_THROW(two.Validate());
  EXPECT_EQ(BuildOptionsOf(two, 1).graph.inter_window, 2);
  EXPECT_EQ(BuildOptionsOf(two, 0).graph.inter_window, options.graph.inter_window);
  const TopologicalMap appended = BuildMap({paths[3]}, BuildOptionsOf(two, 1), {}, &two);
  ASSERT_EQ(appended.sessions.size(), 2u);
  EXPECT_EQ(appended.sessions[1].id, second.id);
  EXPECT_EQ(appended.frames[3].session, 1u);
  EXPECT_EQ(appended.KeyOf(appended.FrameNodes(FrameId(3)).first),
            (NodeKey{1, static_cast<std::uint32_t>(appended.FrameNodes(FrameId(3)).first.value -
                                                   appended.SessionNodes(1).first.value)}));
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
  o.segmenter.method = SegmenterMethod::kCocoRle;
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


// Issue 24 item 10: a 1-pixel-wide image is scaled (aspect kept) to 320 x
// 64,000 at the default processing width; it is refused, naming the file and
// both sizes, before anything of that size is allocated (the check is on
// sizes alone: RequireProcessableSize), in the one place every front end goes
// through (PrepareImage, so Process and ProcessImage too).
TEST(FrameProcessor, ProcessedSizeIsBoundedNamingTheImage) {
  EXPECT_EQ(ProcessingSize({1, 200}, 320), cv::Size(320, 64000));
  EXPECT_EQ(ProcessingSize({1, 1 << 30}, 8192).height, std::numeric_limits<int>::max());  // saturated
  EXPECT_NO_THROW(RequireProcessableSize({1, 51}, {320, 16320}, "thin.png"));
  EXPECT_NO_THROW(RequireProcessableSize({8192, 16384}, {8192, 16384}, "big.png"));  // 2^27 pixels
  for (const cv::Size processed : {cv::Size(320, 64000), cv::Size(16385, 10), cv::Size(0, 10),
                                   cv::Size(16384, 16384)}) {
    try {
      RequireProcessableSize({1, 200}, processed, "thin.png");
      FAIL() << processed;
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("thin.png: a 1x200 image is processed at ", 0), 0u) << m;
      EXPECT_NE(m.find("16384 pixels per side"), std::string::npos) << m;
    }
  }
  testing::TempDir dir;
  const cv::Mat thin(200, 1, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::imwrite(dir.File("thin.png"), thin);
  FrameProcessor processor(MapBuildOptions{});
  for (int via = 0; via < 3; ++via) {
    try {
      if (via == 0) processor.Process(dir.File("thin.png"));
      if (via == 1) processor.ProcessImage(thin, "");
      if (via == 2) processor.PrepareImage(thin, "array.png");
      FAIL() << via;
    } catch (const Error& e) {
      const std::string m = e.what();
      const std::string name = via == 0 ? dir.File("thin.png") : via == 1 ? "image" : "array.png";
      EXPECT_EQ(m.rfind(name + ": a 1x200 image is processed at 320x64000", 0), 0u) << m;
    }
  }
  try {
    BuildMap({dir.File("thin.png")}, MapBuildOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("thin.png: a 1x200 image is processed at 320x64000"), std::string::npos)
        << e.what();
  }
}

// Issue 24 item 1: frames whose masks and descriptors the caller gave
// (robohop.MapBuilder) record SegmenterMethod::kCallerMasks /
// DescriberMethod::kCallerDescriptors; the options are valid and
// round-trip, a processor of them segments and describes
// nothing (saying what to give instead) but completes frames given both, and
// image files are not mapped (nor appended) with them.
TEST(FrameProcessor, CallersMasksAndDescriptorsAreRecordedNotRun) {
  MapBuildOptions o;
  o.segmenter.method = SegmenterMethod::kCallerMasks;
  o.describer.method = DescriberMethod::kCallerDescriptors;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  EXPECT_EQ(MapBuildOptions::FromJson(o.ToJson()).ToJson(), o.ToJson());
  MapBuildOptions bad = o;
  bad.segmenter.min_area_fraction = 2;  // the other fields are still checked
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("min_area_fraction"), std::string::npos) << error;

  simulation::DemoSequenceOptions demo;
  demo.frames = 2;
  const cv::Mat image = simulation::RenderDemoSequence(demo)[0];
  FrameProcessor processor(o);
  EXPECT_EQ(processor.DescriptorName(), "npy");
  try {
    processor.ProcessImage(image, "query.png");
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("query.png: this map's frames were segmented by the caller (segmenter 'caller-masks'", 0), 0u)
        << m;
    EXPECT_NE(m.find("Navigator.step(masks, descriptors)"), std::string::npos) << m;
  }
  const PreparedImage prepared = processor.PrepareImage(image, "query.png");
  std::vector<Segment> segments = FrameProcessor(MapBuildOptions{}).ProcessImage(image, "").segments;
  ASSERT_FALSE(segments.empty());
  try {
    processor.Complete(prepared, segments, std::nullopt, "query.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("query.png: this map's descriptors came from the caller (describer "
                                          "'caller-descriptors'", 0), 0u) << e.what();
  }
  Matrix own = Matrix::Zero(static_cast<Eigen::Index>(segments.size()), 24);
  own.col(0).setOnes();
  const FrameObservation obs = processor.Complete(prepared, segments, own, "query.png");
  EXPECT_EQ(obs.descriptors.cols(), 24);
  EXPECT_EQ(obs.segments.size(), segments.size());

  testing::TempDir dir;
  cv::imwrite(dir.File("a.png"), image);
  for (const bool masks : {true, false}) {
    MapBuildOptions one;
    if (masks) one.segmenter.method = SegmenterMethod::kCallerMasks;
    else one.describer.method = DescriberMethod::kCallerDescriptors;
    try {
      BuildMap({dir.File("a.png")}, one);
      FAIL();
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(std::string("cannot map image files with ") + (masks ? "segmenter 'caller-masks'"
                                                                               : "describer 'caller-descriptors'"),
                        0), 0u) << m;
    }
  }
  const TopologicalMap existing = BuildMap({dir.File("a.png")}, MapBuildOptions{});
  try {
    BuildMap({dir.File("a.png")}, o, {}, &existing);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot append image files to a map built with segmenter 'caller-masks'", 0),
              0u) << e.what();
  }
}

// Review: in-memory images (`robohop map --bag`: BuildMapFromImages) are
// refused with the caller's methods up front as image files are, not at
// the first frame with a message about Python's query calls.
TEST(FrameProcessor, CallersMethodsAreRefusedForInMemoryImagesToo) {
  simulation::DemoSequenceOptions demo;
  demo.frames = 2;
  const std::vector<cv::Mat> images = simulation::RenderDemoSequence(demo);
  for (const bool masks : {true, false}) {
    MapBuildOptions one;
    if (masks) one.segmenter.method = SegmenterMethod::kCallerMasks;
    else one.describer.method = DescriberMethod::kCallerDescriptors;
    try {
      BuildMapFromImages(images, one);
      FAIL();
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(std::string("cannot map images with ") + (masks ? "segmenter 'caller-masks'"
                                                                         : "describer 'caller-descriptors'"),
                        0), 0u) << m;
    }
  }
}

}  // namespace
}  // namespace robohop
