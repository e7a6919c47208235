// Navigation subcommands: sim, navigate, eval navigation|yaw.
#include "robohop/cli/navigation_commands.h"
#include "robohop/cli/sim_commands.h"
#include "robohop/cli/subcommand.h"

namespace robohop::cli {

namespace {

void AddWorldFlags(CLI::App& app, sim::WorldOptions& w) {
  app.add_option("--seed", w.seed, "World seed (same seed, same world, same images)")->capture_default_str();
  app.add_option("--rooms", w.rooms, "Rooms")->check(CLI::Range(1, 16))->capture_default_str();
  app.add_option("--min-objects", w.min_objects, "Fewest objects")->check(CLI::Range(1, 200))->capture_default_str();
  app.add_option("--max-objects", w.max_objects, "Most objects")->check(CLI::Range(1, 200))->capture_default_str();
}

void AddTeachFlags(CLI::App& app, sim::TeachOptions& t) {
  app.add_option("--waypoints", t.waypoints, "Far-apart points visited in order")
      ->check(CLI::Range(2, 64))->capture_default_str();
  app.add_option("--step", t.step_m, "Distance between teach images (m)")
      ->check(CLI::Range(0.01, 5.0))->capture_default_str();
}

Subcommand SimSubcommand() {
  return {"sim", "Navigation simulator: render a teach run of a generated indoor world, or draw it from above",
          [](CLI::App& app, bool& json) -> std::function<int()> {
            auto teach = std::make_shared<SimTeachCommand>();
            auto top = std::make_shared<SimTopDownCommand>();
            app.require_subcommand(1);
            auto* t = app.add_subcommand("teach", "Drive a teach run and write images, instance masks, "
                                                  "categories.json and poses.json");
            AddWorldFlags(*t, teach->world);
            AddTeachFlags(*t, teach->teach);
            t->add_option("--width", teach->camera.width, "Image width")->check(CLI::Range(16, 4096))->capture_default_str();
            t->add_option("--height", teach->camera.height, "Image height")->check(CLI::Range(16, 4096))->capture_default_str();
            t->add_option("--hfov", teach->camera.hfov_deg, "Horizontal field of view (deg)")
                ->check(CLI::Range(1.0, 169.0))->capture_default_str();
            t->add_option("-o,--output", teach->output, "Data set folder to write")->required();
            t->add_flag("--overwrite", teach->overwrite, "Replace the teach run in a non-empty folder");
            auto* d = app.add_subcommand("topdown", "Draw a generated world from above to PNG");
            AddWorldFlags(*d, top->world);
            AddTeachFlags(*d, top->teach);
            d->add_flag("--teach", top->teach_path, "Also draw the teach run's path");
            d->add_option("--pixels-per-m", top->pixels_per_m, "Scale")->check(CLI::Range(1.0, 400.0))->capture_default_str();
            d->add_option("-o,--output", top->output, "PNG to write")->required();
            return [t, teach, top, &json] {
              if (t->parsed()) {
                teach->progress = !json;
                return Emit(RunSimTeach(*teach), json, FormatSimTeach);
              }
              return Emit(RunSimTopDown(*top), json, FormatSimTopDown);
            };
          }};
}

}  // namespace

std::vector<Subcommand> NavigationSubcommands() { return {SimSubcommand(), NavigateSubcommand()}; }

std::vector<NestedAction> AddNavigationEvals(CLI::App& eval, bool& json) {
  return AddEvalNavigationKinds(eval, json);
}

}  // namespace robohop::cli
