// One seed of the navigation suite: world, teach run, maps, goals.
#include "robohop/evaluation/navigation_eval_world.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/rle.h"
#include "robohop/localization/localizer.h"
#include "robohop/core/matrix.h"
#include "robohop/sessions/merge.h"

namespace robohop::internal {

Matrix WithContext(const Matrix& one_hot, const Matrix& context) {
  Matrix out(one_hot.rows(), one_hot.cols() + context.cols());
  out << one_hot, kGroundTruthContextWeight * context;
  NormalizeRows(out);
  return out;
}

navigation::Observation GroundTruthObservation(const cv::Mat& ids, int dim, double min_area_fraction) {
  navigation::Observation obs;
  obs.image_size = ids.size();
  std::vector<std::int64_t> counts(static_cast<std::size_t>(std::max(dim, 0)), 0);  // per-step: dense
  for (int r = 0; r < ids.rows; ++r) {
    const int* row = ids.ptr<int>(r);
    for (int c = 0; c < ids.cols; ++c)
      if (row[c] > 0 && row[c] < dim) ++counts[static_cast<std::size_t>(row[c])];
  }
  std::vector<int> kept;
  const double min_area = min_area_fraction * ids.total();
  for (int id = 1; id < dim; ++id)
    if (counts[static_cast<std::size_t>(id)] > 0 && counts[static_cast<std::size_t>(id)] >= min_area)
      kept.push_back(id);
  obs.descriptors = Matrix::Zero(static_cast<Eigen::Index>(kept.size()), dim);
  for (std::size_t i = 0; i < kept.size(); ++i) {
    obs.segments.push_back(MakeSegment(EncodeMask(ids == kept[i])));
    obs.descriptors(static_cast<Eigen::Index>(i), kept[i]) = 1.f;
  }
  if (!kept.empty()) {
    std::vector<FrameObservation> one(1);
    one[0].frame.width = ids.cols;
    one[0].frame.height = ids.rows;
    one[0].segments = obs.segments;
    one[0].descriptors = obs.descriptors;
    obs.aggregated = WithContext(obs.descriptors, AggregateQueries(one, GraphOptions{}, false, 1));
  } else {
    obs.aggregated = Matrix(0, 2 * dim);
  }
  return obs;
}

std::size_t StartIndex(const simulation::TeachRun& teach, std::uint32_t goal_frame, NavigationSplit split) {
  if (split == NavigationSplit::kFull) return 0;
  const double before = split == NavigationSplit::kEasy ? 3.0 : 5.0;
  const double target = teach.path_m[goal_frame] - before;
  std::size_t s = 0;
  while (s + 1 < goal_frame && teach.path_m[s + 1] <= target) ++s;
  return s;
}

namespace {

MapBuildOptions ClassicalBuild(const NavigationEvalOptions& o) {
  MapBuildOptions build = o.build;
  build.processing_width = o.camera.width;
  return build;
}

std::shared_ptr<const navigation::NavigationMap> BuildClassical(const std::vector<cv::Mat>& images,
                                                                const NavigationEvalOptions& o) {
  const MapBuildOptions build = ClassicalBuild(o);
  return navigation::NavigationMap::Create(std::make_shared<const TopologicalMap>(BuildMapFromImages(images, build)),
                                           o.navigation_map, build);
}

// The first and second sessions merged (sessions::MergeMaps: the second
// linked to the first, the first's nodes it does not re-observe marked
// stale), as a navigation map.
void BuildMerged(SeedWorld& w, const NavigationEvalOptions& o) {
  std::vector<sessions::MergeInput> inputs;
  inputs.push_back({w.classical_first->map(), "first"});
  inputs.push_back({w.classical->map(), "second"});
  sessions::MergeOptions merge = o.merge;
  merge.link.threads = 1;  // the seeds run in parallel already
  sessions::MergeResult merged = sessions::MergeMaps(std::move(inputs), merge);
  w.merge_report = std::move(merged.report);
  w.classical_merged = navigation::NavigationMap::Create(std::make_shared<const TopologicalMap>(std::move(merged.map)),
                                                         o.navigation_map, ClassicalBuild(o));
}

void Render(const simulation::World& world, const simulation::TeachRun& teach, const simulation::CameraOptions& camera,
            std::vector<cv::Mat>* images, std::vector<cv::Mat>* ids) {
  simulation::Renderer renderer(world, camera);
  for (const simulation::Pose2D& p : teach.poses) {
    const simulation::RenderedFrame& f = renderer.Render(p);
    images->push_back(f.bgr.clone());
    ids->push_back(f.instance_ids.clone());
  }
}

void BuildGroundTruth(SeedWorld& w, const NavigationEvalOptions& o) {
  std::vector<FrameObservation> frames;
  for (std::size_t i = 0; i < w.teach_ids.size(); ++i) {
    navigation::Observation obs = GroundTruthObservation(w.teach_ids[i], w.gt_dim, o.build.segmenter.min_area_fraction);
    FrameObservation f;
    f.frame.id = FrameId(static_cast<std::uint32_t>(i));
    f.frame.width = obs.image_size.width;
    f.frame.height = obs.image_size.height;
    f.segments = std::move(obs.segments);
    f.descriptors = std::move(obs.descriptors);
    frames.push_back(std::move(f));
  }
  auto map = std::make_shared<TopologicalMap>(MapOfObservations(frames));
  GraphOptions graph = o.build.graph;
  graph.inter_threshold = 0.5f;  // one-hot: 1 for the same instance, 0 otherwise
  graph.fallback_edge = false;
  BuildEdges(*map, graph, FrameId(0));
  Matrix node_descriptors = WithContext(map->descriptors, AggregateQueries(frames, GraphOptions{}, false, 1));
  std::vector<bool> stuff(map->NumNodes());
  for (std::size_t i = 0; i < stuff.size(); ++i) {
    Eigen::Index id = 0;
    map->descriptors.row(static_cast<Eigen::Index>(i)).maxCoeff(&id);
    // Floor and ceiling (one instance each, seen everywhere) would join
    // everything at zero cost; walls (one per room side) stay.
    const std::string& category = w.world.CategoryOf(static_cast<int>(id));
    stuff[i] = category == "floor" || category == "ceiling";
  }
  // Observations are made by GroundTruthObservation, not from images.
  w.ground_truth = navigation::NavigationMap::Create(std::move(map), std::move(node_descriptors), stuff, 1, std::nullopt,
                                              o.navigation_map.retriangulate);
}

// Goals: (frame, object) pairs where a non-stuff object covers >= 4% of a
// teach frame near its centre, within 0.9 m (geodesic) of that pose, at
// least 5.5 m of path after the start (so every split has a start), with
// every split's start at least success_distance + 1.5 m away from it.
void ChooseGoals(SeedWorld& w, const NavigationEvalOptions& o) {
  std::vector<GoalChoice> candidates;
  const double min_area = 0.04 * o.camera.width * o.camera.height;
  for (std::size_t f = 0; f < w.teach.poses.size(); ++f) {
    if (w.teach.path_m[f] < 5.5) continue;
    const cv::Mat& ids = w.teach_ids[f];
    std::map<int, std::pair<std::int64_t, double>> stats;  // count, sum x
    for (int r = 0; r < ids.rows; ++r) {
      const int* row = ids.ptr<int>(r);
      for (int c = 0; c < ids.cols; ++c) {
        auto& s = stats[row[c]];
        ++s.first;
        s.second += c;
      }
    }
    for (const auto& [id, s] : stats) {
      if (id <= 0 || s.first < min_area || simulation::World::IsStuff(w.world.CategoryOf(id))) continue;
      const double cx = s.second / s.first;
      if (std::abs(cx - o.camera.width / 2.0) > 0.3 * o.camera.width) continue;
      auto it = w.fields.find(id);
      if (it == w.fields.end())
        it = w.fields.emplace(id, simulation::GeodesicField::ToObject(w.world, id, o.robot.radius)).first;
      const simulation::Pose2D& p = w.teach.poses[f];
      if (it->second.At({p.x, p.y}) > 0.9) continue;
      // Every split must start clearly outside the success region.
      bool far = true;
      for (const NavigationSplit split : {NavigationSplit::kEasy, NavigationSplit::kHard, NavigationSplit::kFull}) {
        const simulation::Pose2D& s = w.teach.poses[StartIndex(w.teach, static_cast<std::uint32_t>(f), split)];
        far = far && it->second.At({s.x, s.y}) >= o.success_distance + 1.5;
      }
      if (far) candidates.push_back({id, static_cast<std::uint32_t>(f)});
    }
  }
  Require(!candidates.empty(), "navigation eval: seed " + std::to_string(w.seed) +
                                   " has no goal object seen up close on its teach run");
  std::vector<int> used;
  for (int e = 0; e < o.episodes; ++e) {
    std::mt19937 rng(w.seed * 7919u + static_cast<std::uint32_t>(e) * 104729u + 17u);
    GoalChoice pick = candidates[rng() % candidates.size()];
    for (int tries = 0; tries < 20 && std::find(used.begin(), used.end(), pick.instance) != used.end(); ++tries)
      pick = candidates[rng() % candidates.size()];
    used.push_back(pick.instance);
    w.goals.push_back(pick);
  }
}

}  // namespace

std::vector<NodeId> GoalNodes(const SeedWorld& w, const TopologicalMap& map, const GoalChoice& goal) {
  return GoalNodesOf(w.teach_ids, map, 0, goal);
}

std::vector<NodeId> GoalNodesOf(const std::vector<cv::Mat>& ids, const TopologicalMap& map, std::uint32_t first_frame,
                                const GoalChoice& goal) {
  std::vector<NodeId> nodes;
  const long frames = static_cast<long>(std::min<std::size_t>(ids.size(), map.NumFrames() - first_frame));
  for (long f = std::max(0L, static_cast<long>(goal.frame) - 2);
       f <= std::min(frames - 1, static_cast<long>(goal.frame) + 2); ++f) {
    const cv::Mat is_goal = ids[f] == goal.instance;
    const auto [first, last] = map.FrameNodes(FrameId(first_frame + static_cast<std::uint32_t>(f)));
    for (std::uint32_t n = first.value; n < last.value; ++n) {
      const cv::Mat mask = DecodeMask(map.segments[n].mask);
      if (mask.size() != is_goal.size()) continue;
      const int inside = cv::countNonZero(mask & is_goal);
      if (2 * inside >= cv::countNonZero(mask)) nodes.push_back(NodeId(n));
    }
  }
  return nodes;
}

std::vector<int> NodeInstances(const TopologicalMap& map, std::uint32_t first_frame, const std::vector<cv::Mat>& ids) {
  std::vector<int> out(map.NumNodes(), 0);
  std::map<int, std::int64_t> counts;
  for (std::size_t f = 0; f < ids.size() && first_frame + f < map.NumFrames(); ++f) {
    const cv::Mat& image = ids[f];  // CV_32S
    const auto [first, last] = map.FrameNodes(FrameId(first_frame + static_cast<std::uint32_t>(f)));
    for (std::uint32_t n = first.value; n < last.value; ++n) {
      const RleMask& rle = map.segments[n].mask;
      if (rle.height != image.rows || rle.width != image.cols) continue;
      counts.clear();
      // Column-major runs, zeros first: odd runs are inside.
      std::int64_t at = 0;
      const std::int64_t total = static_cast<std::int64_t>(image.rows) * image.cols;
      for (std::size_t r = 0; r < rle.counts.size() && at < total; ++r) {
        const std::int64_t end = std::min(total, at + static_cast<std::int64_t>(rle.counts[r]));
        if (r % 2 == 1)
          for (std::int64_t k = at; k < end; ++k)
            ++counts[image.at<int>(static_cast<int>(k % image.rows), static_cast<int>(k / image.rows))];
        at = end;
      }
      std::int64_t best = 0;
      for (const auto& [id, c] : counts)
        if (c > best) best = c, out[n] = id;
    }
  }
  return out;
}

void CheckMerge(const SeedWorld& w, const NavigationEvalOptions& o, NavigationSeedMerge* m) {
  if (!w.classical_merged) return;
  const TopologicalMap& map = w.classical_merged->map();
  const std::uint32_t second = static_cast<std::uint32_t>(w.first_ids.size());
  std::vector<int> instance = NodeInstances(map, 0, w.first_ids);
  const std::vector<int> later = NodeInstances(map, second, w.teach_ids);
  for (std::size_t n = map.SessionNodes(1).first.value; n < map.NumNodes(); ++n) instance[n] = later[n];
  auto pose_of = [&](NodeId n) {
    const std::uint32_t f = map.nodes[n.value].frame.value;
    return f < second ? w.first_teach.poses[f] : w.teach.poses[f - second];
  };
  auto far = [&](const Edge& e) {
    const simulation::Pose2D a = pose_of(e.source), b = pose_of(e.target);
    return std::hypot(a.x - b.x, a.y - b.y) > 1.5;
  };
  for (const Edge& e : map.edges) {
    if (e.type != EdgeType::kCrossSession) continue;
    m->cross_session_edges_far += far(e) ? 1 : 0;
    if (instance[e.source.value] != 0 && instance[e.source.value] == instance[e.target.value])
      ++m->cross_session_edges_same_object;
  }
  for (const Edge& e : w.classical_merged->planning_graph().edges) {
    if (e.type != EdgeType::kCrossSession) continue;
    ++m->planning_cross_session_edges;
    m->planning_cross_session_edges_far += far(e) ? 1 : 0;
  }
  std::vector<int> changed;
  for (const simulation::ObjectChange& c : m->changes) changed.push_back(c.instance_id);
  auto is_changed = [&](NodeId n) {
    return std::find(changed.begin(), changed.end(), instance[n.value]) != changed.end();
  };
  for (const StaleNode& s : map.stale_nodes) m->stale_nodes_changed += is_changed(s.node) ? 1 : 0;
  const std::vector<bool>& stuff = w.classical_merged->stuff();
  for (std::uint32_t n = 0; n < map.SessionNodes(1).first.value; ++n)
    if (!stuff[n] && is_changed(NodeId(n))) ++m->changed_nodes;
  (void)o;
}

std::optional<std::uint32_t> FirstSessionGoalFrame(const SeedWorld& w, const GoalChoice& goal,
                                                   const NavigationEvalOptions& o) {
  const simulation::Pose2D& at = w.teach.poses[goal.frame];
  const double min_area = 0.04 * o.camera.width * o.camera.height;
  std::optional<std::uint32_t> best, most;
  double best_d = 0;
  long most_pixels = 0;
  for (std::size_t f = 0; f < w.first_ids.size(); ++f) {
    const cv::Mat is_goal = w.first_ids[f] == goal.instance;
    const long pixels = cv::countNonZero(is_goal);
    if (pixels == 0) continue;
    if (pixels > most_pixels) most_pixels = pixels, most = static_cast<std::uint32_t>(f);
    const cv::Moments m = cv::moments(is_goal, true);
    const double cx = m.m10 / std::max(1.0, m.m00);
    if (pixels < min_area || std::abs(cx - o.camera.width / 2.0) > 0.3 * o.camera.width) continue;
    const simulation::Pose2D& p = w.first_teach.poses[f];
    const double d = std::hypot(p.x - at.x, p.y - at.y) + 0.5 * std::abs(std::remainder(p.yaw - at.yaw, 2 * CV_PI));
    if (!best || d < best_d) best_d = d, best = static_cast<std::uint32_t>(f);
  }
  return best ? best : most;
}

std::vector<NodeId> EpisodeGoalNodes(const SeedWorld& w, NavigationMapKind kind, const TopologicalMap& map,
                                     const GoalChoice& goal, const NavigationEvalOptions& o) {
  if (kind == NavigationMapKind::kTeach || kind == NavigationMapKind::kSecond) return GoalNodes(w, map, goal);
  std::vector<NodeId> nodes;
  if (const std::optional<std::uint32_t> f = FirstSessionGoalFrame(w, goal, o))
    nodes = GoalNodesOf(w.first_ids, map, 0, GoalChoice{goal.instance, *f});
  if (kind == NavigationMapKind::kMerged) {  // the second session's frames follow the first's
    const std::vector<NodeId> second =
        GoalNodesOf(w.teach_ids, map, static_cast<std::uint32_t>(w.first_ids.size()), goal);
    // The first session's views only where a cross-session edge joins them
    // to one of the second's: the object seen at the same place (a moved
    // object's old views lead to where it no longer is).
    std::vector<char> is_second(map.NumNodes(), 0), linked(map.NumNodes(), 0);
    for (const NodeId n : second) is_second[n.value] = 1;
    for (const Edge& e : map.edges) {
      if (e.type != EdgeType::kCrossSession) continue;
      if (is_second[e.target.value]) linked[e.source.value] = 1;
      if (is_second[e.source.value]) linked[e.target.value] = 1;
    }
    std::erase_if(nodes, [&](NodeId n) { return !linked[n.value]; });
    nodes.insert(nodes.end(), second.begin(), second.end());
  }
  return nodes;
}

std::unique_ptr<SeedWorld> PrepareSeed(std::uint32_t seed, const NavigationEvalOptions& o, bool classical,
                                       bool ground_truth) {
  auto w = std::make_unique<SeedWorld>();
  w->seed = seed;
  simulation::WorldOptions wo = o.world;
  wo.seed = seed;
  std::vector<cv::Mat> images;
  if (o.change > 0) {  // the first session taught before the change
    wo.change = 0;
    w->first_world = simulation::World::Generate(wo);
    w->first_teach = simulation::PlanTeachRun(w->first_world, o.teach);
    std::vector<cv::Mat> first_images;
    Render(w->first_world, w->first_teach, o.camera, &first_images, &w->first_ids);
    // The first session's map only for the maps that use it (second alone: not mapped).
    if (classical && (o.RunsChangeMap(NavigationMapKind::kFirst) || o.RunsChangeMap(NavigationMapKind::kMerged)))
      w->classical_first = BuildClassical(first_images, o);
    wo.change = o.change;
    wo.change_seed = o.change_seed;
  }
  w->world = simulation::World::Generate(wo);
  w->teach = simulation::PlanTeachRun(w->world, o.teach);
  for (const auto& [id, category] : w->world.Categories()) w->gt_dim = std::max(w->gt_dim, id + 1);
  Render(w->world, w->teach, o.camera, &images, &w->teach_ids);
  if (classical) w->classical = BuildClassical(images, o);
  if (classical && o.change > 0 && o.RunsChangeMap(NavigationMapKind::kMerged)) BuildMerged(*w, o);
  if (ground_truth) BuildGroundTruth(*w, o);
  ChooseGoals(*w, o);
  return w;
}

}  // namespace robohop::internal
