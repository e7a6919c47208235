// The join of a sharded build (issue 27; the shards are mapping/shards.h's):
// the shard files of one build, checked and joined in order into the map a
// single `robohop map` run of all the images writes, as one session (never
// linked the cross-session way of merge.h).
//
// What the join computes from the stored descriptors and keypoints: the
// Eq. 1 inter edges (fallback edge and keypoint association included) of
// every frame pair (t, t') with t' - t <= inter_window whose frames lie in
// different shards (a window wider than a shard reaches back over several),
// and with close_loop the closing pairs of the last frames with the first.
// Each is computed by graph/'s BuildInterEdges on a small map of the frames
// around the boundary (for closing pairs, the last frames followed by the
// first), so every pair is associated by the code and the arithmetic of a
// single run.
//
// Equal to the single run: frames (source paths, sizes), node ids, segments
// (masks, geometry), descriptors and CLIP vectors bit for bit, keypoints,
// edges in the stored order (every intra edge, frames in order, then the
// inter edges sorted) with types and similarities, the map's descriptor and
// build options, and the session's name, source, options and descriptor.
// Not equal: the session's id and created time, which a single run draws
// at random and takes from the clock (two single runs differ there too); the
// join takes them from shard 0, so joins of the same shard files are equal
// in everything.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/core/progress.h"
#include "robohop/mapping/shards.h"

namespace robohop::sessions {

// The shard files of `inputs`: a folder gives its files named
// ShardFileName (shard-KKKKK-of-NNNNN.db, sorted by name); a file is taken
// as it is. Throws robohop::Error naming an input that does not exist or a
// folder holding no shard file.
std::vector<std::string> ListShardFiles(const std::vector<std::string>& inputs);

// The checks before anything is joined, one shard file's graph at a time
// (loaded without masks and vectors). Order() throws robohop::Error (exit 1
// in the CLI) naming the file and the rule: a file that is not a shard
// (no shard record), whose record disagrees with its frames, or holds more
// than one session or cross-session edges; shards of another build than
// the rest (the build most files share; ties: the first file's), each named
// with what differs (options, image list checksum, images, N); a shard given
// twice (both files); missing shards (each by K and file name); descriptor
// names that differ.
class ShardCheck {
 public:
  void Add(const TopologicalMap& graph, const std::string& path);
  // The files in shard order (K = 0 .. N-1) once every rule holds.
  std::vector<std::string> Order() const;
  // The build they are of (shard 0's record).
  const ShardRecord& Build() const;
  std::size_t Nodes() const { return nodes_; }

 private:
  struct Seen {
    std::string path;
    ShardRecord record;
    std::string descriptor_name;
  };
  std::vector<Seen> seen_;
  std::size_t nodes_ = 0;
  mutable ShardRecord build_;
};

// What a join did.
struct ShardJoinReport {
  std::uint32_t shards = 0;
  std::size_t frames = 0, nodes = 0, edges = 0;
  std::size_t boundary_edges = 0;  // inter edges of frame pairs across shard boundaries
  std::size_t closing_edges = 0;   // close_loop edges (last frames to first)
  std::size_t frame_pairs_joined = 0;  // the frame pairs across boundaries and closing, associated
};

// Joins shards one at a time, in order (K = 0 .. N-1): the joined map holds
// every shard added so far; each shard's boundary pairs are computed when it
// is added (against the frames before it), the closing pairs by Finish.
class ShardJoiner {
 public:
  // `build`: ShardCheck::Build() (or shard 0's record); `total_nodes`:
  // ShardCheck::Nodes(), so that the joined map's storage is allocated
  // once, or 0 (unknown: estimated from shard 0, grown when short).
  ShardJoiner(const ShardRecord& build, std::size_t total_nodes);
  // Throws robohop::Error naming `path` when `shard` is not the next one
  // of the build, holds cross-session edges, or its descriptors, CLIP
  // vectors or keypoints differ in kind from the shards' before it.
  void Add(TopologicalMap shard, const std::string& path);
  // The joined map (validated). Throws unless all N shards were added.
  TopologicalMap Finish(ShardJoinReport* report = nullptr);

 private:
  ShardRecord build_;
  MapBuildOptions options_;
  std::size_t total_nodes_ = 0;
  std::uint32_t next_ = 0;
  TopologicalMap map_;
  std::vector<Edge> intra_, inter_;
  ShardJoinReport report_;
};

// ListShardFiles, then the join. When the files' names are ShardFileName's
// of one N, each K once (a shard folder), each file is read once, in that
// order, and checked as it is joined; otherwise, or when that finds
// anything amiss, ShardCheck over every file's graph first (its messages),
// then each loaded in full and joined. Progress per shard file joined.
TopologicalMap JoinShardFiles(const std::vector<std::string>& inputs, ShardJoinReport* report = nullptr,
                              std::vector<std::string>* ordered_files = nullptr,
                              const ProgressCallback& progress = {});

// The inter edges of the frame pairs (t, t'), t in [0, first_new),
// t' in [first_new, map.NumFrames()), t' - t <= options.inter_window (as a
// single run computes them; graph/BuildInterEdges on the frames around the
// boundary): the boundary pairs of a shard whose first frame is first_new.
// Canonical node ids of `map`. `pairs` (when given) counts the pairs.
std::vector<Edge> BoundaryInterEdges(const TopologicalMap& map, std::size_t first_new, const GraphOptions& options,
                                     const keypoints::KeypointOptions& keypoints, std::size_t* pairs = nullptr);
// The closing edges of close_loop (graph/edges.h BuildInterEdges: the
// last frames associated with the first) for `map` as a whole, whether or
// not options.close_loop is set.
std::vector<Edge> ClosingInterEdges(const TopologicalMap& map, const GraphOptions& options,
                                    const keypoints::KeypointOptions& keypoints, std::size_t* pairs = nullptr);

}  // namespace robohop::sessions
