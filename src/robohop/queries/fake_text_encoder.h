// Test-only TextEncoder: returns given vectors for known strings.
#pragma once

#include <cmath>

#include <map>
#include <string>
#include <vector>

#include "robohop/core/error.h"
#include "robohop/queries/text_encoder.h"
#include "robohop/queries/text_query.h"

namespace robohop::testing {

class FakeTextEncoder : public TextEncoder {
 public:
  explicit FakeTextEncoder(int dim) : dim_(dim) {}
  void Add(const std::string& text, std::vector<float> v) { table_[text] = std::move(v); }

  Matrix Encode(const std::vector<std::string>& texts) override {
    calls.push_back(texts);
    Matrix out(static_cast<Eigen::Index>(texts.size()), dim_);
    for (std::size_t i = 0; i < texts.size(); ++i) {
      auto it = table_.find(texts[i]);
      Require(it != table_.end(), "fake encoder: unknown text '" + texts[i] + "'");
      for (int c = 0; c < dim_; ++c) out(static_cast<Eigen::Index>(i), c) = it->second.at(c);
    }
    NormalizeRows(out);
    return out;
  }
  int Dim() const override { return dim_; }

  std::vector<std::vector<std::string>> calls;

 private:
  int dim_;
  std::map<std::string, std::vector<float>> table_;
};

// A map with one node per clip row; nodes_per_frame[f] nodes in frame f,
// descriptors = node id in column 0, segment area = 100 + node id.
// The node ids of a ranking, in order.
inline std::vector<std::uint32_t> Ids(const std::vector<NodeScore>& scores) {
  std::vector<std::uint32_t> ids;
  for (const NodeScore& x : scores) ids.push_back(x.node.value);
  return ids;
}

inline TopologicalMap MapWithClip(const std::vector<int>& nodes_per_frame,
                                  const std::vector<std::vector<float>>& clip_rows) {
  TopologicalMap map;
  for (std::size_t f = 0; f < nodes_per_frame.size(); ++f) {
    Frame fr;
    fr.id = FrameId(static_cast<std::uint32_t>(f));
    fr.width = 32;
    fr.height = 24;
    map.frames.push_back(fr);
    for (int k = 0; k < nodes_per_frame[f]; ++k) {
      Node n;
      n.id = NodeId(static_cast<std::uint32_t>(map.nodes.size()));
      n.frame = fr.id;
      n.segment_index = static_cast<std::uint32_t>(k);
      n.x = static_cast<float>(k);
      n.y = static_cast<float>(f);
      Segment s;
      s.area = 100 + n.id.value;
      map.nodes.push_back(n);
      map.segments.push_back(s);
    }
  }
  const auto n = static_cast<Eigen::Index>(map.nodes.size());
  map.descriptors = Matrix::Zero(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) map.descriptors(i, 0) = static_cast<float>(i);
  if (!clip_rows.empty()) {
    Matrix clip(n, static_cast<Eigen::Index>(clip_rows.front().size()));
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index c = 0; c < clip.cols(); ++c) clip(i, c) = clip_rows.at(i).at(c);
    map.clip = clip;
  }
  return map;
}

// The relational search's map: frame 0: 0-1-2-3 (intra chain); frame 1:
// 4-5-6 (intra chain); inter 3-4; frame 2: nodes 7 and 8, isolated. CLIP
// axes: x = target ("chair"), y = reference ("window"). Target top-3: 0
// (1.0), 5 (0.9), 8 (0.5); reference top-3: 6 (1.0), 7 (0.8), 8 (0.5).
// Node 0 is the best target but 5 hops from 6; node 5 is one hop from 6;
// node 8 is a reference candidate itself but reaches no other.
inline TopologicalMap RelationalMap() {
  const float z9 = std::sqrt(1.f - 0.81f);
  TopologicalMap map = MapWithClip({4, 3, 2}, {{1, 0, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0.9f, 0, z9},
                                               {0, 1, 0}, {0, 0.8f, 0.6f}, {0.5f, 0.5f, std::sqrt(0.5f)}});
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra), MakeEdge(NodeId(1), NodeId(2), EdgeType::kIntra),
               MakeEdge(NodeId(2), NodeId(3), EdgeType::kIntra), MakeEdge(NodeId(3), NodeId(4), EdgeType::kInter, 0.9f),
               MakeEdge(NodeId(4), NodeId(5), EdgeType::kIntra), MakeEdge(NodeId(5), NodeId(6), EdgeType::kIntra)};
  map.Validate();
  return map;
}

}  // namespace robohop::testing
