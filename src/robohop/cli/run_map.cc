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

// The result of map (also with --bag): the summary of the map written, the
// frames added and its path.
MapReport MapResult(const TopologicalMap& map, std::size_t old_frames, const std::string& output) {
  MapReport out;
  out.map = output;
  out.summary = report::Summarize(map);
  out.added_frames = map.NumFrames() - old_frames;
  return out;
}

// map --bag: the images of one topic, in time order, every N-th.
MapReport RunMapBag(const MapCommand& c) {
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
  // Named by the bag's file stem, as a folder's map by the folder's name.
  if (c.build.session_name.empty()) map.sessions.at(0).name = fs::path(c.bag).stem().string();
  std::vector<MapBagFrame> frames;
  for (std::size_t i = 0; i < images.size(); ++i) {
    // Where each frame came from, read back from the bag by LoadFrameImage.
    map.frames[i].source_path = FormatBagSource({c.bag, c.topic, images[i].index, images[i].stamp_s});
    frames.push_back({i, images[i].index, images[i].stamp_s});
  }
  SaveNewMap(map, lock, c.overwrite ? AtomicFile::Existing::kReplace : AtomicFile::Existing::kKeep);
  MapReport out = MapResult(map, 0, c.output);
  out.bag = c.bag;
  out.topic = c.topic;
  out.every = c.every;
  out.bag_frames = std::move(frames);
  return out;
}

// The images of `map`: its inputs (files and folders) or its --image-list.
std::vector<std::string> MapImages(const MapCommand& c) {
  RequireUsage(c.inputs.empty() || c.image_list.empty(),
               "map: give image files/folders or --image-list, not both");
  return c.image_list.empty() ? ListImages(c.inputs) : ReadImageList(c.image_list);
}

// map --shard K/N -o DIR: shard K of the images into DIR (mapping/shards.h).
MapReport RunMapShard(const MapCommand& c) {
  RequireUsage(c.bag.empty(), "map --shard: a sharded build maps image files or --image-list, not --bag");
  RequireUsage(!c.append, "map --shard: --append is not supported (a shard is built whole, or not redone)");
  RequireUsage(!c.inputs.empty() || !c.image_list.empty(), "map --shard: give image files/folders or --image-list");
  ShardSpec spec;
  try {
    spec = ParseShardSpec(c.shard, "--shard");
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  const std::vector<std::string> images = MapImages(c);
  RequireUsage(spec.count <= images.size(), "--shard " + c.shard + ": " + std::to_string(spec.count) +
                                                " shards need at least as many images; there are " +
                                                std::to_string(images.size()));
  const FrameRange range = ShardFrames(images.size(), spec);
  ProgressBar bar("mapping shard " + ShardText(spec), range.size(), c.progress ? -1 : 0);
  ShardFileResult built = BuildShardFile(images, c.build, spec, c.output, c.overwrite, bar.Callback(), c.threads);
  bar.Finish();
  MapReport out = MapResult(built.map, built.already_built ? built.map.NumFrames() : 0, built.path);
  out.shard = built.record;
  out.already_built = built.already_built;
  return out;
}

}  // namespace

