#include "robohop/evaluation/localization_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "robohop/core/error.h"
#include "robohop/graph/aggregation.h"
#include "robohop/graph/edges.h"
#include "robohop/localization/localizer.h"
#include "robohop/localization/retrieval.h"
#include "robohop/localization/verification.h"

namespace robohop {

bool LocalizationEvalOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) { if (error) *error = m; return false; };
  if (!build.IsValid(error)) return false;
  if (!fields::CheckRanges(*this, error)) return false;
  if (layers.empty()) return fail("layers must name at least one layer count");
  if (inter.empty() && inter_thresholds.empty())
    return fail("inter must name at least one setting");
  if (verify_frames > 0 && !build.keypoints.enabled())
    return fail("verify_frames needs keypoints (--keypoints sift, rootsift or orb)");
  return index.IsValid(error);
}

namespace {

// One column of the evaluation: inter edges off, or on with a theta.
struct Setting {
  bool inter = false;
  std::optional<float> theta;
};

std::vector<Setting> SettingsOf(const LocalizationEvalOptions& o) {
  std::vector<Setting> out;
  if (!o.inter_thresholds.empty()) {
    for (const auto& t : o.inter_thresholds) out.push_back({t.has_value(), t});
  } else {
    for (bool inter : o.inter)
      out.push_back({inter, inter ? std::optional<float>(o.build.graph.inter_threshold) : std::nullopt});
  }
  return out;
}

// Aggregated (row-normalized) descriptors 0..max_layers of `graph` with its
// intra edges plus, for an inter setting, Eq. 1 edges with the setting's theta.
std::vector<Matrix> AggregateGraph(const TopologicalMap& graph, const std::vector<Edge>& intra,
                                   const GraphOptions& options, const keypoints::KeypointOptions& keypoints,
                                   const Setting& s, int max_layers, std::size_t* inter_edges) {
  std::vector<Edge> edges = intra;
  *inter_edges = 0;
  if (s.inter && graph.NumFrames() > 1) {
    GraphOptions g = options;
    g.inter_threshold = *s.theta;
    const std::vector<Edge> inter = BuildInterEdges(graph, g, FrameId(0), keypoints);
    *inter_edges = inter.size();
    edges.insert(edges.end(), inter.begin(), inter.end());
  }
  std::vector<Matrix> h = Aggregate(graph.descriptors, edges, max_layers);
  for (Matrix& m : h) NormalizeRows(m);
  return h;
}

}  // namespace

std::vector<LocalizationEvalRow> EvaluateLocalization(const std::vector<FrameObservation>& map_frames,
                                                      const std::vector<FrameObservation>& queries,
                                                      const LocalizationEvalOptions& options) {
  RequireValid(options, "invalid evaluation options");
  Require(!map_frames.empty(), "evaluation: the map sequence is empty");
  Require(!queries.empty(), "evaluation: the query sequence is empty");
  const int max_layers = *std::max_element(options.layers.begin(), options.layers.end());
  const GraphOptions& graph = options.build.graph;
  TopologicalMap map = MapOfObservations(map_frames);
  // The map's descriptors as its file would store them (build.descriptor_storage
  // "float16": IEEE halves, round to nearest even, as storage/ writes them),
  // so the recall is the stored map's.
  if (options.build.descriptor_storage == "float16")
    map.descriptors = map.descriptors.cast<Eigen::half>().cast<float>();
  const TopologicalMap qmap = MapOfObservations(queries);
  const std::vector<Edge> map_intra = BuildIntraEdges(map, graph.intra_mode);
  const std::vector<Edge> query_intra = BuildIntraEdges(qmap, graph.intra_mode);
  std::vector<LocalizationEvalRow> rows;
  for (const Setting& setting : SettingsOf(options)) {
    std::size_t map_inter = 0, query_inter = 0;
    const std::vector<Matrix> map_h =
        AggregateGraph(map, map_intra, graph, options.build.keypoints, setting, max_layers, &map_inter);
    // Query descriptors: per image alone (intra edges only), or over the
    // query sequence with its own inter edges.
    const std::vector<Matrix> query_h =
        AggregateGraph(qmap, query_intra, graph, options.build.keypoints, setting, max_layers, &query_inter);
    for (int layers : options.layers) {
      std::vector<RetrievalHit> hits;
      if (localization::ResolvedMethod(options.index, map.NumNodes()) == "exact") {
        hits = RetrieveBest(query_h[layers], map_h[layers]);
      } else {
        const auto top = localization::RetrievalIndex::Build(map_h[layers], options.index).Search(query_h[layers], 1);
        hits.resize(top.size());
        for (std::size_t q = 0; q < top.size(); ++q)
          if (!top[q].empty()) hits[q] = top[q][0];
      }
      LocalizationEvalRow row;
      row.layers = layers;
      row.inter = setting.inter;
      row.inter_threshold = setting.theta;
      row.map_inter_edges = map_inter;
      row.query_inter_edges = query_inter;
      row.query_images = queries.size();
      std::size_t offset = 0, seg_correct = 0, img_correct = 0;
      const auto near = [&](FrameId f, std::size_t qi) {
        return std::abs(static_cast<long>(f.value) - static_cast<long>(qi)) <= options.radius;
      };
      for (std::size_t qi = 0; qi < queries.size(); ++qi) {
        std::vector<NodeMatch> votes;
        for (std::size_t s = 0; s < queries[qi].segments.size(); ++s) {
          const RetrievalHit& hit = hits[offset + s];
          if (hit.index < 0) continue;
          const FrameId f = map.nodes[static_cast<std::size_t>(hit.index)].frame;
          votes.push_back({static_cast<std::uint32_t>(s), NodeId(static_cast<std::uint32_t>(hit.index)),
                           f, hit.similarity});
        }
        offset += queries[qi].segments.size();
        std::optional<FrameId> frame = VoteFrame(votes);
        if (options.verify_frames > 0) {
          Require(queries[qi].keypoints.has_value(), "evaluation: query " + std::to_string(qi) + " has no keypoints");
          const FrameVerification v = VerifyFrames(map, *queries[qi].keypoints,
                                                   TopVotedFrames(votes, options.verify_frames), options.build.keypoints);
          if (v.frame) {
            frame = v.frame;
            ++row.verified_images;
            const std::size_t first_segment = offset - queries[qi].segments.size();
            RematchVerified(
                v,
                [&](std::uint32_t segment, NodeId node) {
                  return query_h[layers]
                      .row(static_cast<Eigen::Index>(first_segment + segment))
                      .dot(map_h[layers].row(node.value));
                },
                &votes);
          }
        }
        for (const NodeMatch& m : votes) seg_correct += near(m.frame, qi);
        if (frame && near(*frame, qi)) ++img_correct;
      }
      row.query_segments = offset;
      row.segment_recall_at_1 = offset ? static_cast<double>(seg_correct) / offset : 0.0;
      row.image_recall_at_1 = static_cast<double>(img_correct) / queries.size();
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace robohop
