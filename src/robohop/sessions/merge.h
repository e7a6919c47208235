// Merging maps (issue 26): the sessions of several maps appended into one
// multi-session map, each appended session linked to the sessions before it
// by cross-session edges (sessions/links.h), with a typed report of what
// joined (cross-session edges per pair of sessions, connected components,
// the sessions left disconnected). `robohop merge`, Python robohop.merge.
//
// Invariants (merge_test.cc): the first input's frame and node ids are
// unchanged; every node key (session id, index in its session) is unchanged;
// merging (A, B) then C equals merging (A, B, C); intra- and inter-image
// edges stay within their session (only linking adds edges across).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"
#include "robohop/core/progress.h"
#include "robohop/sessions/links.h"
#include "robohop/sessions/stale.h"

namespace robohop::sessions {

struct MergeOptions {
  // How an appended session is linked to the sessions before it.
  LinkOptions link;
  // Which nodes of the earlier sessions an appended session marks stale
  // (sessions/stale.h).
  StaleOptions stale;
  // Refuse (robohop::Error, nothing written) a merge after which some session
  // is joined to the first session by no chain of cross-session edges; off:
  // the report lists them and the front ends warn.
  bool require_connected = false;

  template <class V>
  void Describe(V& v) {
    v.Group("link", link);
    v.Group("stale", stale);
    v(require_connected, {.name = "require_connected",
                          .doc = "refuse a merge that leaves a session joined to the first one by no chain of "
                                 "cross-session edges"});
  }
  // The declared ranges (Describe), then LinkOptions' and StaleOptions' own rules.
  bool IsValid(std::string* error) const;
};

// One map to merge. A map without session records is one session, whose
// record is storage's ImplicitSession(map, label) (the id a file of it
// gets: the same map given twice is refused as a session already in the
// output; named by the label's stem).
struct MergeInput {
  TopologicalMap map;
  std::string label;  // how messages name it: the file as the user gave it ("day_left.db")
};

// A session of the merged map.
struct MergedSession {
  std::uint32_t session = 0;  // its index in the merged map
  std::string id, name;
  std::size_t input = 0;      // the input it came from (0-based) and its label
  std::string input_label;
  std::size_t frames = 0, nodes = 0;
  bool linked = false;        // appended by this merge (so linked to the sessions before it)
};

// The cross-session edges between sessions a < b of the merged map (those
// an input held and those this merge added).
struct SessionPairEdges {
  std::uint32_t a = 0, b = 0;
  std::size_t edges = 0;
  std::size_t added = 0;  // of which this merge added
};

struct MergeReport {
  std::size_t inputs = 0;
  std::size_t sessions_in = 0;   // sessions of the inputs, together
  std::size_t sessions_out = 0;  // sessions of the merged map (= sessions_in)
  std::size_t frames = 0, nodes = 0, edges = 0;  // of the merged map
  std::vector<MergedSession> sessions;  // in merged order
  std::vector<SessionPairEdges> cross_session_edges;  // every pair with an edge, by (a, b)
  std::size_t added_cross_session_edges = 0;
  std::size_t frame_pairs_examined = 0;  // by the linking of the appended sessions
  // Connected components of the merged graph over all its edges (a node
  // without edges is one), and the nodes of the largest.
  std::size_t components = 0;
  std::size_t largest_component_nodes = 0;
  // Sessions grouped by the components: two sessions are in one group when
  // a path of edges joins a node of one to a node of the other. The first
  // session's group comes first; the others by their first session.
  std::vector<std::vector<std::uint32_t>> session_groups;
  // The sessions outside the first session's group (empty: connected).
  std::vector<std::uint32_t> disconnected_sessions;
  // What the merge left out (CLIP vectors, keypoints), one sentence each.
  std::vector<std::string> warnings;

