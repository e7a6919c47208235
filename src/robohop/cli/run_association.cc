// robohop eval association.
#include <memory>

#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/core/progress.h"

namespace robohop::cli {

EvalAssociationReport RunEvalAssociation(const EvalAssociationCommand& c) {
  EvalAssociationReport out;
  out.dataset = c.dataset;
  out.matches = c.matches;
  AssociationEvalOptions& options = out.options;
  options = c.eval;
  for (const std::string& dir : c.compare_npy) {
    DescriberOptions d;
    d.method = DescriberMethod::kNpy;
    d.descriptors_dir = dir;
    options.extra_describers.push_back(d);
  }
  RequireValid(options, "invalid option");
  std::unique_ptr<ProgressBar> bar;  // made once the image count is known
  out.result = EvaluateAssociationDataset(
      c.dataset, options,
      [&](std::size_t done, std::size_t total) {
        if (!bar) bar = std::make_unique<ProgressBar>("processing", total, c.progress ? -1 : 0);
        bar->Update(done);
        return true;
      },
      c.threads);
  if (bar) bar->Finish();
  return out;
}

Json ResultJson(const EvalAssociationReport& report) {
  const AssociationEvalResult& r = report.result;
  const AssociationEvalOptions& options = report.options;
  Json out;
  out["dataset"] = report.dataset;
  out["images"] = r.images;
  out["segments"] = r.segments;
  out["segments_total"] = r.segments_total;
  out["segments_small"] = r.segments_small;
  out["segments_unassigned"] = r.segments_unassigned;
  out["segments_matchable"] = r.segments_matchable;
  out["instances"] = r.instances;
  out["categories"] = r.categories;
  out["min_iou"] = options.min_iou;
  out["min_area_fraction"] = options.min_area_fraction;
  Json results = Json::array();
  for (const AssociationDescriptorResult& d : r.descriptors) {
    Json row = {{"descriptor", d.descriptor}, {"instance_accuracy", d.instance_accuracy},
                {"category_accuracy", d.category_accuracy}, {"segments", r.segments}};
    if (report.matches) {
      Json m = Json::array();
      for (const AssociationMatch& a : d.matches)
        m.push_back({{"image", a.image}, {"segment", a.segment}, {"instance", a.instance}, {"iou", a.iou},
                     {"match_image", a.match_image}, {"match_segment", a.match_segment},
                     {"match_instance", a.match_instance}, {"similarity", a.similarity},
                     {"instance_correct", a.instance_correct}, {"category_correct", a.category_correct}});
      row["matches"] = m;
    }
    results.push_back(row);
  }
  out["results"] = results;
  if (!r.descriptors.empty()) {  // the build's describer (always evaluated)
    const AssociationDescriptorResult& first = r.descriptors.front();
    out["descriptor"] = first.descriptor;
    out["instance_accuracy"] = first.instance_accuracy;
    out["category_accuracy"] = first.category_accuracy;
  }
  out["build_options"] = Json::parse(options.build.ToJson());
  out["inter_edges"] = {{"association", AssociationName(options.build.graph.association)},
                        {"total", r.edges.total},
                        {"judged", r.edges.judged},
                        {"correct", r.edges.correct},
                        {"precision", r.edges.precision},
                        {"correct_per_segment", r.edges.correct_per_segment}};
  return out;
}

std::string FormatEvalAssociation(const EvalAssociationReport& report) {
  const AssociationEvalResult& r = report.result;
  const AssociationEvalOptions& o = report.options;
  std::string out = fmt::format(
      "{} images: {} segments evaluated ({} instances, {} categories; of {} segments, {} under {:g}% of the "
      "image, {} without an instance at IoU >= {:g})\n",
      r.images, r.segments, r.instances, r.categories, r.segments_total, r.segments_small,
      100 * o.min_area_fraction, r.segments_unassigned, o.min_iou);
  out += fmt::format("{:<24}  {:>17}  {:>17}\n", "descriptor", "instance top-1", "category top-1");
  for (const AssociationDescriptorResult& d : r.descriptors)
    out += fmt::format("{:<24}  {:>16.2f}%  {:>16.2f}%\n", d.descriptor, 100 * d.instance_accuracy,
                       100 * d.category_accuracy);
  const AssociationEvalResult::Edges& e = r.edges;
  out += fmt::format(
      "inter-image edges ({} association): {} edges, {} between evaluated segments, {:.2f}% of those join one "
      "instance ({:.3f} correct edges per evaluated segment)\n",
      AssociationName(o.build.graph.association), e.total, e.judged, 100 * e.precision, e.correct_per_segment);
  return out;
}

}  // namespace robohop::cli
