#include "robohop/localization/localizer.h"

#include <algorithm>
#include <map>

#include "robohop/core/error.h"
#include "robohop/graph/aggregation.h"
#include "robohop/graph/edges.h"
#include "robohop/localization/retrieval.h"
#include "robohop/localization/stored_index.h"
#include "robohop/localization/verification.h"

namespace robohop {

bool LocalizerOptions::IsValid(std::string* error) const {
  if (!fields::CheckRanges(*this, error)) return false;
  if (verify_frames > 0 && !keypoints.enabled()) {
    if (error)
      *error = "verify_frames needs keypoints: a map built with --keypoints sift, rootsift or orb "
               "(its keypoints.method is none)";
    return false;
  }
  return query_graph.IsValid(error) && keypoints.IsValid(error) && index.IsValid(error);
}

std::vector<Matrix> AggregateQueriesAllLayers(const std::vector<FrameObservation>& queries,
                                              const GraphOptions& graph, bool sequence,
                                              int layers, const keypoints::KeypointOptions& keypoints) {
  const TopologicalMap q = MapOfObservations(queries);
  std::vector<Edge> edges = BuildIntraEdges(q, graph.intra_mode);
  if (sequence && queries.size() > 1) {
    std::vector<Edge> inter = BuildInterEdges(q, graph, FrameId(0), keypoints);
    edges.insert(edges.end(), inter.begin(), inter.end());
  }
  std::vector<Matrix> out = Aggregate(q.descriptors, edges, layers);
  for (Matrix& m : out) NormalizeRows(m);
  return out;
}

Matrix AggregateQueries(const std::vector<FrameObservation>& queries, const GraphOptions& graph,
                        bool sequence, int layers, const keypoints::KeypointOptions& keypoints) {
  return std::move(AggregateQueriesAllLayers(queries, graph, sequence, layers, keypoints).back());
}

std::optional<FrameId> VoteFrame(const std::vector<NodeMatch>& matches, int* votes) {
  const std::vector<FrameId> top = TopVotedFrames(matches, 1);  // the one ranking of frames by votes
  if (votes)
    *votes = top.empty() ? 0
                         : static_cast<int>(std::count_if(matches.begin(), matches.end(),
                                                          [&](const NodeMatch& m) { return m.frame == top[0]; }));
  if (top.empty()) return std::nullopt;
  return top[0];
}

Localizer::Localizer(const TopologicalMap& map, const LocalizerOptions& options, const std::string& map_path,
                     const std::function<void(const std::string&)>& warn)
    : map_(map), options_(options) {
  RequireValid(options_, "invalid localization options");
  Require(map.NumNodes() > 0, "the map has no nodes");
  Require(options_.verify_frames == 0 || map.keypoints.size() == map.NumFrames(),
          "keypoint verification needs a map built with --keypoints (this one has no keypoints)");
  // Only the top layer is kept: AggregateLayers skips the copy of H^0.
  map_h_ = localization::NodeIndexRows(map, options_.layers);
  // Exact search needs no index (the GEMM on map_h_, no copy of it).
  index_ = localization::OpenApproximateIndex(
      map_path, map, localization::kNodeIndexName, options_.layers, [&]() -> const Matrix& { return map_h_; }, options_.index, warn,
      &index_from_store_);
}

Localizer::~Localizer() = default;
Localizer::Localizer(Localizer&&) noexcept = default;

std::string Localizer::IndexMethod() const { return index_ ? index_->MethodName() : "exact"; }

std::vector<QueryLocalization> Localizer::Localize(const std::vector<FrameObservation>& queries) const {
  std::vector<QueryLocalization> results;
  if (queries.empty()) return results;
  // Without sequence edges the query graph has only intra-image edges, so
  // aggregating all images at once equals aggregating each alone.
  const Matrix all =
      AggregateQueries(queries, options_.query_graph, options_.query_sequence, options_.layers, options_.keypoints);
  if (all.rows() > 0 && all.cols() != map_h_.cols())
    throw Error(DescriptorDimensionMessage("the localizer", static_cast<long>(all.cols()),
                                           static_cast<long>(map_h_.cols()), map_,
                                           "Localizer.localize(image, masks, descriptors)"));
  std::vector<RetrievalHit> hits;
  if (index_) {
    const auto top = index_->Search(all, 1);
    hits.resize(top.size());
    for (std::size_t q = 0; q < top.size(); ++q)
      if (!top[q].empty()) hits[q] = top[q][0];
  } else {
    hits = RetrieveBest(all, map_h_);
  }
  std::size_t offset = 0;
  for (const auto& q : queries) {
    QueryLocalization loc;
    loc.path = q.frame.source_path;
    loc.segments = static_cast<int>(q.segments.size());
    for (std::size_t s = 0; s < q.segments.size(); ++s) {
      const RetrievalHit& hit = hits[offset + s];
      if (hit.index < 0 || hit.similarity <= options_.match_threshold) continue;
      const NodeId node(static_cast<std::uint32_t>(hit.index));
      loc.matches.push_back({static_cast<std::uint32_t>(s), node, map_.nodes[node.value].frame,
                             hit.similarity});
    }
    loc.frame = VoteFrame(loc.matches, &loc.votes);
    if (options_.verify_frames > 0) {
      Require(q.keypoints.has_value(), q.frame.source_path + ": keypoint verification needs the query's keypoints");
      const FrameVerification v = VerifyFrames(map_, *q.keypoints,
                                               TopVotedFrames(loc.matches, options_.verify_frames), options_.keypoints);
      if (v.frame) {
        loc.frame = v.frame;
        loc.verified_matches = v.inliers;
        RematchVerified(
            v,
            [&](std::uint32_t segment, NodeId node) {
              return all.row(static_cast<Eigen::Index>(offset + segment)).dot(map_h_.row(node.value));
            },
            &loc.matches);
        loc.votes = static_cast<int>(std::count_if(loc.matches.begin(), loc.matches.end(),
                                                   [&](const NodeMatch& m) { return m.frame == *v.frame; }));
      }
    }
    if (loc.frame) {
      loc.session = map_.frames[loc.frame->value].session;
      loc.session_id = map_.SessionId(*loc.session);
      if (*loc.session < map_.sessions.size()) loc.session_name = map_.sessions[*loc.session].name;
    }
    offset += q.segments.size();
    results.push_back(std::move(loc));
  }
  return results;
}

bool HasOwnDescriptors(const TopologicalMap& map) { return map.descriptor_name == "npy"; }

std::string DescriptorDimensionMessage(const std::string& who, long query_dim, long map_dim,
                                       const TopologicalMap& map, const std::string& own_call) {
  const std::string dim = std::to_string(map_dim);
  std::string m = who + ": ";
  if (query_dim >= 0)
    m += "the frame's descriptors have dimension " + std::to_string(query_dim) + " but the map's nodes have " + dim +
         "; ";
  if (HasOwnDescriptors(map))
    return m + "this map was built with your own " + dim + "-dim descriptors (descriptor 'npy')" +
           (query_dim < 0 ? ", which no describer makes from an image alone" : "") +
           ": describe the frame the same way and pass them with its masks: " + own_call;
  const std::string name = map.descriptor_name.empty() ? "its describer" : "'" + map.descriptor_name + "'";
  return m + "this map's frames were described by " + name + " (" + dim +
         "-dim): describe the frame the same way, or give the image alone and it is described as the map's were";
}

LocalizerOptions LocalizerOptionsForMap(const MapBuildOptions& build, LocalizerOptions base,
                                        std::optional<float> threshold) {
  base.match_threshold = threshold ? *threshold : DefaultMatchThreshold(build.describer.method);
  base.query_graph = build.graph;
  base.query_graph.close_loop = false;
  base.keypoints = build.keypoints;
  return base;
}

}  // namespace robohop