  bool Connected() const { return disconnected_sessions.empty(); }
};

struct MergeResult {
  TopologicalMap map;
  MergeReport report;
};

// What the sessions of one map must share: their descriptor (name and
// dimension), processing size (the frames' size) and segmenter (the method
// of their build options). Read from a session's record, else from the map.
struct SessionSignature {
  std::string descriptor_name;
  std::int64_t descriptor_dim = 0;  // 0: not known (a map loaded without its vectors, no record of it)
  int width = 0, height = 0;        // pixels
  std::string segmenter;            // "felzenszwalb", "sam", ...
};
// Throws robohop::Error naming `label` when the session's build options are
// malformed.
SessionSignature SignatureOf(const TopologicalMap& map, std::uint32_t session, const std::string& label);

// The checks of a merge, one input at a time (without the inputs' vectors,
// masks or edges: the CLI runs them on every file before linking any).
class MergeCheck {
 public:
  // Throws robohop::Error naming both files (and the session of a
  // multi-session input) and both values when the map's descriptor name,
  // descriptor dimension, processing size or segmenter differs from the
  // first input's first session's; naming the session when its id is
  // already in the merge (or twice in the input); naming `label` when the
  // map has no frames. Otherwise records the input (the first one's
  // signature, every session id). O(sessions^2 + the input's content when it
  // has no session records, hashed for its id).
  void Add(const TopologicalMap& map, const std::string& label);

 private:
  std::string first_label_;
  SessionSignature first_;
  std::vector<std::pair<std::string, std::string>> ids_;  // (session id, its input's label)
};

// Merges maps one input at a time, holding the merged map and the input
// being added (the CLI loads each file only when it is added). Add checks
// and appends; Finish links the appended sessions and reports. Not
// thread-safe.
class Merger {
 public:
  // `expected_nodes`: the nodes of all inputs together when known (0: not
  // known), so the vectors are allocated once. Throws robohop::Error when
  // the options are invalid.
  explicit Merger(const MergeOptions& options, std::size_t expected_nodes = 0);

  // Checks the input (MergeCheck; and Validate, naming the input), then
  // appends its sessions after those added before: frames, nodes, edges and
  // stale marks renumbered by the counts before it (the first input's
  // unchanged), session records kept (made for a map without,
  // ImplicitSession). Nothing is added
  // when it throws. O(size of the input).
  void Add(MergeInput input);

  // Links each appended session (LinkSession) to every session before it,
  // in order, and computes the report. `progress` gets (frames linked,
  // frames to link); false cancels (robohop::Error "merge: cancelled").
  // Throws robohop::Error listing the disconnected sessions when
  // options.require_connected and the merge leaves some. Call once, after
  // at least one Add.
  MergeResult Finish(const ProgressCallback& progress = {});

  std::size_t NumSessions() const { return map_.sessions.size(); }
  // Frames of the sessions Finish will link (those of every input but the first).
  std::size_t FramesToLink() const;

 private:
  struct Appended {  // one input
    std::size_t input = 0;
    std::string label;
    std::uint32_t first_session = 0, sessions = 0;
    std::size_t edges_end = 0;  // map_.edges.size() after its own edges
  };
  void AppendVectors(const TopologicalMap& input);

  MergeOptions options_;
  std::size_t expected_nodes_ = 0;
  MergeCheck check_;
  TopologicalMap map_;
  std::size_t descriptor_rows_ = 0, clip_rows_ = 0;  // rows of map_.descriptors / clip filled
  bool clip_ = true, keypoints_ = true;               // every input so far has them
  bool clip_seen_ = false, keypoints_seen_ = false;   // some input has them
  std::string clip_missing_, keypoints_missing_;      // why they were left out
  std::vector<Appended> inputs_;
  std::vector<std::string> session_inputs_;           // per merged session: its input's label
  bool finished_ = false;
};

// Merges `inputs` in order (their sessions appended one after another,
// the first input's first): Check on every input, then Add and Finish.
MergeResult MergeMaps(std::vector<MergeInput> inputs, const MergeOptions& options,
                      const ProgressCallback& progress = {});

}  // namespace robohop::sessions
