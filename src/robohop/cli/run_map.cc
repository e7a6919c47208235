// robohop map / info.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "robohop/cli/commands.h"
#include "robohop/core/bag.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/progress.h"
#include "robohop/report/report.h"
#include "robohop/storage/map_store.h"

namespace robohop::cli {
namespace fs = std::filesystem;

namespace {
// Storage options of a writing command: waits for another connection are
// announced on stderr (they are bounded by busy_timeout_ms).
MapStoreOptions WriterStoreOptions() {
  MapStoreOptions options;
  options.on_wait = [](const std::string& what) {
    std::fprintf(stderr, "robohop: %s\n", what.c_str());
  };
  return options;
}

// The result of map (also with --bag): the summary of the map written
// (report::MapSummaryJson, the keys of `info`), the frames added and its path.
Json MapResult(const TopologicalMap& map, std::size_t old_frames, const std::string& output) {
  Json out = report::MapSummaryJson(report::Summarize(map));
  out["added_frames"] = map.NumFrames() - old_frames;
  out["map"] = output;
  return out;
}

// map --bag: the images of one topic, in time order, every N-th.
Json RunMapBag(const MapCommand& c) {
  RequireUsage(!c.topic.empty(), "map --bag: --topic is required (e.g. --topic /camera/image)");
  RequireUsage(!c.append, "map --bag: --append is not supported; map the bag into a new file");
  const std::vector<BagImage> images = ReadBagImages(c.bag, c.topic, c.every);
  const MapWriteLock lock(c.output);
  Require(!fs::exists(c.output) || c.overwrite, c.output + ": file exists (pass --overwrite to replace it)");
  CheckNewMapPath(c.output, AtomicFile::Existing::kReplace);  // only a map is replaced, checked before working
  // One size per map, as for image folders: an image that does not scale to
  // the first one's processing size is refused (or resized with --resize).
  const cv::Size first = images[0].bgr.size();
  const cv::Size map_size = ProcessingSize(first, c.build.processing_width);
  std::vector<cv::Mat> mats;
  for (const BagImage& b : images) {
    const cv::Size own = b.bgr.size();
    if (ProcessingSize(own, c.build.processing_width) != map_size) {
      if (c.build.size_policy == SizePolicy::kRefuse)
        throw Error(fmt::format("--bag {} topic {}: message {} (stamp {:.6f}) is {}x{}, which does not scale to "
                                "the map's frame size {}x{} of message {} (stamp {:.6f}, {}x{}); images of one map "
                                "must share a size (pass --resize to force it)",
                                c.bag, c.topic, b.index, b.stamp_s, own.width, own.height, map_size.width,
                                map_size.height, images[0].index, images[0].stamp_s, first.width, first.height));
      cv::Mat resized;
      cv::resize(b.bgr, resized, first, 0, 0, cv::INTER_AREA);
      mats.push_back(resized);
    } else {
      mats.push_back(b.bgr);
    }
  }
  TopologicalMap map = BuildMapFromImages(mats, c.build, c.bag + " " + c.topic);  // the session's source
  Json frames = Json::array();
  for (std::size_t i = 0; i < images.size(); ++i) {
    // Where each frame came from, read back from the bag by LoadFrameImage.
    map.frames[i].source_path = FormatBagSource({c.bag, c.topic, images[i].index, images[i].stamp_s});
    frames.push_back({{"frame", i}, {"index", images[i].index}, {"stamp", images[i].stamp_s}});
  }
  SaveNewMap(map, lock, c.overwrite ? AtomicFile::Existing::kReplace : AtomicFile::Existing::kKeep);
  Json out = MapResult(map, 0, c.output);
  out["bag"] = c.bag;
  out["topic"] = c.topic;
  out["every"] = c.every;
  out["bag_frames"] = frames;
  return out;
}

}  // namespace

Json RunMap(const MapCommand& c) {
  Require(!c.output.empty(), "--output: a map file path is required");
  RequireValid(c.build, "invalid option");
  const fs::path parent = fs::path(c.output).parent_path();
  Require(parent.empty() || fs::is_directory(parent),
          "--output " + c.output + ": directory " + parent.string() + " does not exist");
  Require(!fs::is_directory(c.output),
          "--output " + c.output + ": is a directory, not a map file");
  RequireUsage(!(c.append && c.overwrite), "--append and --overwrite exclude each other");
  RequireUsage(c.inputs.empty() != c.bag.empty(), "map: give image files/folders or --bag, not both or neither");
  if (!c.bag.empty()) return RunMapBag(c);
  RequireUsage(c.topic.empty() && c.every == 1, "map: --topic and --every go with --bag");
  const std::vector<std::string> images = ListImages(c.inputs);

  ProgressBar bar("mapping", images.size(), c.progress ? -1 : 0);
  TopologicalMap map;
  std::size_t old_frames = 0;
  if (c.append) {
    Require(fs::exists(c.output), c.output + ": --append needs an existing map");
    // Holds the map's write lock until the store closes: a second writer is
    // refused at once, before it computes anything.
    auto store = OpenMapStore(c.output, OpenMode::kReadWrite, WriterStoreOptions());
    const TopologicalMap existing = store->Load();
    old_frames = existing.NumFrames();
    // Appending uses the options the map was built with, so old and new
    // frames are processed alike.
    // (Its last session's, which the new frames continue: issue 26.)
    const MapBuildOptions build = BuildOptionsOf(existing, static_cast<std::uint32_t>(existing.NumSessions() - 1));
    // model_input is no flag: the map's own (a map built before it reads as "processed").
    MapBuildOptions given_build = c.build;
    given_build.model_input = build.model_input;
    if (!c.build_flags_given.empty() && given_build.ToJson() != build.ToJson()) {
      std::string given;
      for (const std::string& g : c.build_flags_given) given += (given.empty() ? "" : ", ") + g;
      throw UsageError("--append processes new frames with the options " + c.output +
                       " was built with; " + given +
                       " would differ from them (drop it, or build a new map with --overwrite)");
    }
    map = BuildMap(images, build, bar.Callback(), &existing);
    bar.Finish();
    store->Save(map, FrameId(static_cast<std::uint32_t>(old_frames)));
  } else {
    const MapWriteLock lock(c.output);  // refused at once while another writes it
    Require(!fs::exists(c.output) || c.overwrite,
            c.output + ": file exists (pass --append to add frames, --overwrite to replace it)");
    CheckNewMapPath(c.output, AtomicFile::Existing::kReplace);  // only a map is replaced, checked before working
    map = BuildMap(images, c.build, bar.Callback());
    bar.Finish();
    // Without --overwrite a map that appeared meanwhile (written by something
    // other than robohop) is kept, and this run fails saying so.
    SaveNewMap(map, lock, c.overwrite ? AtomicFile::Existing::kReplace : AtomicFile::Existing::kKeep);
  }
  return MapResult(map, old_frames, c.output);
}

std::string FormatMap(const Json& r) {
  return fmt::format("{}: {} frames ({} added), {} nodes, {} intra-image and {} inter-image edges\n",
                     r["map"].get<std::string>(), r["frames"].get<std::size_t>(),
                     r["added_frames"].get<std::size_t>(), r["nodes"].get<std::size_t>(),
                     r["intra_edges"].get<std::size_t>(), r["inter_edges"].get<std::size_t>());
}

namespace {
Json Stats(const std::vector<std::size_t>& v) {
  if (v.empty()) return {{"min", 0}, {"max", 0}, {"mean", 0.0}};
  double sum = 0;
  for (auto x : v) sum += static_cast<double>(x);
  return {{"min", *std::min_element(v.begin(), v.end())},
          {"max", *std::max_element(v.begin(), v.end())},
          {"mean", sum / static_cast<double>(v.size())}};
}
}  // namespace

Json RunInfo(const InfoCommand& c) {
  MapParts parts;
  parts.masks = false;  // counts, degrees and vector sizes only
  const std::unique_ptr<MapStore> store = OpenMapStore(c.map, OpenMode::kReadOnly);
  const TopologicalMap map = store->Load(parts);
  std::vector<std::size_t> intra(map.NumNodes(), 0), inter(map.NumNodes(), 0), per_frame(map.NumFrames(), 0);
  for (const Edge& e : map.edges) {
    auto& d = e.type == EdgeType::kIntra ? intra : inter;
    ++d[e.source.value];
    ++d[e.target.value];
  }
  for (const Node& n : map.nodes) ++per_frame[n.frame.value];
  std::size_t isolated = 0, without_inter = 0;
  for (std::size_t i = 0; i < map.NumNodes(); ++i) {
    if (intra[i] + inter[i] == 0) ++isolated;
    if (inter[i] == 0) ++without_inter;
  }
  // The summary's keys (report::MapSummaryJson), then the degree statistics.
  Json out = report::MapSummaryJson(report::Summarize(map, store->SchemaVersion()));  // the file's version
  out["map"] = c.map;
  out["nodes_per_frame"] = Stats(per_frame);
  out["intra_degree"] = Stats(intra);
  out["inter_degree"] = Stats(inter);
  out["isolated_nodes"] = isolated;
  out["nodes_without_inter_edges"] = without_inter;
  return out;
}

std::string FormatInfo(const Json& r) {
  auto s = [&](const char* k) {
    return fmt::format("min {} / mean {:.2f} / max {}", r[k]["min"].get<std::size_t>(),
                       r[k]["mean"].get<double>(), r[k]["max"].get<std::size_t>());
  };
  std::string out = fmt::format(
      "map              {}\nschema version   {}\nframes           {} ({}x{})\nnodes            {}\n"
      "intra edges      {}\ninter edges      {}\ndescriptor       {} ({} dims){}\n"
      "nodes per frame  {}\nintra degree     {}\ninter degree     {}\n"
      "isolated nodes   {}\nno inter edge    {} nodes\noptions          {}\n",
      r["map"].get<std::string>(), r["schema_version"].get<int>(), r["frames"].get<std::size_t>(),
      r["frame_size"][0].get<int>(), r["frame_size"][1].get<int>(), r["nodes"].get<std::size_t>(),
      r["intra_edges"].get<std::size_t>(), r["inter_edges"].get<std::size_t>(),
      r["descriptor_name"].get<std::string>(), r["descriptor_dim"].get<long>(),
      (r["has_clip"].get<bool>() ? fmt::format(", with CLIP vectors ({} dims)", r["clip_dim"].get<long>()) : "") +
          (r["keypoints"].get<bool>() ? ", with keypoints" : ""),
      s("nodes_per_frame"), s("intra_degree"),
      s("inter_degree"), r["isolated_nodes"].get<std::size_t>(),
      r["nodes_without_inter_edges"].get<std::size_t>(), DumpJson(r["build_options"]));
  return out;
}

}  // namespace robohop::cli
