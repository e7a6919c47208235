#include "robohop/evaluation/localization_eval.h"

#include <algorithm>
#include <cstdlib>

#include "robohop/core/error.h"
#include "robohop/graph/aggregation.h"
#include "robohop/localization/localizer.h"
#include "robohop/localization/retrieval.h"

namespace robohop {

bool LocalizationEvalOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) { if (error) *error = m; return false; };
  if (!build.IsValid(error)) return false;
  if (radius < 0) return fail("radius must be >= 0, got " + std::to_string(radius));
  if (layers.empty()) return fail("layers must name at least one layer count");
  for (int l : layers)
    if (l < 0 || l > 8) return fail("layers must be in [0, 8], got " + std::to_string(l));
  if (inter.empty()) return fail("inter must name at least one setting");
  return true;
}

namespace {

TopologicalMap MapOf(const std::vector<FrameObservation>& frames, const GraphOptions& graph,
                     bool inter) {
  TopologicalMap map;
  std::vector<FrameObservation> copies;
  for (const auto& f : frames) {
    FrameObservation c;
    c.frame = f.frame;
    c.segments = f.segments;
    c.descriptors = f.descriptors;
    copies.push_back(std::move(c));
  }
  AppendObservations(map, std::move(copies));
  GraphOptions g = graph;
  BuildEdges(map, g, FrameId(0));
  if (!inter) {
    std::erase_if(map.edges, [](const Edge& e) { return e.type == EdgeType::kInter; });
  }
  return map;
}

}  // namespace

std::vector<LocalizationEvalRow> EvaluateLocalization(const std::vector<FrameObservation>& map_frames,
                                                      const std::vector<FrameObservation>& queries,
                                                      const LocalizationEvalOptions& options) {
  std::string error;
  Require(options.IsValid(&error), "invalid evaluation options: " + error);
  Require(!map_frames.empty(), "evaluation: the map sequence is empty");
  Require(!queries.empty(), "evaluation: the query sequence is empty");
  const int max_layers = *std::max_element(options.layers.begin(), options.layers.end());
  std::vector<LocalizationEvalRow> rows;
  for (bool inter : options.inter) {
    const TopologicalMap map = MapOf(map_frames, options.build.graph, inter);
    std::vector<Matrix> map_h = Aggregate(map.descriptors, map.edges, max_layers);
    for (Matrix& m : map_h) NormalizeRows(m);
    // Query descriptors: per image alone, or over the query sequence.
    std::vector<Matrix> query_h;
    if (inter) {
      query_h = AggregateQueriesAllLayers(queries, options.build.graph, true, max_layers);
    } else {
      const TopologicalMap qmap = MapOf(queries, options.build.graph, false);
      query_h = Aggregate(qmap.descriptors, qmap.edges, max_layers);
      for (Matrix& m : query_h) NormalizeRows(m);
    }
    for (int layers : options.layers) {
      const std::vector<RetrievalHit> hits = RetrieveBest(query_h[layers], map_h[layers]);
      LocalizationEvalRow row;
      row.layers = layers;
      row.inter = inter;
      row.query_images = queries.size();
      std::size_t offset = 0, seg_correct = 0, img_correct = 0;
      for (std::size_t qi = 0; qi < queries.size(); ++qi) {
        std::vector<NodeMatch> votes;
        for (std::size_t s = 0; s < queries[qi].segments.size(); ++s) {
          const RetrievalHit& hit = hits[offset + s];
          if (hit.index < 0) continue;
          const FrameId f = map.nodes[static_cast<std::size_t>(hit.index)].frame;
          if (std::abs(static_cast<long>(f.value) - static_cast<long>(qi)) <= options.radius)
            ++seg_correct;
          votes.push_back({static_cast<std::uint32_t>(s), NodeId(static_cast<std::uint32_t>(hit.index)),
                           f, hit.similarity});
        }
        offset += queries[qi].segments.size();
        const auto frame = VoteFrame(votes);
        if (frame && std::abs(static_cast<long>(frame->value) - static_cast<long>(qi)) <= options.radius)
          ++img_correct;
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
