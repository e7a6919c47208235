#include "robohop/mapping/shards.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/core/fnv.h"
#include "robohop/core/image_io.h"
#include "robohop/models/factory.h"
#include "robohop/storage/map_store.h"

namespace robohop {
namespace fs = std::filesystem;

namespace {

// A decimal number of digits only (no sign, no spaces), or nullopt.
std::optional<std::uint64_t> ParseDecimal(const std::string& s) {
  if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  std::uint64_t v = 0;
  std::from_chars(s.data(), s.data() + s.size(), v);
  return v;
}

// A flattened JSON key ("/graph/inter_window") as the option's name ("graph.inter_window").
std::string Dotted(const std::string& pointer) {
  std::string out = pointer.substr(pointer.empty() ? 0 : 1);
  std::replace(out.begin(), out.end(), '/', '.');
  return out;
}

}  // namespace

ShardSpec ParseShardSpec(const std::string& text, const std::string& what,
                         const std::function<const char*(const char*)>& env) {
  const std::string given = what + " " + text;
  const std::size_t slash = text.find('/');
  Require(slash != std::string::npos && text.find('/', slash + 1) == std::string::npos,
          given + ": expected K/N (shard K of N, 0 <= K < N) or auto/N");
  const std::string k_text = text.substr(0, slash), n_text = text.substr(slash + 1);
  const std::optional<std::uint64_t> n = ParseDecimal(n_text);
  Require(n.has_value(), given + ": N '" + n_text + "' is not a number of shards (expected K/N or auto/N)");
  Require(*n >= 1 && *n <= kMaxShards,
          given + ": N must be in [1, " + std::to_string(kMaxShards) + "], got " + n_text);
  ShardSpec spec;
  spec.count = static_cast<std::uint32_t>(*n);
  if (k_text == "auto") {
    const auto lookup = [&](const char* name) -> const char* { return env ? env(name) : std::getenv(name); };
    const char* variable = kSlurmShardVariable;
    const char* value = lookup(variable);
    if (value == nullptr || *value == '\0') {
      variable = kKubernetesShardVariable;
      value = lookup(variable);
    }
    Require(value != nullptr && *value != '\0',
            given + ": neither " + kSlurmShardVariable + " (Slurm job arrays) nor " + kKubernetesShardVariable +
                " (Kubernetes Indexed Jobs) is set; give the shard as K/N");
    const std::optional<std::uint64_t> k = ParseDecimal(value);
    Require(k.has_value() && *k < *n, given + ": " + variable + "=" + value + " is not a shard index in [0, " +
                                          n_text + ") (an array of N tasks numbered 0 to N-1, e.g. sbatch --array=0-" +
                                          std::to_string(*n - 1) + ")");
    spec.index = static_cast<std::uint32_t>(*k);
    return spec;
  }
  const std::optional<std::uint64_t> k = ParseDecimal(k_text);
  Require(k.has_value(), given + ": K '" + k_text + "' is not a shard index (expected K/N or auto/N)");
  Require(*k < *n, given + ": K must be in [0, " + n_text + ") (shards are numbered from 0), got " + k_text);
  spec.index = static_cast<std::uint32_t>(*k);
  return spec;
}

std::string ShardText(ShardSpec spec) { return std::to_string(spec.index) + "/" + std::to_string(spec.count); }

std::string ShardFileName(ShardSpec spec) { return fmt::format("shard-{:05d}-of-{:05d}.db", spec.index, spec.count); }

std::optional<ShardSpec> ParseShardFileName(const std::string& name) {
  // shard-KKKKK-of-NNNNN.db
  if (name.size() != 23 || name.compare(0, 6, "shard-") != 0 || name.compare(11, 4, "-of-") != 0 ||
      name.compare(20, 3, ".db") != 0)
    return std::nullopt;
  const std::optional<std::uint64_t> k = ParseDecimal(name.substr(6, 5)), n = ParseDecimal(name.substr(15, 5));
  if (!k || !n || *n < 1 || *k >= *n) return std::nullopt;
  return ShardSpec{static_cast<std::uint32_t>(*k), static_cast<std::uint32_t>(*n)};
}

FrameRange ShardFrames(std::size_t frames, ShardSpec spec) {
  Require(spec.count >= 1 && spec.index < spec.count, "shard " + ShardText(spec) + ": K must be in [0, N)");
  const auto bound = [&](std::uint64_t k) {
    return static_cast<std::size_t>(static_cast<unsigned __int128>(k) * frames / spec.count);
  };
  return {bound(spec.index), bound(std::uint64_t{spec.index} + 1)};
}

std::vector<std::string> ReadImageList(const std::string& list_path) {
  const std::string what = "--image-list " + list_path;
  std::error_code ec;
  const fs::file_status status = fs::status(list_path, ec);
  Require(fs::exists(status), what + ": no such file");
  Require(fs::is_regular_file(status), what + ": not a regular file (an image list is a text file, one path a line)");
  std::ifstream in(list_path, std::ios::binary);
  Require(in.good(), what + ": cannot be read");
  const fs::path folder = fs::path(list_path).parent_path();
  std::vector<std::string> paths;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    const std::string at = list_path + ":" + std::to_string(number) + ": ";
    Require(line.find('\0') == std::string::npos, at + "a NUL byte (an image list is text, one path a line)");
    const std::size_t begin = line.find_first_not_of(" \t\r");
    if (begin == std::string::npos || line[begin] == '#') continue;
    const std::size_t end = line.find_last_not_of(" \t\r");
    const std::string entry = line.substr(begin, end - begin + 1);
    const fs::path p(entry);
    const std::string path = p.is_absolute() || folder.empty() ? entry : (folder / p).string();
    const fs::file_status s = fs::status(path, ec);
    Require(fs::exists(s), at + "'" + entry + "' does not exist" +
                               (path != entry ? " (relative paths are relative to the list's folder: " + path + ")"
                                              : std::string()));
    Require(fs::is_regular_file(s), at + "'" + entry + "' is not a regular file (an image list names image files)");
    paths.push_back(path);
  }
  Require(!in.bad(), what + ": read error");
  Require(!paths.empty(), what + ": no image paths (only blank lines and # comments)");
  return paths;
}

