// The JSON of the results every front end reports (the CLI's --json,
// Python's to_json, ROS status messages, the viewer's API): one writer per
// typed result, so that all of them report the same fields.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "robohop/core/map.h"
#include "robohop/localization/localizer.h"
#include "robohop/navigation/navigator.h"
#include "robohop/planning/planner.h"

namespace robohop::report {

using Json = nlohmann::json;

// A node's stable key (issue 26: TopologicalMap::KeyOf, never changed by a
// merge): {"session": the session's id (32 hex digits; "" for a map made in
// memory without session records), "index": the node's index among that
// session's nodes}.
Json NodeKeyJson(const TopologicalMap& map, NodeId node);
// A session as reports name it: {"index" (into the map's sessions), "id",
// "name"}.
Json SessionRefJson(const TopologicalMap& map, std::uint32_t session);

// {"mode", "status": "found"|"unreachable", "cost", "hops", "nodes": [{node,
// frame, segment, x, y, key (NodeKeyJson), session (the index of its
// session)}], "edges": [{source, target, type ("intra", "inter",
// "cross-session"), weight}], "tracks": [{first_step, last_step,
// first_frame, last_frame}], "sessions": [SessionRefJson of each session the
// plan passes through, in the order it enters them]}.
Json PlanJson(const TopologicalMap& map, const PlanResult& plan, PlanMode mode);

// {"path", "frame" (null when not localized), "votes", "segments",
// "verified_matches", "matches": [{segment, node, frame, similarity}],
// "session": {"index", "id", "name"} of the frame's session (null when not
// localized)}; with the map, each match's "key" (NodeKeyJson) too.
Json LocalizationJson(const QueryLocalization& localization, const TopologicalMap* map = nullptr);

// A Navigator step as the front ends report it (NavigationStepJson: the
// CLI's navigate --json, Python's to_dict; the ROS node's status message),
// each field by one rule.
struct NavigationStepReport {
  std::size_t step = 0;  // frames since the goal was set
  std::string state;     // navigation::ControlStateName
  std::string reason;    // navigation::StopReasonName ("none" while it drives)
  double v = 0, omega = 0;
  std::size_t matches = 0;  // matches the command rests on
  int path_length = -1;     // hops left, -1 unknown
  bool final = false;       // the command is zero from now on (NavigationStep::Final)
  // The map frame the step localizes in: the continuous controller's voted
  // frame; in discrete mode the frame of the plan node tracked (the step's
  // target_frame, which the Navigator sets). None: not localized.
  std::optional<std::uint32_t> localized_frame;
  std::optional<std::uint32_t> target_node;  // discrete: the plan node tracked
  std::size_t plan_step = 0;                  // discrete: its index in the plan
};
// `map`: the Navigator's map, or null; only read for a step that has a
// target but no target_frame (one not made by a Navigator).
NavigationStepReport ReportNavigationStep(const navigation::NavigationStep& step, const TopologicalMap* map = nullptr);

// {"step", "state", "reason", "v", "omega", "matches" (count),
// "path_length" (-1 unknown), "localized_frame"?, "target_node"?,
// "plan_step"? (discrete)}.
Json NavigationStepJson(const NavigationStepReport& report);
// The same of ReportNavigationStep(step) (a Navigator's discrete step
// carries its target's frame: no map needed).
Json NavigationStepJson(const navigation::NavigationStep& step);

// What a map holds, in one set of keys for `robohop info`, `robohop map`,
// the viewer's /api/info and Python's Map.summary(): counts, descriptor and
// CLIP vectors, keypoints, frame size, the file's schema version (where
// known) and the options it was built with.
struct MapSummary {
  std::size_t frames = 0;
  std::size_t nodes = 0;
  std::size_t intra_edges = 0;
  std::size_t inter_edges = 0;
  std::string descriptor_name;      // e.g. "classical-v1", "npy"
  long descriptor_dim = 0;          // 0: the map has no descriptors
  bool has_clip = false;
  long clip_dim = 0;                // 0 without CLIP vectors
  bool keypoints = false;           // frames carry keypoints (built with --keypoints)
  int frame_width = 0;              // the first frame's (one size per map); 0x0 when empty
  int frame_height = 0;
  std::optional<int> schema_version;  // the file's, when read from one
  Json build_options = Json::object();  // as recorded in the map ({} when none)
  // Issue 26: the traversals (one for a map of one session, its record or,
  // for a map made in memory without one, id ""), the edges between them
  // and the nodes marked stale.
  struct Session {
    std::string id, name, created, source;
    std::size_t first_frame = 0, frames = 0;  // frames [first_frame, first_frame + frames)
    std::size_t first_node = 0, nodes = 0;    // nodes likewise
    std::string descriptor_name;
    long descriptor_dim = 0;
  };
  std::vector<Session> sessions;
  std::size_t cross_session_edges = 0;
  std::size_t stale_nodes = 0;
};

// Throws robohop::Error when the map's recorded build options are not JSON.
MapSummary Summarize(const TopologicalMap& map, std::optional<int> schema_version = std::nullopt);

// {"frames", "nodes", "intra_edges", "inter_edges", "descriptor_name",
// "descriptor_dim", "has_clip", "clip_dim", "keypoints", "frame_size": [w, h],
// "schema_version"? (only when known), "build_options", "sessions": [{"id",
// "name", "created", "source", "first_frame", "frames", "first_node",
// "nodes", "descriptor_name", "descriptor_dim"}], "cross_session_edges",
// "stale_nodes"}.
Json MapSummaryJson(const MapSummary& summary);

}  // namespace robohop::report
