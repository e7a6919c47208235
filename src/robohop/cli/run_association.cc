// robohop eval association.
#include <memory>

#include <fmt/format.h>

#include "robohop/cli/commands.h"
#include "robohop/core/error.h"
#include "robohop/core/progress.h"

namespace robohop::cli {

Json RunEvalAssociation(const EvalAssociationCommand& c) {
  AssociationEvalOptions options = c.eval;
  for (const std::string& dir : c.compare_npy) {
    DescriberOptions d;
    d.method = DescriberMethod::kNpy;
    d.descriptors_dir = dir;
    options.extra_describers.push_back(d);
  }
  RequireValid(options, "invalid option");
  std::unique_ptr<ProgressBar> bar;  // made once the image count is known
  const AssociationEvalResult r = EvaluateAssociationDataset(
      c.dataset, options,
      [&](std::size_t done, std::size_t total) {
        if (!bar) bar = std::make_unique<ProgressBar>("processing", total, c.progress ? -1 : 0);
        bar->Update(done);
        return true;
      },
      c.threads);
  if (bar) bar->Finish();
  Json out;
  out["dataset"] = c.dataset;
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
  for (const auto& d : r.descriptors) {
    Json row = {{"descriptor", d.descriptor}, {"instance_accuracy", d.instance_accuracy},
                {"category_accuracy", d.category_accuracy}, {"segments", r.segments}};
    if (c.matches) {
      Json m = Json::array();
      for (const auto& a : d.matches)
        m.push_back({{"image", a.image}, {"segment", a.segment}, {"instance", a.instance}, {"iou", a.iou},
                     {"match_image", a.match_image}, {"match_segment", a.match_segment},
                     {"match_instance", a.match_instance}, {"similarity", a.similarity},
                     {"instance_correct", a.instance_correct}, {"category_correct", a.category_correct}});
      row["matches"] = m;
    }
    results.push_back(row);
  }
  out["results"] = results;
  out["descriptor"] = r.descriptors.front().descriptor;
  out["instance_accuracy"] = r.descriptors.front().instance_accuracy;
  out["category_accuracy"] = r.descriptors.front().category_accuracy;
  out["build_options"] = Json::parse(options.build.ToJson());
  out["inter_edges"] = {{"association", AssociationName(options.build.graph.association)},
                        {"total", r.edges.total},
                        {"judged", r.edges.judged},
                        {"correct", r.edges.correct},
                        {"precision", r.edges.precision},
                        {"correct_per_segment", r.edges.correct_per_segment}};
  return out;
}

std::string FormatEvalAssociation(const Json& r) {
  std::string out = fmt::format(
      "{} images: {} segments evaluated ({} instances, {} categories; of {} segments, {} under {:g}% of the "
      "image, {} without an instance at IoU >= {:g})\n",
      r["images"].get<std::size_t>(), r["segments"].get<std::size_t>(), r["instances"].get<std::size_t>(),
      r["categories"].get<std::size_t>(), r["segments_total"].get<std::size_t>(),
      r["segments_small"].get<std::size_t>(), 100 * r["min_area_fraction"].get<double>(),
      r["segments_unassigned"].get<std::size_t>(), r["min_iou"].get<double>());
  out += fmt::format("{:<24}  {:>17}  {:>17}\n", "descriptor", "instance top-1", "category top-1");
  for (const auto& row : r["results"])
    out += fmt::format("{:<24}  {:>16.2f}%  {:>16.2f}%\n", row["descriptor"].get<std::string>(),
                       100 * row["instance_accuracy"].get<double>(), 100 * row["category_accuracy"].get<double>());
  const Json& e = r["inter_edges"];
  out += fmt::format(
      "inter-image edges ({} association): {} edges, {} between evaluated segments, {:.2f}% of those join one "
      "instance ({:.3f} correct edges per evaluated segment)\n",
      e["association"].get<std::string>(), e["total"].get<std::size_t>(), e["judged"].get<std::size_t>(),
      100 * e["precision"].get<double>(), e["correct_per_segment"].get<double>());
  return out;
}

}  // namespace robohop::cli
