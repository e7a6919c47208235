// Segment-level association accuracy against ground-truth instances.
#include "robohop/evaluation/association_eval.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>
#include <unordered_map>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/graph/edges.h"

namespace robohop {

namespace fs = std::filesystem;

bool AssociationEvalOptions::IsValid(std::string* error) const {
  if (!build.IsValid(error)) return false;
  for (const DescriberOptions& d : extra_describers)
    if (!d.IsValid(error)) return false;
  return fields::CheckRanges(*this, error);
}

cv::Mat ReadInstanceMask(const std::string& path) {
  Require(fs::is_regular_file(path), path + ": no such ground-truth instance mask");
  const cv::Mat raw = ReadImageUnchanged(path);
  Require(raw.channels() == 1 && (raw.depth() == CV_8U || raw.depth() == CV_16U),
          path + ": an instance mask must be a single-channel 8- or 16-bit PNG (one integer id per pixel)");
  cv::Mat ids;
  raw.convertTo(ids, CV_32S);
  return ids;
}

std::map<int, std::string> ReadCategories(const std::string& path) {
  std::ifstream f(path);
  Require(f.good(), path + ": cannot read the categories (no such file?)");
  std::map<int, std::string> out;
  try {
    const nlohmann::json j = nlohmann::json::parse(f);
    Require(j.is_object(), "expected an object {\"<instance id>\": \"<category>\"}");
    for (const auto& [key, value] : j.items()) {
      std::size_t used = 0;
      int id = 0;
      try { id = std::stoi(key, &used); } catch (const std::exception&) { used = 0; }
      Require(used == key.size() && id > 0, "instance id '" + key + "' is not a positive integer");
      Require(value.is_string(), "the category of instance " + key + " is not a string");
      out[id] = value.get<std::string>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": malformed JSON (" + e.what() + ")");
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  return out;
}

std::string AssociationDescriptorName(const DescriberOptions& options) {
  if (options.method == DescriberMethod::kNpy)
    return "npy:" + fs::path(options.descriptors_dir).lexically_normal().filename().string();
  return CreateDescriber(options)->Name();
}

namespace {

// One segment considered for evaluation.
struct Candidate {
  std::uint32_t image, segment;
  int instance;
  double iou;
};

// The assigned instance of each segment of one image (0: none) and its IoU.
void Assign(const FrameObservation& obs, const cv::Mat& gt, double min_iou, std::vector<int>* instance,
            std::vector<double>* iou) {
  std::unordered_map<int, std::int64_t> gt_area;
  for (int y = 0; y < gt.rows; ++y) {
    const int* row = gt.ptr<int>(y);
    for (int x = 0; x < gt.cols; ++x)
      if (row[x] > 0) ++gt_area[row[x]];
  }
  instance->assign(obs.segments.size(), 0);
  iou->assign(obs.segments.size(), 0.0);
  for (std::size_t s = 0; s < obs.segments.size(); ++s) {
    const Segment& seg = obs.segments[s];
    cv::Mat mask = DecodeMask(seg.mask);
    if (mask.size() != gt.size()) cv::resize(mask, mask, gt.size(), 0, 0, cv::INTER_NEAREST);
    std::unordered_map<int, std::int64_t> inter;
    std::int64_t area = 0;
    for (int y = 0; y < gt.rows; ++y) {
      const int* g = gt.ptr<int>(y);
      const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < gt.cols; ++x) {
        if (!m[x]) continue;
        ++area;
        if (g[x] > 0) ++inter[g[x]];
      }
    }
    // Best IoU; ties go to the lower id.
    std::vector<std::pair<int, std::int64_t>> sorted(inter.begin(), inter.end());
    std::sort(sorted.begin(), sorted.end());
    for (const auto& [id, n] : sorted) {
      const double v = static_cast<double>(n) / static_cast<double>(area + gt_area[id] - n);
      if (v > (*iou)[s]) (*iou)[s] = v, (*instance)[s] = id;
    }
    if ((*iou)[s] < min_iou) (*instance)[s] = 0;
  }
}

}  // namespace

AssociationEvalResult EvaluateAssociation(const std::vector<FrameObservation>& observations,
                                          const std::vector<cv::Mat>& instances,
                                          const std::map<int, std::string>& categories,
                                          const std::vector<AssociationDescriptorSet>& descriptors,
                                          const AssociationEvalOptions& options) {
  RequireValid(options, "invalid association options");
  Require(observations.size() >= 2, "association evaluation needs at least two images, got " +
                                        std::to_string(observations.size()));
  Require(instances.size() == observations.size(),
          "association evaluation: " + std::to_string(instances.size()) + " instance masks for " +
              std::to_string(observations.size()) + " images");
  Require(!descriptors.empty(), "association evaluation: no descriptors to evaluate");
  for (const auto& d : descriptors) {
    Require(d.per_image.size() == observations.size(),
            "association evaluation: descriptor '" + d.name + "' has " + std::to_string(d.per_image.size()) +
                " matrices for " + std::to_string(observations.size()) + " images");
    for (std::size_t i = 0; i < observations.size(); ++i)
      Require(static_cast<std::size_t>(d.per_image[i].rows()) == observations[i].segments.size() &&
                  d.per_image[i].cols() == d.per_image[0].cols(),
              "association evaluation: descriptor '" + d.name + "' of image " + std::to_string(i) + " has " +
                  std::to_string(d.per_image[i].rows()) + " rows for " +
                  std::to_string(observations[i].segments.size()) + " segments (or another dimension)");
  }

  AssociationEvalResult result;
  result.images = observations.size();
  std::vector<Candidate> cands;
  std::vector<int> evaluated_instance;  // per node of the map of the images: instance id, 0 if not evaluated
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const FrameObservation& obs = observations[i];
    const cv::Size size(obs.frame.width, obs.frame.height);
    Require(instances[i].type() == CV_32S && !instances[i].empty(),
            "association evaluation: the instance mask of image " + std::to_string(i) + " must be CV_32S");
    cv::Mat gt = instances[i];
    if (gt.size() != size) cv::resize(gt, gt, size, 0, 0, cv::INTER_NEAREST);
    std::set<int> ids;
    for (int y = 0; y < gt.rows; ++y)
      for (int x = 0; x < gt.cols; ++x) ids.insert(gt.at<int>(y, x));
    for (int id : ids)
      Require(id <= 0 || categories.count(id),
              "instance id " + std::to_string(id) + " (image " +
                  (obs.frame.source_path.empty() ? std::to_string(i) : obs.frame.source_path) +
                  ") has no category");
    std::vector<int> inst;
    std::vector<double> iou;
    Assign(obs, gt, options.min_iou, &inst, &iou);
    const double min_area = options.min_area_fraction * size.area();
    for (std::size_t s = 0; s < obs.segments.size(); ++s) {
      ++result.segments_total;
      if (static_cast<double>(obs.segments[s].area) < min_area) ++result.segments_small;
      else if (inst[s] == 0) ++result.segments_unassigned;
      else cands.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(s), inst[s], iou[s]});
      evaluated_instance.push_back(static_cast<double>(obs.segments[s].area) < min_area ? 0 : inst[s]);
    }
  }
  {  // the map's inter-image edges, judged by the instances of their ends
    const TopologicalMap map = MapOfObservations(observations);
    const std::vector<Edge> inter = BuildInterEdges(map, options.build.graph, FrameId(0), options.build.keypoints);
    result.edges.total = inter.size();
    for (const Edge& e : inter) {
      const int a = evaluated_instance[e.source.value], b = evaluated_instance[e.target.value];
      if (a == 0 || b == 0) continue;
      ++result.edges.judged;
      result.edges.correct += a == b;
    }
    if (result.edges.judged > 0)
      result.edges.precision = static_cast<double>(result.edges.correct) / static_cast<double>(result.edges.judged);
    if (!cands.empty())
      result.edges.correct_per_segment = static_cast<double>(result.edges.correct) / static_cast<double>(cands.size());
  }
  // Segments with no candidate in another image cannot be matched at all.
  std::set<std::uint32_t> images_with;
  for (const Candidate& c : cands) images_with.insert(c.image);
  if (images_with.size() < 2) {
    for (const auto& d : descriptors) result.descriptors.push_back({d.name, 0, 0, {}});
    return result;  // nothing evaluable
  }
  result.segments = cands.size();
  std::set<int> inst_set;
  std::set<std::string> cat_set;
  std::map<int, std::set<std::uint32_t>> images_of;
  for (const Candidate& c : cands) {
    inst_set.insert(c.instance);
    cat_set.insert(categories.at(c.instance));
    images_of[c.instance].insert(c.image);
  }
  result.instances = inst_set.size();
  result.categories = cat_set.size();
  for (const Candidate& c : cands) result.segments_matchable += images_of[c.instance].size() > 1;

  for (const auto& d : descriptors) {
    const Eigen::Index dim = d.per_image[0].cols();
    Matrix m(static_cast<Eigen::Index>(cands.size()), dim);
    for (std::size_t k = 0; k < cands.size(); ++k)
      m.row(static_cast<Eigen::Index>(k)) = d.per_image[cands[k].image].row(cands[k].segment);
    AssociationDescriptorResult r;
    r.descriptor = d.name;
    std::size_t inst_ok = 0, cat_ok = 0;
    constexpr Eigen::Index kBlock = 256;
    for (Eigen::Index b0 = 0; b0 < m.rows(); b0 += kBlock) {
      const Eigen::Index rows = std::min(kBlock, m.rows() - b0);
      const Matrix sim = m.middleRows(b0, rows) * m.transpose();
      for (Eigen::Index q = 0; q < rows; ++q) {
        const Candidate& qc = cands[static_cast<std::size_t>(b0 + q)];
        Eigen::Index best = -1;
        float best_sim = 0;
        for (Eigen::Index g = 0; g < m.rows(); ++g) {
          if (cands[static_cast<std::size_t>(g)].image == qc.image) continue;
          if (best < 0 || sim(q, g) > best_sim) best = g, best_sim = sim(q, g);
        }
        const Candidate& mc = cands[static_cast<std::size_t>(best)];
        AssociationMatch match{qc.image, qc.segment, qc.instance, qc.iou, mc.image, mc.segment,
                               mc.instance, best_sim, mc.instance == qc.instance,
                               categories.at(mc.instance) == categories.at(qc.instance)};
        inst_ok += match.instance_correct;
        cat_ok += match.category_correct;
        r.matches.push_back(match);
      }
    }
    r.instance_accuracy = static_cast<double>(inst_ok) / static_cast<double>(cands.size());
    r.category_accuracy = static_cast<double>(cat_ok) / static_cast<double>(cands.size());
    result.descriptors.push_back(std::move(r));
  }
  return result;
}

