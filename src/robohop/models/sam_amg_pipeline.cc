// SAM automatic mask generation after the networks (sam_amg_pipeline.h).
#include "robohop/models/sam_amg_pipeline.h"

#include <cmath>
#include <fstream>

#include "robohop/core/error.h"

namespace robohop::models::sam {
namespace {

std::array<int, 4> Xywh(const BoxXyxy& b) { return {b.x0, b.y0, b.x1 - b.x0, b.y1 - b.y0}; }

}  // namespace

// The declared ranges (SamOptions::Describe), named as the map build
// options name them.
void CheckSamOptions(const SamOptions& o) {
  std::string error;
  if (!fields::CheckRanges(o, &error)) throw Error("segmenter.sam." + error);
}

std::vector<CropPlan> PlanCrops(int image_h, int image_w, const SamOptions& options,
                                int encoder_size) {
  CheckSamOptions(options);
  Require(image_h > 0 && image_w > 0, "SAM: empty image");
  const auto grids = BuildAllLayerPointGrids(options.points_per_side, options.crop_n_layers,
                                             options.crop_n_points_downscale_factor);
  const CropBoxes crops =
      GenerateCropBoxes(image_h, image_w, options.crop_n_layers, options.crop_overlap_ratio);
  std::vector<CropPlan> plans;
  for (std::size_t i = 0; i < crops.boxes.size(); ++i) {
    CropPlan p;
    p.crop_box = crops.boxes[i];
    p.layer = crops.layers[i];
    const int w = p.crop_box.x1 - p.crop_box.x0, h = p.crop_box.y1 - p.crop_box.y0;
    for (const Point2& g : grids[p.layer]) p.points.push_back({g.x * w, g.y * h});
    p.resized = PreprocessShape(h, w, encoder_size);
    plans.push_back(std::move(p));
  }
  return plans;
}

CropAccumulator::CropAccumulator(const SamOptions& options, const CropPlan& plan, int image_h,
                                 int image_w, int low_res, int encoder_size)
    : options_(options), plan_(plan), image_h_(image_h), image_w_(image_w), low_res_(low_res) {
  const int h = plan.crop_box.y1 - plan.crop_box.y0, w = plan.crop_box.x1 - plan.crop_box.x0;
  const std::vector<LinearTaps> up = LinearTable(low_res, encoder_size);
  ty_ = Compose(LinearTable(plan.resized[0], h), Truncate(up, plan.resized[0]));
  tx_ = Compose(LinearTable(plan.resized[1], w), Truncate(up, plan.resized[1]));
}

void CropAccumulator::AddBatch(const float* logits, const float* iou, int batch,
                               int masks_per_point, const Point2* points) {
  const float t = static_cast<float>(options_.mask_threshold);
  const float off = static_cast<float>(options_.stability_score_offset);
  const std::size_t plane = static_cast<std::size_t>(low_res_) * low_res_;
  const BoxXyxy& crop = plan_.crop_box;
  const BoxXyxy image_box{0, 0, image_w_, image_h_};
  for (int b = 0; b < batch; ++b) {
    for (int m = 0; m < masks_per_point; ++m) {
      ++decoded_;
      const int k = b * masks_per_point + m;
      const float predicted = iou[k];
      if (options_.pred_iou_thresh > 0 && !(predicted > options_.pred_iou_thresh)) continue;
      ThresholdedMap r = ResampleThreshold(logits + plane * k, low_res_, low_res_, ty_, tx_,
                                           t - off, t, t + off, &scratch_);
      if (r.count_mid == 0) continue;  // empty mask (SAM would keep it with box 0)
      const float stability =
          static_cast<float>(static_cast<double>(r.count_high) / static_cast<double>(r.count_low));
      if (options_.stability_score_thresh > 0 && !(stability >= options_.stability_score_thresh))
        continue;
      const BoxXyxy local = MaskBox(r.region);
      const BoxXyxy in_crop{r.x0 + local.x0, r.y0 + local.y0, r.x0 + local.x1, r.y0 + local.y1};
      if (IsBoxNearCropEdge(in_crop, crop, image_box)) continue;
      MaskCandidate c;
      const cv::Mat tight = r.region(cv::Rect(local.x0, local.y0, local.x1 - local.x0 + 1,
                                              local.y1 - local.y0 + 1));
      c.box = {crop.x0 + in_crop.x0, crop.y0 + in_crop.y0, crop.x0 + in_crop.x1,
               crop.y0 + in_crop.y1};
      c.rle = EncodeRegion(tight, c.box.x0, c.box.y0, image_h_, image_w_);
      c.area = r.count_mid;
      c.predicted_iou = predicted;
      c.stability_score = stability;
      c.point = {points[b].x + crop.x0, points[b].y + crop.y0};
      c.crop_box = crop;
      kept_.push_back(std::move(c));
    }
  }
}

std::vector<MaskCandidate> CropAccumulator::Finish() {
  std::vector<BoxXyxy> boxes;
  std::vector<float> scores;
  const BoxXyxy& crop = plan_.crop_box;
  for (const MaskCandidate& c : kept_) {
    boxes.push_back({c.box.x0 - crop.x0, c.box.y0 - crop.y0, c.box.x1 - crop.x0,
                     c.box.y1 - crop.y0});
    scores.push_back(c.predicted_iou);
  }
  std::vector<MaskCandidate> out;
  for (int i : Nms(boxes, scores, options_.box_nms_thresh)) out.push_back(std::move(kept_[i]));
  kept_.clear();
  return out;
}

namespace {

std::vector<MaskCandidate> Select(std::vector<MaskCandidate>& all, const std::vector<int>& keep) {
  std::vector<MaskCandidate> out;
  out.reserve(keep.size());
  for (int i : keep) out.push_back(std::move(all[i]));
  return out;
}

void PostprocessSmallRegions(std::vector<MaskCandidate>& cands, const SamOptions& o, int h,
                             int w) {
  if (cands.empty()) return;
  std::vector<cv::Mat> masks;
  std::vector<BoxXyxy> boxes;
  std::vector<float> scores;
  for (const MaskCandidate& c : cands) {
    cv::Mat full = DecodeMask(c.rle);
    const bool holes = RemoveSmallRegions(full, o.min_mask_region_area, RegionMode::kHoles);
    const bool islands = RemoveSmallRegions(full, o.min_mask_region_area, RegionMode::kIslands);
    scores.push_back((holes || islands) ? 0.f : 1.f);
    boxes.push_back(MaskBox(full));
    masks.push_back(std::move(full));
  }
  const std::vector<int> keep =
      Nms(boxes, scores, std::max(o.box_nms_thresh, o.crop_nms_thresh));
  for (int i : keep) {
    if (scores[i] != 0.f) continue;
    MaskCandidate& c = cands[i];
    const BoxXyxy& b = boxes[i];
    c.box = b;
    c.rle = EncodeMask(masks[i]);
    c.area = MaskArea(c.rle);
  }
  cands = Select(cands, keep);
}

}  // namespace

std::vector<SamMaskRecord> MergeCrops(std::vector<MaskCandidate> cands, int n_crops,
                                      const SamOptions& options, int image_h, int image_w) {
  for (const MaskCandidate& c : cands)
    Require(c.rle.height == image_h && c.rle.width == image_w,
            "SAM MergeCrops: candidate mask size differs from the image");
  if (n_crops > 1) {
    std::vector<BoxXyxy> boxes;
    std::vector<float> scores;
    for (const MaskCandidate& c : cands) {
      boxes.push_back(c.box);
      const BoxXyxy& cb = c.crop_box;
      scores.push_back(1.f / static_cast<float>((cb.x1 - cb.x0) * (cb.y1 - cb.y0)));
    }
    cands = Select(cands, Nms(boxes, scores, options.crop_nms_thresh));
  }
  if (options.min_mask_region_area > 0) PostprocessSmallRegions(cands, options, image_h, image_w);
  std::vector<SamMaskRecord> records;
  records.reserve(cands.size());
  for (const MaskCandidate& c : cands) {
    SamMaskRecord r;
    r.segmentation = c.rle;
    r.area = c.area;
    r.bbox = Xywh(c.box);
    r.predicted_iou = c.predicted_iou;
    r.point_coords = c.point;
    r.stability_score = c.stability_score;
    r.crop_box = Xywh(c.crop_box);
    records.push_back(std::move(r));
  }
  return records;
}

std::vector<Segment> RecordsToSegments(const std::vector<SamMaskRecord>& records) {
  std::vector<Segment> out;
  out.reserve(records.size());
  for (const SamMaskRecord& r : records) {
    Segment s = MakeSegment(r.segmentation);
    s.predicted_iou = r.predicted_iou;
    s.stability_score = r.stability_score;
    out.push_back(std::move(s));
  }
  return out;
}

nlohmann::json RecordsToJson(const std::vector<SamMaskRecord>& records) {
  nlohmann::json out = nlohmann::json::array();
  for (const SamMaskRecord& r : records) {
    out.push_back({
        {"segmentation",
         {{"size", {r.segmentation.height, r.segmentation.width}},
          {"counts", CompressCounts(r.segmentation.counts)}}},
        {"area", r.area},
        {"bbox", r.bbox},
        {"predicted_iou", r.predicted_iou},
        {"point_coords", nlohmann::json::array({{r.point_coords.x, r.point_coords.y}})},
        {"stability_score", r.stability_score},
        {"crop_box", r.crop_box},
    });
  }
  return out;
}

void WriteRecordsJson(const std::vector<SamMaskRecord>& records, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  Require(static_cast<bool>(out), "cannot write SAM masks file '" + path + "'");
  out << RecordsToJson(records).dump() << "\n";
  Require(static_cast<bool>(out), "failed writing SAM masks file '" + path + "'");
}

}  // namespace robohop::models::sam
