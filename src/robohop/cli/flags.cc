#include "robohop/cli/flags.h"

namespace robohop::cli {

void AddBuildFlags(CLI::App& app, MapBuildOptions& b) {
  app.add_option("--segmenter", b.segmenter.method, "Segmenter: felzenszwalb (built in) or coco-rle")
      ->check(CLI::IsMember({"felzenszwalb", "coco-rle"}))->capture_default_str();
  app.add_option("--masks", b.segmenter.masks_dir,
                 "coco-rle: folder of <image stem>.json SAM mask files");
  app.add_option("--min-area", b.segmenter.min_area_fraction,
                 "Drop segments under this fraction of the image")
      ->check(CLI::Range(0.0, 0.999))->capture_default_str();
  app.add_option("--felzenszwalb-k", b.segmenter.felzenszwalb_k, "Felzenszwalb scale k")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--descriptor", b.describer.method, "Descriptor: classical (built in) or npy")
      ->check(CLI::IsMember({"classical", "npy"}))->capture_default_str();
  app.add_option("--descriptors", b.describer.descriptors_dir,
                 "npy: folder of <image stem>.npy per-segment descriptors");
  app.add_option_function<std::string>(
         "--intra", [&b](const std::string& v) { b.graph.intra_mode = ParseIntraMode(v); },
         "Intra-image edges: delaunay or complete")
      ->check(CLI::IsMember({"delaunay", "complete", "intra-dt", "intra-all"}))
      ->default_str("delaunay");
  app.add_option("--window", b.graph.inter_window, "Inter-image edges join frames t and t+1..t+window")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--threshold", b.graph.inter_threshold, "Eq. 1 similarity threshold theta")
      ->check(CLI::Range(-1.0, 1.0))->capture_default_str();
  app.add_flag("!--no-fallback", b.graph.fallback_edge,
               "Do not keep the best pair when two consecutive frames get no inter edge");
  app.add_flag("--close-loop", b.graph.close_loop,
               "Associate the last frames with the first (panoramas split into frames)");
  app.add_option("--width", b.processing_width, "Processing width in pixels (0: native size)")
      ->check(CLI::Range(0, 8192))->capture_default_str();
  app.add_flag_function(
      "--resize", [&b](std::int64_t) { b.size_policy = SizePolicy::kResize; },
      "Resize images whose size differs from the first image's instead of refusing them");
}

void AddThreadsFlag(CLI::App& app, int& threads) {
  app.add_option("--threads", threads, "Worker threads for image processing (0: all cores)")
      ->check(CLI::Range(0, 256))->capture_default_str();
}

void AddEndpointFlags(CLI::App& app, PlanEndpoints& e) {
  app.add_option_function<std::uint32_t>("--from", [&e](std::uint32_t v) { e.from_node = v; },
                                         "Start node id");
  app.add_option_function<std::uint32_t>("--to", [&e](std::uint32_t v) { e.to_node = v; },
                                         "Goal node id");
  app.add_option_function<std::uint32_t>("--from-frame", [&e](std::uint32_t v) { e.from_frame = v; },
                                         "Start from the cheapest node of this frame");
  app.add_option_function<std::uint32_t>("--to-frame", [&e](std::uint32_t v) { e.to_frame = v; },
                                         "End at the cheapest node of this frame");
}

void AddModeFlag(CLI::App& app, PlanMode& mode) {
  app.add_option_function<std::string>(
         "--mode", [&mode](const std::string& v) { mode = ParsePlanMode(v); },
         "Planning mode: intra-dt, intra-all or da-all")
      ->check(CLI::IsMember({"intra-dt", "intra-all", "da-all"}))
      ->default_str("intra-dt");
}

}  // namespace robohop::cli
