#include "robohop/queries/stuff.h"

#include <string>

#include "robohop/core/error.h"

namespace robohop {
namespace {

bool CheckList(const std::vector<std::string>& list, const char* name, std::string* error) {
  const auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (list.empty()) return fail(std::string("StuffOptions.") + name + " must not be empty");
  for (const std::string& s : list)
    if (s.empty()) return fail(std::string("StuffOptions.") + name + " holds an empty label");
  return true;
}

Matrix SelectRows(const Matrix& m, const std::vector<std::uint32_t>& rows) {
  Matrix out(static_cast<Eigen::Index>(rows.size()), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = m.row(rows[i]);
  return out;
}

}  // namespace

bool StuffOptions::IsValid(std::string* error) const {
  return CheckList(labels, "labels", error) && CheckList(thing_labels, "thing_labels", error);
}

std::vector<bool> FlagStuff(const Matrix& clip, const Matrix& label_embeddings,
                            int num_stuff_labels) {
  Require(label_embeddings.rows() > 0, "stuff removal: no label embeddings");
  Require(label_embeddings.cols() == clip.cols(),
          "stuff removal: label embedding dimension (" + std::to_string(label_embeddings.cols()) +
              ") differs from the CLIP dimension (" + std::to_string(clip.cols()) + ")");
  Require(num_stuff_labels >= 0 && num_stuff_labels <= label_embeddings.rows(),
          "stuff removal: num_stuff_labels (" + std::to_string(num_stuff_labels) +
              ") must be in [0, " + std::to_string(label_embeddings.rows()) + "]");
  Matrix labels = label_embeddings;
  NormalizeRows(labels);
  const Matrix sims = clip * labels.transpose();  // N x L; row norm does not change the argmax
  std::vector<bool> flags(static_cast<std::size_t>(clip.rows()), false);
  for (Eigen::Index i = 0; i < sims.rows(); ++i) {
    Eigen::Index best = 0;
    for (Eigen::Index l = 1; l < sims.cols(); ++l)
      if (sims(i, l) > sims(i, best)) best = l;
    flags[static_cast<std::size_t>(i)] = best < num_stuff_labels;
  }
  return flags;
}

std::vector<bool> FlagStuff(const TopologicalMap& map, TextEncoder& encoder,
                            const StuffOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  Require(map.clip.has_value(), "the map has no CLIP vectors (build it with a CLIP describer)");
  Require(encoder.Dim() == map.clip->cols(),
          "text encoder dimension (" + std::to_string(encoder.Dim()) +
              ") differs from the map's CLIP dimension (" + std::to_string(map.clip->cols()) + ")");
  std::vector<std::string> texts = options.labels;
  texts.insert(texts.end(), options.thing_labels.begin(), options.thing_labels.end());
  const Matrix emb = encoder.Encode(texts);
  Require(static_cast<std::size_t>(emb.rows()) == texts.size(),
          "text encoder returned " + std::to_string(emb.rows()) + " rows for " +
              std::to_string(texts.size()) + " texts");
  return FlagStuff(*map.clip, emb, static_cast<int>(options.labels.size()));
}

TopologicalMap RemoveNodes(const TopologicalMap& map, const std::vector<bool>& remove) {
  map.Validate();
  Require(remove.size() == map.NumNodes(),
          "remove mask size (" + std::to_string(remove.size()) + ") differs from node count (" +
              std::to_string(map.NumNodes()) + ")");
  constexpr std::uint32_t kGone = NodeId::kInvalidValue;
  std::vector<std::uint32_t> new_id(map.NumNodes(), kGone);
  std::vector<std::uint32_t> kept;
  for (std::size_t i = 0; i < map.NumNodes(); ++i)
    if (!remove[i]) new_id[i] = static_cast<std::uint32_t>(kept.size()), kept.push_back(static_cast<std::uint32_t>(i));

  TopologicalMap out;
  out.frames = map.frames;
  out.descriptor_name = map.descriptor_name;
  out.build_options_json = map.build_options_json;
  out.sessions = map.sessions;  // the frames keep their sessions (issue 26)
  for (const StaleNode& m : map.stale_nodes)
    if (new_id[m.node.value] != kGone) out.stale_nodes.push_back({NodeId(new_id[m.node.value]), m.last_seen_session, m.stale_in_session});
  out.nodes.reserve(kept.size());
  out.segments.reserve(kept.size());
  FrameId current;
  std::uint32_t index_in_frame = 0;
  for (std::uint32_t old : kept) {
    Node n = map.nodes[old];
    if (n.frame != current) current = n.frame, index_in_frame = 0;
    n.id = NodeId(static_cast<std::uint32_t>(out.nodes.size()));
    n.segment_index = index_in_frame++;
    out.nodes.push_back(n);
    out.segments.push_back(map.segments[old]);
  }
  out.descriptors = SelectRows(map.descriptors, kept);
  if (map.clip) out.clip = SelectRows(*map.clip, kept);
  for (const Edge& e : map.edges) {
    const std::uint32_t s = new_id[e.source.value], t = new_id[e.target.value];
    if (s == kGone || t == kGone) continue;
    Edge r = e;
    r.source = NodeId(s);  // renumbering is monotonic: s < t still holds
    r.target = NodeId(t);
    out.edges.push_back(r);
  }
  return out;
}

}  // namespace robohop