AssociationEvalResult EvaluateAssociationDataset(const std::string& dir, const AssociationEvalOptions& options,
                                                 const ProgressCallback& progress, int threads) {
  RequireValid(options, "invalid association options");
  Require(fs::is_directory(dir), dir + ": no such data set folder");
  const fs::path root(dir);
  Require(fs::is_directory(root / "images"), (root / "images").string() + ": no such folder (expected DIR/images/)");
  Require(fs::is_directory(root / "instances"),
          (root / "instances").string() + ": no such folder (expected DIR/instances/<stem>.png)");
  const std::vector<std::string> paths = ListImages({(root / "images").string()});
  const std::map<int, std::string> categories = ReadCategories((root / "categories.json").string());

  const std::size_t n = paths.size();
  std::vector<FrameObservation> obs(n);
  std::vector<cv::Mat> gts(n);
  std::vector<std::vector<Matrix>> extra(options.extra_describers.size(), std::vector<Matrix>(n));
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;
  auto worker = [&] {
    std::unique_ptr<FrameProcessor> processor;
    std::vector<std::unique_ptr<Describer>> describers;
    for (std::size_t i; (i = next++) < n && !cancelled;) {
      try {
        if (!processor) {
          processor = std::make_unique<FrameProcessor>(options.build);
          for (const auto& d : options.extra_describers) describers.push_back(CreateDescriber(d));
        }
        const cv::Mat image = ReadImage(paths[i]);
        const std::string gt_path = (root / "instances" / (fs::path(paths[i]).stem().string() + ".png")).string();
        gts[i] = ReadInstanceMask(gt_path);
        Require(gts[i].size() == image.size(),
                gt_path + ": the instance mask is " + std::to_string(gts[i].cols) + "x" + std::to_string(gts[i].rows) +
                    " but its image " + paths[i] + " is " + std::to_string(image.cols) + "x" +
                    std::to_string(image.rows));
        obs[i] = processor->ProcessImage(image, paths[i]);
        for (std::size_t k = 0; k < describers.size(); ++k)
          extra[k][i] = describers[k]->Describe(obs[i].image, obs[i].segments, paths[i]);
        obs[i].image.release();
      } catch (...) {
        errors[i] = std::current_exception();
      }
      const std::size_t d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (!progress(d, n)) cancelled = true;
      }
    }
  };
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int count = std::clamp(threads > 0 ? threads : hw, 1, static_cast<int>(std::max<std::size_t>(1, n)));
  std::vector<std::thread> pool;
  for (int t = 0; t < count; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  Require(!cancelled, "cancelled");

  std::vector<AssociationDescriptorSet> sets;
  sets.push_back({AssociationDescriptorName(options.build.describer), {}});
  for (auto& o : obs) sets[0].per_image.push_back(o.descriptors);
  for (std::size_t k = 0; k < extra.size(); ++k)
    sets.push_back({AssociationDescriptorName(options.extra_describers[k]), std::move(extra[k])});
  return EvaluateAssociation(obs, gts, categories, sets, options);
}

}  // namespace robohop