std::string ImageListChecksum(const std::vector<std::string>& image_paths) {
  Fnv128 h;
  h.Text("robohop image list 1");
  h.Int(image_paths.size());
  for (const std::string& p : image_paths) h.Text(p);
  return h.Hex();
}

std::string ShardRecord::BuildDifference(const ShardRecord& o) const {
  if (spec.count != o.spec.count) return fmt::format("{} shards vs {}", spec.count, o.spec.count);
  if (images != o.images) return fmt::format("a list of {} images vs {}", images, o.images);
  if (image_list_checksum != o.image_list_checksum)
    return "image list checksum " + image_list_checksum + " vs " + o.image_list_checksum;
  if (options_json != o.options_json) {
    // The first option that differs, by its flattened name.
    const nlohmann::json a = nlohmann::json::parse(options_json).flatten(),
                         b = nlohmann::json::parse(o.options_json).flatten();
    for (const auto& [key, value] : a.items()) {
      const auto it = b.find(key);
      const std::string other = it == b.end() ? "(none)" : it->dump();
      if (it == b.end() || *it != value) return "build option " + Dotted(key) + " " + value.dump() + " vs " + other;
    }
    for (const auto& [key, value] : b.items())
      if (!a.contains(key)) return "build option " + Dotted(key) + " (none) vs " + value.dump();
    return "build options " + options_json + " vs " + o.options_json;
  }
  return "";
}

std::string WithShardRecord(const ShardRecord& r) {
  nlohmann::json j = nlohmann::json::parse(r.options_json);
  Require(j.is_object() && !j.contains("shard"), "shard record: options must be a JSON object without 'shard'");
  j["shard"] = {{"index", r.spec.index},   {"count", r.spec.count},         {"images", r.images},
                {"first_frame", r.first_frame}, {"frames", r.frames}, {"image_list_checksum", r.image_list_checksum}};
  return j.dump();
}

