// Sharded builds (issue 27): one map's images split into N contiguous
// shards, each built on its own machine (a Slurm array task, a Kubernetes
// Indexed Job pod) into a shard file, then joined (sessions/shards.h) into
// the map a single `robohop map` run of all the images writes.
//
// Shard K of N maps frames [K*F/N, (K+1)*F/N) (F images, floor division)
// with everything per frame (segments, descriptors, CLIP vectors,
// keypoints), the intra edges of its frames and the Eq. 1 inter edges
// (fallback and keypoint association included) of the frame pairs inside
// its range. The pairs that cross a shard boundary (the window reaches back
// over several shards when it is wider than one) and the loop-closing pairs
// are the join's, computed from the stored descriptors and keypoints.
//
// A shard file is a map file (robohop info reads it) whose build options
// JSON carries one more key, "shard" (ShardRecord): its K and N, the image
// list's checksum, the number of images, its frame range. Its one session
// record is the single run's (name and source from the whole list), with a
// fresh id and the time shard K was built.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/core/progress.h"
#include "robohop/mapping/map_builder.h"

namespace robohop {

// Shard `index` of `count` (0 <= index < count <= kMaxShards).
struct ShardSpec {
  std::uint32_t index = 0;
  std::uint32_t count = 1;
  bool operator==(const ShardSpec&) const = default;
};
// File names carry K and N in 5 digits: at most 99999 shards.
inline constexpr std::uint32_t kMaxShards = 99999;

// The environment variables `auto/N` reads K from, in this order.
inline constexpr const char* kSlurmShardVariable = "SLURM_ARRAY_TASK_ID";      // Slurm job arrays
inline constexpr const char* kKubernetesShardVariable = "JOB_COMPLETION_INDEX";  // Kubernetes Indexed Jobs

// Parses "K/N" (decimal, 0 <= K < N, 1 <= N <= kMaxShards) or "auto/N" (K
// from $SLURM_ARRAY_TASK_ID, else $JOB_COMPLETION_INDEX). `env` looks
// variables up (std::getenv when empty). Throws robohop::Error naming `what`
// (the flag, "--shard") and the value as given: not K/N, N = 0 or too many,
// K >= N, auto/N with neither variable set (naming both), or a variable
// that is no index in [0, N).
ShardSpec ParseShardSpec(const std::string& text, const std::string& what,
                         const std::function<const char*(const char*)>& env = {});
// "3/7".
std::string ShardText(ShardSpec spec);

// "shard-00003-of-00007.db", and back (nullopt for any other name, e.g. the
// file's ".lock" or a partial file of a write in progress).
std::string ShardFileName(ShardSpec spec);
std::optional<ShardSpec> ParseShardFileName(const std::string& file_name);

// Frames [first, end) of `spec` among `frames`: first = K * F / N (floor).
struct FrameRange {
  std::size_t first = 0, end = 0;
  std::size_t size() const { return end - first; }
};
FrameRange ShardFrames(std::size_t frames, ShardSpec spec);

// An image list file (`robohop map --image-list FILE`): one path a line;
// blank lines (only spaces and tabs) and lines whose first non-blank
// character is '#' are ignored; spaces, tabs and a trailing '\r' around a
// path are dropped; a relative path is relative to the folder holding the
// list (joined as text: "lists/day.txt" with "img/1.png" gives
// "lists/img/1.png"; a list in the working folder keeps its paths as
// written). Throws robohop::Error naming the file: unreadable, no path at
// all, or, naming file and line ("day.txt:12: ..."), a NUL byte, a path
// that does not exist or is not a regular file.
std::vector<std::string> ReadImageList(const std::string& list_path);

// The checksum of an ordered image list: FNV-1a 128 (core/fnv.h) of the
// paths as they are mapped, 32 hex digits.
std::string ImageListChecksum(const std::vector<std::string>& image_paths);

// What a shard file records of the build it belongs to: the "shard" key
// of its build options JSON.
struct ShardRecord {
  ShardSpec spec;
  std::string image_list_checksum;  // ImageListChecksum of the whole list
  std::uint64_t images = 0;         // F, the images of the whole list
  std::uint64_t first_frame = 0;    // ShardFrames(images, spec)
  std::uint64_t frames = 0;
  // The build's options, MapBuildOptions::ToJson() (the JSON without the
  // "shard" key): the joined map's build options.
  std::string options_json;

  // One build: the same options, image list checksum, images and N.
  bool SameBuild(const ShardRecord& other) const { return BuildDifference(other).empty(); }
  // The first of those that differs, as a sentence naming both values
  // ("image list checksum 3f.. vs 9a.."); "" when they are one build.
  std::string BuildDifference(const ShardRecord& other) const;
};

// `options_json` (an object) with the record under "shard".
std::string WithShardRecord(const ShardRecord& record);
// The record a map's build options carry, or nullopt (not a shard file).
// Throws robohop::Error naming `what` (the file) when the "shard" key is
// malformed or disagrees with ShardFrames.
std::optional<ShardRecord> ShardRecordOf(const TopologicalMap& map, const std::string& what);

// Builds shard `spec` of the map of `image_paths` (all of them, in order):
// frames ShardFrames(F, spec) processed as BuildMap would (every image at
// the processing size of the list's first image, which is read for it),
// their intra edges and the inter edges among them (close_loop is the
// join's), one session record (NewImageFilesSession of the whole list),
// and the shard record. Throws robohop::Error as BuildMap does, and when N
// exceeds the number of images.
TopologicalMap BuildShard(const std::vector<std::string>& image_paths, const MapBuildOptions& options,
                          ShardSpec spec, const ProgressCallback& progress = {}, int threads = 0);

// What BuildShardFile did.
struct ShardFileResult {
  std::string path;      // dir/ShardFileName(spec)
  ShardRecord record;
  bool already_built = false;  // a finished shard of the same build was there: nothing redone
  TopologicalMap map;    // the shard (without masks when already built)
};

// The shard build as a file: `dir` (created when missing, with its
// parents) gets ShardFileName(spec), written atomically (SaveNewMap: a
// partial file renamed at the end) under the file's write lock (a second
// run of the same shard is refused at once). Idempotent: a finished shard
// of the same build (ShardRecord::SameBuild, and the same K) is not redone
// (already_built) unless `overwrite`; one killed midway left no shard file
// (at most a partial file, removed when the rerun writes) and is redone
// from its start. Refused, naming the file and the rule: a file of that name
// that is not a shard, or a shard of another build (unless `overwrite`),
// and any other shard file in `dir` of another build (another N by its
// name, or by its record).
ShardFileResult BuildShardFile(const std::vector<std::string>& image_paths, const MapBuildOptions& options,
                               ShardSpec spec, const std::string& dir, bool overwrite = false,
                               const ProgressCallback& progress = {}, int threads = 0);

}  // namespace robohop