MapReport RunMap(const MapCommand& c) {
  if (!c.shard.empty()) return RunMapShard(c);
  Require(!c.output.empty(), "--output: a map file path is required");
  RequireValid(c.build, "invalid option");
  const fs::path parent = fs::path(c.output).parent_path();
  Require(parent.empty() || fs::is_directory(parent),
          "--output " + c.output + ": directory " + parent.string() + " does not exist");
  Require(!fs::is_directory(c.output),
          "--output " + c.output + ": is a directory, not a map file");
  RequireUsage(!(c.append && c.overwrite), "--append and --overwrite exclude each other");
  RequireUsage((c.inputs.empty() && c.image_list.empty()) != c.bag.empty(),
               "map: give image files/folders (or --image-list) or --bag, not both or neither");
  if (!c.bag.empty()) return RunMapBag(c);
  RequireUsage(c.topic.empty() && c.every == 1, "map: --topic and --every go with --bag");
  const std::vector<std::string> images = MapImages(c);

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
    // descriptor_storage: the file's (its rows are appended alike) unless given.
    const bool storage_given = std::any_of(c.build_flags_given.begin(), c.build_flags_given.end(),
                                           [](const std::string& g) { return g.find("--descriptor-storage") == 0; });
    if (!storage_given) given_build.descriptor_storage = build.descriptor_storage;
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

Json ResultJson(const MapReport& r) {
  Json out = report::MapSummaryJson(r.summary);
  out["added_frames"] = r.added_frames;
  out["map"] = r.map;
  if (!r.bag.empty()) {
    out["bag"] = r.bag;
    out["topic"] = r.topic;
    out["every"] = r.every;
    Json frames = Json::array();
    for (const MapBagFrame& f : r.bag_frames)
      frames.push_back({{"frame", f.frame}, {"index", f.index}, {"stamp", f.stamp_s}});
    out["bag_frames"] = frames;
  }
  if (r.shard) {
    const ShardRecord& s = *r.shard;
    out["shard"] = {{"index", s.spec.index},
                    {"count", s.spec.count},
                    {"images", s.images},
                    {"first_frame", s.first_frame},
                    {"frames", s.frames},
                    {"image_list_checksum", s.image_list_checksum},
                    {"already_built", r.already_built}};
  }
  return out;
}

namespace {
std::string MapLine(const std::string& map, std::size_t frames, std::size_t added, std::size_t nodes,
                    std::size_t intra, std::size_t inter) {
  return fmt::format("{}: {} frames ({} added), {} nodes, {} intra-image and {} inter-image edges\n", map, frames,
                     added, nodes, intra, inter);
}
}  // namespace

std::string FormatMap(const MapReport& r) {
  if (r.shard) {
    const ShardRecord& s = *r.shard;
    const std::string frames = fmt::format("frames {} to {} of {}", s.first_frame, s.first_frame + s.frames - 1,
                                           s.images);
    if (r.already_built)
      return fmt::format("shard {} already built: {} ({})\n", ShardText(s.spec), r.map, frames);
    return fmt::format("shard {} ({}): ", ShardText(s.spec), frames) +
           MapLine(r.map, r.summary.frames, r.added_frames, r.summary.nodes, r.summary.intra_edges,
                   r.summary.inter_edges);
  }
  return MapLine(r.map, r.summary.frames, r.added_frames, r.summary.nodes, r.summary.intra_edges,
                 r.summary.inter_edges);
}

std::string FormatMap(const Json& r) {
  return MapLine(r["map"].get<std::string>(), r["frames"].get<std::size_t>(), r["added_frames"].get<std::size_t>(),
                 r["nodes"].get<std::size_t>(), r["intra_edges"].get<std::size_t>(),
                 r["inter_edges"].get<std::size_t>());
}

namespace {
CountStats Stats(const std::vector<std::size_t>& v) {
  if (v.empty()) return {};
  double sum = 0;
  for (auto x : v) sum += static_cast<double>(x);
  return {*std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()),
          sum / static_cast<double>(v.size())};
}

Json StatsJson(const CountStats& s) { return {{"min", s.min}, {"max", s.max}, {"mean", s.mean}}; }
}  // namespace

InfoReport RunInfo(const InfoCommand& c) {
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
  InfoReport out;
  out.map = c.map;
  out.summary = report::Summarize(map, store->SchemaVersion());  // the file's version
  out.nodes_per_frame = Stats(per_frame);
  out.intra_degree = Stats(intra);
  out.inter_degree = Stats(inter);
  out.isolated_nodes = isolated;
  out.nodes_without_inter_edges = without_inter;
  return out;
}

Json ResultJson(const InfoReport& r) {
  // The summary's keys (report::MapSummaryJson), then the degree statistics.
  Json out = report::MapSummaryJson(r.summary);
  out["map"] = r.map;
  out["nodes_per_frame"] = StatsJson(r.nodes_per_frame);
  out["intra_degree"] = StatsJson(r.intra_degree);
  out["inter_degree"] = StatsJson(r.inter_degree);
  out["isolated_nodes"] = r.isolated_nodes;
  out["nodes_without_inter_edges"] = r.nodes_without_inter_edges;
  return out;
}

std::string FormatInfo(const InfoReport& r) {
  auto s = [](const CountStats& k) { return fmt::format("min {} / mean {:.2f} / max {}", k.min, k.mean, k.max); };
  const report::MapSummary& m = r.summary;
  std::string out = fmt::format(
      "map              {}\nschema version   {}\nframes           {} ({}x{})\nnodes            {}\n"
      "intra edges      {}\ninter edges      {}\ndescriptor       {} ({} dims){}\n"
      "nodes per frame  {}\nintra degree     {}\ninter degree     {}\n"
      "isolated nodes   {}\nno inter edge    {} nodes\noptions          {}\n",
      r.map, m.schema_version ? std::to_string(*m.schema_version) : "unknown", m.frames, m.frame_width,
      m.frame_height, m.nodes, m.intra_edges, m.inter_edges, m.descriptor_name, m.descriptor_dim,
      (m.has_clip ? fmt::format(", with CLIP vectors ({} dims)", m.clip_dim) : "") +
          (m.keypoints ? ", with keypoints" : ""),
      s(r.nodes_per_frame), s(r.intra_degree), s(r.inter_degree), r.isolated_nodes, r.nodes_without_inter_edges,
      DumpJson(m.build_options));
  return out;
}

}  // namespace robohop::cli
