// Evaluates and tunes the classical segment describer: segments + describes
// every Gardens Point day_left (map) and day_right (query) frame at 320x180
// (INTER_AREA), matches each day_right segment to its nearest day_left
// segment by dot product over the whole map, and reports segment-level
// Recall@1 (best match's frame within --tolerance of the query's frame), the
// segment counts and the single-thread time per frame.
//
//   cmake ... -DROBOHOP_BUILD_TOOLS=ON && ninja tune_classical
//   tune_classical --data ../shared/data/gardens_point [--k 300 --colour-weight 0.8 ...]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/image_io.h"
#include "robohop/description/classical.h"
#include "robohop/graph/aggregation.h"
#include "robohop/graph/edges.h"
#include "robohop/segmentation/segmenter.h"

using namespace robohop;
using Clock = std::chrono::steady_clock;

namespace {

struct Side {
  Matrix descriptors;
  std::vector<float> xs, ys;  // segment centroids
  std::vector<int> frame_of_row;
  std::vector<int> segments_per_frame;
  double segment_s = 0, describe_s = 0;
  std::vector<double> frame_ms;  // segmentation + description per frame
};

Side Process(const std::vector<cv::Mat>& images, Segmenter& seg, Describer& desc) {
  Side side;
  std::vector<Matrix> parts;
  for (std::size_t f = 0; f < images.size(); ++f) {
    const auto t0 = Clock::now();
    const std::vector<Segment> s = seg.Segment(images[f], "frame");
    const auto t1 = Clock::now();
    parts.push_back(desc.Describe(images[f], s, "frame"));
    const auto t2 = Clock::now();
    side.segment_s += std::chrono::duration<double>(t1 - t0).count();
    side.describe_s += std::chrono::duration<double>(t2 - t1).count();
    side.frame_ms.push_back(1000 * std::chrono::duration<double>(t2 - t0).count());
    side.segments_per_frame.push_back(static_cast<int>(s.size()));
    for (std::size_t i = 0; i < s.size(); ++i) {
      side.frame_of_row.push_back(static_cast<int>(f));
      side.xs.push_back(s[i].centroid_x);
      side.ys.push_back(s[i].centroid_y);
    }
  }
  side.descriptors.resize(static_cast<Eigen::Index>(side.frame_of_row.size()), desc.Dim());
  Eigen::Index r = 0;
  for (const Matrix& p : parts) {
    side.descriptors.middleRows(r, p.rows()) = p;
    r += p.rows();
  }
  return side;
}

// Graph of one side: Delaunay edges within each frame, plus Eq. 1 edges
// between frames up to `window` apart (0 = none).
std::vector<Edge> SideEdges(const Side& side, int window, float threshold) {
  std::vector<Edge> edges;
  std::vector<std::uint32_t> first = {0};
  for (int n : side.segments_per_frame) first.push_back(first.back() + n);
  for (std::size_t f = 0; f + 1 < first.size(); ++f) {
    const std::vector<float> xs(side.xs.begin() + first[f], side.xs.begin() + first[f + 1]);
    const std::vector<float> ys(side.ys.begin() + first[f], side.ys.begin() + first[f + 1]);
    for (const auto& [i, j] : DelaunayEdges(xs, ys))
      edges.push_back(MakeEdge(NodeId(first[f] + i), NodeId(first[f] + j), EdgeType::kIntra));
    for (int d = 1; d <= window && f + d + 1 < first.size(); ++d) {
      const auto rows = [&](std::size_t g) {
        return Matrix(side.descriptors.middleRows(first[g], first[g + 1] - first[g]));
      };
      for (const Edge& e : AssociateFrames(rows(f), NodeId(first[f]), rows(f + d),
                                           NodeId(first[f + d]), threshold, true, false))
        edges.push_back(e);
    }
  }
  return edges;
}

double Recall(const Matrix& map, const std::vector<int>& map_frames, const Matrix& query,
              const std::vector<int>& query_frames, int tolerance) {
  long correct = 0;
  const Eigen::Index nq = query.rows(), block = 1024;
  for (Eigen::Index q0 = 0; q0 < nq; q0 += block) {
    const Eigen::Index nb = std::min(block, nq - q0);
    const Eigen::MatrixXf s = query.middleRows(q0, nb) * map.transpose();
    for (Eigen::Index i = 0; i < nb; ++i) {
      Eigen::Index best;
      s.row(i).maxCoeff(&best);
      correct += std::abs(map_frames[best] - query_frames[q0 + i]) <= tolerance;
    }
  }
  return nq > 0 ? static_cast<double>(correct) / nq : 0.0;
}

// Segment identity: each frame vs a copy of itself warped (scale 1.1,
// shift -20,-6 px, brighter by 20), both segmented independently. A segment of
// the original whose warped mask overlaps one warped-image segment with
// IoU >= 0.5 has that segment as ground truth; returns the fraction of such
// segments whose nearest neighbour (among the warped image's segments) is it.
double IdentityAccuracy(const std::vector<cv::Mat>& images, int step, Segmenter& seg,
                        Describer& desc, long* counted) {
  long correct = 0, total = 0;
  for (std::size_t f = 0; f < images.size(); f += step) {
    const cv::Mat& a = images[f];
    const cv::Mat warp = (cv::Mat_<double>(2, 3) << 1.1, 0, -20, 0, 1.1, -6);
    cv::Mat b;
    cv::warpAffine(a, b, warp, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    b += cv::Scalar(20, 20, 20);
    const std::vector<Segment> sa = seg.Segment(a, "a"), sb = seg.Segment(b, "b");
    if (sa.empty() || sb.empty()) continue;
    const Matrix da = desc.Describe(a, sa, "a"), db = desc.Describe(b, sb, "b");
    std::vector<cv::Mat> mb;
    for (const Segment& s : sb) mb.push_back(DecodeMask(s.mask));
    for (std::size_t i = 0; i < sa.size(); ++i) {
      cv::Mat wa;
      cv::warpAffine(DecodeMask(sa[i].mask), wa, warp, a.size(), cv::INTER_NEAREST);
      int gt = -1;
      double best_iou = 0.5;
      for (std::size_t j = 0; j < sb.size(); ++j) {
        const double inter = cv::countNonZero(wa & mb[j]);
        if (inter == 0) continue;
        const double iou = inter / cv::countNonZero(wa | mb[j]);
        if (iou >= best_iou) best_iou = iou, gt = static_cast<int>(j);
      }
      if (gt < 0) continue;
      Eigen::Index nn;
      (db * da.row(i).transpose()).maxCoeff(&nn);
      correct += nn == gt;
      ++total;
    }
  }
  *counted = total;
  return total > 0 ? static_cast<double>(correct) / total : 0.0;
}

std::vector<cv::Mat> Load(const std::string& dir, int frames, cv::Size size) {
  std::vector<std::string> paths = ListImages({dir});
  if (frames > 0 && static_cast<int>(paths.size()) > frames) paths.resize(frames);
  std::vector<cv::Mat> out;
  for (const std::string& p : paths) {
    cv::Mat small;
    cv::resize(ReadImage(p), small, size, 0, 0, cv::INTER_AREA);
    out.push_back(small);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Segment-level Recall@1 of the classical describer on Gardens Point"};
  std::string data;
  int frames = 0, tolerance = 5, width = 320, height = 180;
  SegmenterOptions so;
  ClassicalDescriberOptions co;
  std::string label;
  int layers = 2, inter_window = 0, identity_step = 10;
  float inter_threshold = 0.9f;
  app.add_option("--data", data, "Gardens Point folder with day_left/ and day_right/")->required();
  app.add_option("--frames", frames, "Use only the first N frames of each side (0 = all)");
  app.add_option("--tolerance", tolerance, "Frame tolerance for a correct match");
  app.add_option("--width", width);
  app.add_option("--height", height);
  app.add_option("--label", label, "Name printed in the RESULT line");
  app.add_option("--layers", layers, "Also report Recall@1 after 1..N aggregation layers (Eq. 2)");
  app.add_option("--inter-window", inter_window,
                 "Aggregation graph: Eq. 1 edges to frames up to N apart (0 = Delaunay only)");
  app.add_option("--inter-threshold", inter_threshold, "Eq. 1 threshold for those edges");
  app.add_option("--identity-step", identity_step,
                 "Segment-identity check on every Nth day_left frame (0 = off)");
  app.add_option("--k", so.felzenszwalb_k)->capture_default_str();
  app.add_option("--sigma", so.felzenszwalb_sigma)->capture_default_str();
  app.add_option("--min-size", so.felzenszwalb_min_size)->capture_default_str();
  app.add_option("--min-area", so.min_area_fraction)->capture_default_str();
  app.add_option("--sliver", so.felzenszwalb_sliver_fraction)->capture_default_str();
  app.add_option("--orientation-bins", co.orientation_bins)->capture_default_str();
  app.add_option("--cell-size", co.cell_size)->capture_default_str();
  app.add_option("--grid-stride", co.grid_stride)->capture_default_str();
  app.add_option("--context-cell-size", co.context_cell_size)->capture_default_str();
  app.add_option("--context-weight", co.context_weight)->capture_default_str();
  app.add_option("--gradient-sigma", co.gradient_sigma)->capture_default_str();
  app.add_option("--contrast-floor", co.contrast_floor)->capture_default_str();
  app.add_option("--l-bins", co.colour_l_bins)->capture_default_str();
  app.add_option("--ab-bins", co.colour_ab_bins)->capture_default_str();
  app.add_option("--ab-range", co.colour_ab_range)->capture_default_str();
  app.add_option("--geometry-bins", co.geometry_bins)->capture_default_str();
  app.add_option("--bump-sigma", co.geometry_bump_sigma)->capture_default_str();
  app.add_option("--texture-weight", co.texture_weight)->capture_default_str();
  app.add_option("--colour-weight", co.colour_weight)->capture_default_str();
  app.add_option("--geometry-weight", co.geometry_weight)->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  cv::setNumThreads(0);  // single-threaded timings
  try {
    const cv::Size size(width, height);
    const std::vector<cv::Mat> left = Load(data + "/day_left", frames, size);
    const std::vector<cv::Mat> right = Load(data + "/day_right", frames, size);
    auto seg = CreateSegmenter(so);
    auto desc = CreateClassicalDescriber(co);
    const Side map = Process(left, *seg, *desc);
    const Side query = Process(right, *seg, *desc);

    // Nearest map segment of every query segment, per aggregation layer.
    const auto t0 = Clock::now();
    const double recall = Recall(map.descriptors, map.frame_of_row, query.descriptors,
                                 query.frame_of_row, tolerance);
    const double match_s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::vector<double> layer_recall = {recall};
    if (layers > 0) {
      std::vector<Matrix> hm = Aggregate(map.descriptors, SideEdges(map, inter_window, inter_threshold), layers);
      std::vector<Matrix> hq = Aggregate(query.descriptors, SideEdges(query, inter_window, inter_threshold), layers);
      for (int l = 1; l <= layers; ++l) {
        NormalizeRows(hm[l]);
        NormalizeRows(hq[l]);
        layer_recall.push_back(Recall(hm[l], map.frame_of_row, hq[l], query.frame_of_row, tolerance));
      }
    }
    auto stats = [](const std::vector<int>& v) {
      double mean = 0;
      for (int x : v) mean += x;
      mean /= std::max<std::size_t>(v.size(), 1);
      return std::tuple{mean, *std::min_element(v.begin(), v.end()),
                        *std::max_element(v.begin(), v.end())};
    };
    const auto [lm, lmin, lmax] = stats(map.segments_per_frame);
    const auto [qm, qmin, qmax] = stats(query.segments_per_frame);
    const double nframes = static_cast<double>(left.size() + right.size());
    const double seg_ms = 1000 * (map.segment_s + query.segment_s) / nframes;
    const double desc_ms = 1000 * (map.describe_s + query.describe_s) / nframes;
    std::vector<double> all_ms = map.frame_ms;
    all_ms.insert(all_ms.end(), query.frame_ms.begin(), query.frame_ms.end());
    std::sort(all_ms.begin(), all_ms.end());
    std::printf("describer %s dim %d\n", desc->Name().c_str(), desc->Dim());
    std::printf("per-frame segmentation+description: median %.2f ms, 90th pct %.2f ms, max %.2f ms\n",
                all_ms[all_ms.size() / 2], all_ms[all_ms.size() * 9 / 10], all_ms.back());
    std::printf("segments/frame: left mean %.1f [%d, %d], right mean %.1f [%d, %d]\n", lm, lmin,
                lmax, qm, qmin, qmax);
    std::printf("time/frame (1 thread): segmentation %.2f ms + description %.2f ms = %.2f ms; "
                "matching %.2f s\n",
                seg_ms, desc_ms, seg_ms + desc_ms, match_s);
    long identity_n = 0;
    const double identity =
        identity_step > 0 ? IdentityAccuracy(left, identity_step, *seg, *desc, &identity_n) : 0;
    std::printf("segment identity (frame vs warped copy): %.4f over %ld segments\n", identity,
                identity_n);
    std::string layers_text;
    for (std::size_t l = 1; l < layer_recall.size(); ++l)
      layers_text += " L" + std::to_string(l) + " " + std::to_string(layer_recall[l]).substr(0, 6);
    std::printf("RESULT %s recall@1 %.4f%s identity %.4f segs %.1f ms %.2f\n", label.c_str(),
                recall, layers_text.c_str(), identity, (lm + qm) / 2, seg_ms + desc_ms);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
