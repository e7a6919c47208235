// The multi-session subcommands (issue 26): `robohop merge`. Typed command
// and report, as commands.h's; the table entry is in run_merge.cc.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "robohop/cli/commands.h"
#include "robohop/sessions/merge.h"
#include "robohop/sessions/shards.h"

namespace robohop::cli {

// robohop merge A.db B.db [...] -o OUT.db | robohop merge --into A.db B.db [...]
struct MergeCommand {
  std::vector<std::string> inputs;  // the maps after the first (--into) or all of them (-o)
  std::string output;               // -o: a new map file (an existing map only with overwrite)
  std::string into;                 // --into: the first map, replaced by the merge
  bool overwrite = false;
  sessions::MergeOptions merge;     // --link-*, --require-connected
  // --shards: the shard folders or files of one sharded build (issue 27),
  // joined into the single-run map -o (sessions/shards.h), instead of maps.
  std::vector<std::string> shards;
  bool progress = true;             // a bar on a terminal
};

struct MergeCommandReport {
  std::string map;                  // the file written
  bool into = false;
  std::vector<std::string> inputs;  // in merged order (the --into map first)
  sessions::MergeReport merge;
  // merge.warnings, then one listing the disconnected sessions (when any).
  std::vector<std::string> warnings;
  // With --shards: what the join did (`inputs` are the shard files in
  // shard order, `merge` is empty).
  std::optional<sessions::ShardJoinReport> shards;
  Session session;  // with --shards: the joined map's one session
};

// Reads every input's graph first and refuses a bad one (sessions::
// MergeCheck: both files and both values named) before loading the next in
// full, merges them in order (sessions::Merger: one input in memory at a
// time beside the merged map), and writes the result atomically (SaveNewMap)
// under the output's write lock, taken before anything is read: --into
// replaces the map by a rename, so a reader keeps the file it opened; -o
// keeps an existing file unless `overwrite`. A killed merge leaves the
// inputs and the output as they were. require_connected and a disconnected
// session: robohop::Error naming them, nothing written (exit 1). Usage
// errors (neither or both of -o and --into, fewer than two maps, the output
// among the inputs) are UsageError (exit 2); unreadable or mismatched
// inputs robohop::Error naming the file (exit 1).
// With --shards: the shard files (a folder gives its shard-*-of-*.db) are
// checked (sessions::ShardCheck: one build, all N present, else
// robohop::Error naming the missing or foreign files, exit 1), joined in
// order and written to -o as SaveNewMap does (one session: no linking, the
// --link-* options take no part); other maps and --into do not go with it
// (UsageError).
MergeCommandReport RunMerge(const MergeCommand& command);

// {"map", "into", "inputs", "sessions": [{"session", "id", "name", "input",
// "file", "frames", "nodes", "linked"}], "sessions_in", "sessions_out",
// "frames", "nodes", "edges", "cross_session_edges": [{"a", "b", "a_id",
// "b_id", "edges", "added"}], "added_cross_session_edges",
// "frame_pairs_examined", "components", "largest_component_nodes",
// "session_groups", "disconnected_sessions": [{"session", "id", "name",
// "file"}], "connected", "warnings"}. With --shards: {"map", "shards" (the
// files in shard order), "shard_count", "frames", "nodes", "edges",
// "boundary_edges", "closing_edges", "frame_pairs_joined", "session": {"id",
// "name", "created"}}.
Json ResultJson(const MergeCommandReport& report);
std::string FormatMerge(const MergeCommandReport& report);

}  // namespace robohop::cli
