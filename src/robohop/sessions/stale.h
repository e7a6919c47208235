// Staleness (issue 26, item 5; the paper's limitation (b), "cannot deal with
// dynamic changes in the environment"): after a newer session was linked to
// the older ones (sessions/links.h), a node of an older session is stale
// when the newer session verified frames of the same place and none of them
// re-observes it. For every verified frame pair (a older, b newer):
//  - the pair's shift is the median, over its cross-session edges, of
//    (offset in b - offset in a) (NormalizedOffset, half widths: the
//    consensus the verification found);
//  - a node of a is in view in b when its centroid carried by that shift
//    lies at least `margin` inside b's width (else b did not look there);
//  - a node in view in at least `min_verified_pairs` verified pairs, not
//    larger than `max_area_fraction` of its frame (floor, walls and ceiling
//    are stuff, never marked), with no cross-session edge to any node of the
//    newer session, and such that no node of any of those newer frames
//    lies within `reobserved_offset` of where it is carried with a
//    similarity (h^0) of at least `reobserved_similarity` (something like
//    it is still there: segmented or described otherwise, below the link
//    threshold, not gone), is marked: StaleNode{node, last seen in (the newest
//    session before the newer one that it has a cross-session edge to, else
//    its own), stale in (the newer session)}.
// A node marked before that the newer session does re-observe (a
// cross-session edge to it) loses its mark: it is back.
//
//   LinkResult r = LinkSession(map, s, LinkOptions{});
//   map.edges.insert(map.edges.end(), r.edges.begin(), r.edges.end());
//   MarkStale(map, s, r.pairs, StaleOptions{});
//
// The navigation map can leave the marked nodes out of its planning graph
// (navigation::NavigationMapOptions::drop_stale).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"
#include "robohop/sessions/links.h"

namespace robohop::sessions {

struct StaleOptions {
  // Verified pairs a node must be in view in (each without re-observing it)
  // before it is marked: 1 trusts one view of the place.
  int min_verified_pairs = 2;
  // A node is in view in b when its carried centroid lies this far inside
  // b's width (half widths: 0 at the edge, 1 at the centre only).
  double margin = 0.1;
  // Nodes covering more of their frame than this are stuff (floor, walls),
  // never marked (navigation's stuff_area_fraction).
  double max_area_fraction = 0.1;
  // A node is not marked when a node of a verified newer frame lies within
  // `reobserved_offset` (half widths) of where it is carried and is at
  // least this similar (h^0 . h^0; 1: off). Chosen in the simulator on
  // seeds 101-102 (docs/navigation.md, "Change").
  double reobserved_similarity = 0.8;
  double reobserved_offset = 0.2;

  template <class V>
  void Describe(V& v) {
    using fields::In;
    v(min_verified_pairs, {.name = "min_verified_pairs", .range = In(1, 1000), .unit = "frame pairs",
                           .doc = "verified frame pairs that must show a node's place without it before it is "
                                  "marked stale"});
    v(margin, {.name = "margin", .range = {.lo = 0, .hi = 1, .hi_open = true}, .unit = "half widths",
               .doc = "a node is in view in the newer frame when its carried centroid lies this far inside"});
    v(max_area_fraction, {.name = "max_area_fraction", .range = fields::OpenClosed(0, 1), .unit = "of the image",
                          .doc = "larger nodes (floor, walls: stuff) are never marked stale"});
    v(reobserved_similarity, {.name = "reobserved_similarity", .range = In(-1, 1), .unit = "cosine",
                              .doc = "a node is not marked when a newer frame of its place shows a node this "
                                     "similar near where it is carried (1: off)"});
    v(reobserved_offset, {.name = "reobserved_offset", .range = In(0, 2), .unit = "half widths",
                          .doc = "... within this offset of the carried centroid"});
  }
  // The declared ranges (fields::CheckRanges), naming the field.
  bool IsValid(std::string* error) const;
};

struct StaleReport {
  std::size_t pairs = 0;         // verified pairs between `session` and earlier sessions
  std::size_t frames = 0;        // older frames in at least min_verified_pairs of them
  std::size_t nodes_in_view = 0; // their nodes in view often enough (not stuff)
  std::size_t like_seen = 0;     // of which not re-observed, but something like them where they were
  std::size_t marked = 0;        // of which marked stale now
  std::size_t cleared = 0;       // marks removed (re-observed by `session`)
};

// Marks the nodes of the sessions before `session` that `session`'s
// verified frames of their place do not re-observe, from `pairs` (what
// LinkSession(map, session, ...) examined; unverified pairs and pairs not
// between an earlier frame and a frame of `session` take no part) and the
// cross-session edges already in `map`. Keeps map.stale_nodes sorted by
// node. Throws robohop::Error on invalid options (naming the field) or a
// session out of range. O(E + pairs x nodes per frame^2 x D + S log S).
StaleReport MarkStale(TopologicalMap& map, std::uint32_t session, std::span<const FramePairLink> pairs,
                      const StaleOptions& options = {});

}  // namespace robohop::sessions
