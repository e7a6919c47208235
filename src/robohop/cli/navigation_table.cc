// Navigation subcommands: sim, navigate, eval navigation|yaw.
#include "robohop/cli/declared_flags.h"
#include "robohop/cli/flags.h"
#include "robohop/cli/navigation_commands.h"
#include "robohop/cli/sim_commands.h"
#include "robohop/cli/subcommand.h"

namespace robohop::cli {

namespace {

// The simulator's flags, derived from the declarations (simulation/
// indoor_world.h): --seed, --rooms, --min-objects, --max-objects,
// --cell-size; --waypoints, --step-m (today's --step), --robot-radius; the
// ranges are the declared ones (a value out of range is a usage error
// naming the flag).
void AddWorldFlags(CLI::App& app, simulation::WorldOptions& w) { AddDeclaredFlags(app, w); }

void AddTeachFlags(CLI::App& app, simulation::TeachOptions& t) { AddDeclaredFlags(app, t); }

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
            // --width, --height, --hfov-deg (today's --hfov), --height-m (--camera-height-m).
            AddDeclaredFlags(*t, teach->camera);
            t->add_option("-o,--output", teach->output, "Data set folder to write")->required();
            t->add_flag("--overwrite", teach->overwrite, "Replace the teach run in a non-empty folder");
            auto* d = app.add_subcommand("topdown", "Draw a generated world from above to PNG");
            AddWorldFlags(*d, top->world);
            AddTeachFlags(*d, top->teach);
            d->add_flag("--teach", top->teach_path, "Also draw the teach run's path");
            AddDeclaredFlags(*d, *top);  // --pixels-per-m (SimTopDownCommand::Describe)
            d->add_option("-o,--output", top->output, "PNG to write")->required();
            auto relight = std::make_shared<SimRelightCommand>();
            auto* r = app.add_subcommand("relight", "Apply a seeded synthetic illumination change (exposure, "
                                                    "gamma, colour cast, noise, blur) to images");
            simulation::IlluminationChange& ch = relight->change;
            r->add_option("inputs", relight->inputs, "Image files or folders")->required();
            r->add_option("-o,--output", relight->output, "Folder to write <stem>.png into")->required();
            r->add_flag("--overwrite", relight->overwrite, "Replace images already in the folder");
            SetsField(r->add_option("--exposure", ch.exposure, "Linear exposure factor (< 1 darkens)")
                          ->capture_default_str(), "exposure");
            SetsField(r->add_option("--gamma", ch.gamma, "Gamma applied after exposure")->capture_default_str(),
                      "gamma");
            SetsField(r->add_option_function<std::vector<double>>(
                          "--cast",
                          [&ch](const std::vector<double>& g) {
                            if (g.size() != 3) throw CLI::ValidationError("--cast", "needs three gains B,G,R");
                            ch.gain_b = g[0], ch.gain_g = g[1], ch.gain_r = g[2];
                          },
                          "Colour cast: linear gains B,G,R (e.g. 1.0,0.9,0.6 for warm light)")
                          ->delimiter(','),
                      "gain_b, gain_g and gain_r");
            SetsField(r->add_option("--noise", ch.noise_sigma, "Gaussian noise, std in 8-bit levels")
                          ->capture_default_str(), "noise_sigma");
            SetsField(r->add_option("--blur", ch.blur_sigma_px, "Gaussian blur sigma (pixels)")->capture_default_str(),
                      "blur_sigma_px");
            r->add_option("--seed", ch.seed, "Noise seed")->capture_default_str();
            return [t, teach, top, r, relight, &json] {
              if (t->parsed()) {
                teach->progress = !json;
                return Emit(RunSimTeach(*teach), json, FormatSimTeach);
              }
              if (r->parsed()) {
                relight->progress = !json;
                return Emit(RunSimRelight(*relight), json, FormatSimRelight);
              }
              return Emit(RunSimTopDown(*top), json, FormatSimTopDown);
            };
          }};
}

}  // namespace

Subcommand OptionsSubcommand() {
  return {"options", "Every navigation map and controller option: name, default, type, range, unit, doc",
          [](CLI::App&, bool& json) -> std::function<int()> {
            return [&json] { return Emit(RunOptions(), json, FormatOptions); };
          }};
}

std::vector<Subcommand> NavigationSubcommands() { return {SimSubcommand(), NavigateSubcommand(), OptionsSubcommand()}; }

std::vector<NestedAction> AddNavigationEvals(CLI::App& eval, bool& json) {
  return AddEvalNavigationKinds(eval, json);
}

}  // namespace robohop::cli