std::optional<ShardRecord> ShardRecordOf(const TopologicalMap& map, const std::string& what) {
  if (map.build_options_json.empty()) return std::nullopt;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(map.build_options_json);
  } catch (const nlohmann::json::exception&) {
    throw Error(what + ": its build options are not valid JSON");
  }
  if (!j.is_object() || !j.contains("shard")) return std::nullopt;
  const nlohmann::json s = j["shard"];
  j.erase("shard");
  const auto number = [&](const char* key) -> std::uint64_t {
    const auto it = s.find(key);
    Require(it != s.end() && it->is_number_unsigned(),
            what + ": its shard record has no valid '" + key + "' (a non-negative integer)");
    return it->get<std::uint64_t>();
  };
  Require(s.is_object(), what + ": its shard record is not a JSON object");
  ShardRecord r;
  const std::uint64_t index = number("index"), count = number("count");
  Require(count >= 1 && count <= kMaxShards && index < count,
          what + ": its shard record says shard " + std::to_string(index) + "/" + std::to_string(count) +
              " (K must be in [0, N), N in [1, " + std::to_string(kMaxShards) + "])");
  r.spec = {static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(count)};
  r.images = number("images");
  r.first_frame = number("first_frame");
  r.frames = number("frames");
  const auto checksum = s.find("image_list_checksum");
  Require(checksum != s.end() && checksum->is_string() && checksum->get<std::string>().size() == 32,
          what + ": its shard record has no valid 'image_list_checksum' (32 hex digits)");
  r.image_list_checksum = checksum->get<std::string>();
  r.options_json = j.dump();
  Require(r.images >= count, what + ": its shard record says " + std::to_string(count) + " shards of " +
                                 std::to_string(r.images) + " images (at least one image a shard)");
  const FrameRange range = ShardFrames(static_cast<std::size_t>(r.images), r.spec);
  Require(r.first_frame == range.first && r.frames == range.size(),
          fmt::format("{}: its shard record says frames [{}, {}) for shard {} of {} images, not [{}, {})", what,
                      r.first_frame, r.first_frame + r.frames, ShardText(r.spec), r.images, range.first, range.end));
  Require(map.NumFrames() == r.frames, fmt::format("{}: it holds {} frames, its shard record says {}", what,
                                                   map.NumFrames(), r.frames));
  return r;
}

TopologicalMap BuildShard(const std::vector<std::string>& image_paths, const MapBuildOptions& options,
                          ShardSpec spec, const ProgressCallback& progress, int threads) {
  Require(!image_paths.empty(), "no images to map");
  RequireValid(options, "invalid map options");
  RequireRunnableMethods(options, "cannot map image files with ");
  Require(spec.count <= image_paths.size(),
          fmt::format("shard {}: {} shards need at least {} images, the list has {}", ShardText(spec), spec.count,
                      spec.count, image_paths.size()));
  const FrameRange range = ShardFrames(image_paths.size(), spec);
  TopologicalMap map;
  map.descriptor_name = models::CreateDescriberAny(options.describer)->Name();
  // Every frame at the processing size of the list's first image, as a
  // single run processes them (its first image fixes the map's size).
  const cv::Size map_size = ProcessingSize(ReadImage(image_paths.front()).size(), options.processing_width);
  const std::vector<std::string> own(image_paths.begin() + static_cast<std::ptrdiff_t>(range.first),
                                     image_paths.begin() + static_cast<std::ptrdiff_t>(range.end));
  AppendObservations(map, ProcessImageFiles(own, options, map_size, progress, threads));
  ShardRecord record;
  record.spec = spec;
  record.image_list_checksum = ImageListChecksum(image_paths);
  record.images = image_paths.size();
  record.first_frame = range.first;
  record.frames = range.size();
  record.options_json = options.ToJson();
  map.build_options_json = WithShardRecord(record);
  Session session = NewImageFilesSession(options, image_paths, map.descriptor_name, map.descriptors.cols());
  session.build_options_json = map.build_options_json;
  map.sessions = {session};
  // The pairs inside the range; closing pairs join the list's last frames
  // with its first: the join computes them.
  GraphOptions graph = options.graph;
  graph.close_loop = false;
  BuildEdges(map, graph, FrameId(0), options.keypoints);
  map.Validate();
  return map;
}

namespace {

// The record of the shard file at `path`, loaded without masks into `map`
// when given; throws naming the file when it is no map or no shard.
ShardRecord ReadShardFile(const std::string& path, TopologicalMap* map_out = nullptr) {
  MapParts parts;
  parts.masks = false;
  parts.vectors = map_out != nullptr;
  TopologicalMap map = LoadMap(path, parts);
  const std::optional<ShardRecord> record = ShardRecordOf(map, path);
  Require(record.has_value(), path + " is a map but not a shard file (its build options have no shard record); "
                                     "remove it or use another folder");
  if (map_out) *map_out = std::move(map);
  return *record;
}

}  // namespace

ShardFileResult BuildShardFile(const std::vector<std::string>& image_paths, const MapBuildOptions& options,
                               ShardSpec spec, const std::string& dir, bool overwrite,
                               const ProgressCallback& progress, int threads) {
  Require(!image_paths.empty(), "no images to map");
  RequireValid(options, "invalid map options");
  Require(spec.count <= image_paths.size(),
          fmt::format("shard {}: {} shards need at least {} images, the list has {}", ShardText(spec), spec.count,
                      spec.count, image_paths.size()));
  std::error_code ec;
  const fs::file_status dir_status = fs::status(dir, ec);
  Require(!fs::exists(dir_status) || fs::is_directory(dir_status),
          "-o " + dir + ": not a folder (with --shard, -o names the shard folder)");
  if (!fs::exists(dir_status)) {
    fs::create_directories(dir, ec);
    Require(!ec, "-o " + dir + ": cannot create the shard folder: " + ec.message());
  }
  ShardFileResult out;
  out.path = (fs::path(dir) / ShardFileName(spec)).string();
  const FrameRange range = ShardFrames(image_paths.size(), spec);
  ShardRecord& record = out.record;
  record.spec = spec;
  record.image_list_checksum = ImageListChecksum(image_paths);
  record.images = image_paths.size();
  record.first_frame = range.first;
  record.frames = range.size();
  record.options_json = options.ToJson();

  const MapWriteLock lock(out.path);  // a second run of this shard is refused at once
  // The other shard files in the folder must be of this build.
  std::vector<fs::path> others;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (ParseShardFileName(name) && it->path().filename() != fs::path(out.path).filename()) others.push_back(it->path());
  }
  Require(!ec, "-o " + dir + ": cannot list the shard folder: " + ec.message());
  std::sort(others.begin(), others.end());
  for (const fs::path& p : others) {
    const ShardSpec theirs = *ParseShardFileName(p.filename().string());
    Require(theirs.count == spec.count,
            fmt::format("{} is a shard of another build ({} shards, this is shard {}); a shard folder holds one "
                        "build: remove it or use another folder",
                        p.string(), theirs.count, ShardText(spec)));
    const std::string difference = record.BuildDifference(ReadShardFile(p.string()));
    Require(difference.empty(), p.string() + " is a shard of another build (" + difference +
                                    "); a shard folder holds one build: remove it or use another folder");
  }
  if (fs::exists(out.path, ec) && !overwrite) {
    Require(fs::is_regular_file(out.path, ec),
            out.path + " is not a regular file; remove it or use another folder");
    TopologicalMap existing;
    const ShardRecord theirs = ReadShardFile(out.path, &existing);
    const std::string difference = record.BuildDifference(theirs);
    Require(difference.empty() && theirs.spec == spec,
            out.path + " is a shard of another build (" +
                (difference.empty() ? "shard " + ShardText(theirs.spec) : difference) +
                "); remove it, pass --overwrite to rebuild it, or use another folder");
    out.already_built = true;
    out.map = std::move(existing);
    return out;
  }
  out.map = BuildShard(image_paths, options, spec, progress, threads);
  SaveNewMap(out.map, lock, overwrite ? AtomicFile::Existing::kReplace : AtomicFile::Existing::kKeep);
  return out;
}

}  // namespace robohop
