#include "robohop/cli/flags.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "robohop/core/error.h"
#include "robohop/navigation/navigator.h"

namespace robohop::cli {

// Every field of MapBuildOptions by its derived flag (--segmenter-min-area-fraction)
// and today's name (Spec::alias: --min-area), and the shortcuts that set
// several fields or one value of an enum: --device, --remove-stuff,
// --flag-stuff, --no-fallback, --resize. The declared ranges are checked as
// each flag is parsed; the cross-field rules (IsValid) when the command
// runs, NameFlags naming the flags of the fields they name.
std::vector<CLI::Option*> AddBuildFlags(CLI::App& app, MapBuildOptions& b) {
  const std::size_t first = app.get_options().size();
  AddDeviceFlag(
      app,
      [&b](Device v) {
        b.segmenter.device = v;
        b.describer.device = v;
        b.clip.device = v;
      },
      "Device the models run on: --segmenter-device, --describer-device and --clip-device", b.segmenter.device);
  app.add_flag_function("--remove-stuff", [&b](std::int64_t) { b.clip.stuff = "remove"; },
                        "--clip-stuff remove: drop segments whose CLIP vector best matches a stuff label (needs "
                        "--clip-model)");
  app.add_flag_function("--flag-stuff", [&b](std::int64_t) { b.clip.stuff = "flag"; },
                        "--clip-stuff flag: keep stuff segments but skip them in queries (needs --clip-model)");
  app.add_flag_function("--no-fallback", [&b](std::int64_t) { b.graph.fallback_edge = false; },
                        "--graph-fallback-edge false: do not keep the best pair when two consecutive frames get no "
                        "inter edge");
  app.add_flag_function("--resize", [&b](std::int64_t) { b.size_policy = SizePolicy::kResize; },
                        "--size-policy resize: resize images whose size differs from the first image's instead of "
                        "refusing them");
  AddDeclaredFlags(app, b,
                   {.aliases = {{"describer.method", "--describer"}},
                    .switches = {"graph.close_loop", "normalize_photometry"},
                    .name_fields = true});
  // Eq. 1's threshold when neither --graph-inter-threshold nor --threshold
  // is given: the describer's (DefaultInterThreshold).
  const CLI::Option* derived = app.get_option_no_throw(DerivedFlagName("", "graph.inter_threshold"));
  const CLI::Option* alias = app.get_option_no_throw("--threshold");
  app.parse_complete_callback([&b, derived, alias] {
    if (derived->count() == 0 && (alias == nullptr || alias->count() == 0))
      b.graph.inter_threshold = DefaultInterThreshold(b.describer.method);
  });
  const std::vector<CLI::Option*> all = app.get_options();
  return {all.begin() + static_cast<std::ptrdiff_t>(first), all.end()};
}

// The keypoint flags (KeypointOptions: --keypoints-method or --keypoints,
// --max-keypoints, ...) and --association (graph.association).
void AddKeypointFlags(CLI::App& app, MapBuildOptions& b) {
  AddDeclaredFlags(app, b.keypoints, {.prefix = "keypoints", .name_fields = true});
  AddDeclaredFlags(app, b.graph, {.prefix = "graph", .only = {"association"}, .name_fields = true});
}

void AddNavigationMapFlags(CLI::App& app, navigation::NavigationMapOptions& options) {
  AddDeclaredFlags(app, options);
}

void AddNavigatorFlags(CLI::App& app, navigation::NavigatorOptions& options, const std::vector<FlagAlias>& aliases) {
  AddDeclaredFlags(app, options, {.aliases = aliases});
  AddControllerFlag(app, options);
}

void AddControllerFlag(CLI::App& app, navigation::NavigatorOptions& options) {
  app.add_option_function<std::vector<std::string>>(
         "--controller",
         [&options](const std::vector<std::string>& settings) {
           for (const std::string& setting : settings) {
             const std::size_t eq = setting.find('=');
             if (eq == std::string::npos || eq == 0 || eq + 1 == setting.size())
               throw CLI::ValidationError("--controller", "expected NAME=VALUE, got '" + setting + "'");
             const std::string name = setting.substr(0, eq), text = setting.substr(eq + 1);
             std::string error;
             try {
               navigation::SetNavigatorOption(options, name, text);  // parses text as declared
             } catch (const Error& e) {
               throw CLI::ValidationError("--controller", e.what());
             }
             if (!options.IsValid(&error)) throw CLI::ValidationError("--controller", name + ": " + error);
           }
         },
         "Any controller option, NAME=VALUE (continuous.tau=6, discrete.done_frames=2, ...; repeatable); "
         "applied after the other flags")
      ->delimiter(',')
      ->type_name("NAME=VALUE");
}

std::vector<std::string> GivenOptions(const std::vector<CLI::Option*>& options) {
  std::vector<std::string> given;
  for (const CLI::Option* o : options) {
    if (o->count() == 0) continue;
    std::string typed = o->get_name();
    for (const std::string& v : o->results()) {
      if (o->get_type_size() != 0) typed += " " + v;
    }
    given.push_back(typed);
  }
  return given;
}

void AddThreadsFlag(CLI::App& app, int& threads) {
  // WorkerOptions as declared (mapping/map_builder.h), the value kept in `threads`.
  auto workers = std::make_shared<WorkerOptions>();
  workers->threads = threads;
  AddDeclaredFlags(app, *workers, {.on_set = [workers, &threads] { threads = workers->threads; }});
}

CLI::Option* AddDeviceFlag(CLI::App& app, std::function<void(Device)> set, const std::string& description,
                           Device default_device) {
  return app
      .add_option_function<std::string>(
          "--device",
          [set](const std::string& v) {
            Device device = Device::kCpu;
            try {
              device = fields::ParseEnum<Device>(v, "--device");
            } catch (const Error& e) {
              detail::ThrowFlagError("--device", "--device", e.what());
            }
            set(device);
          },
          description)
      ->type_name(fields::EnumChoices<Device>())
      ->default_str(fields::NameOf(default_device));
}

CLI::Option* AddDeviceFlag(CLI::App& app, Device& device, const std::string& description) {
  return AddDeviceFlag(app, [&device](Device v) { device = v; }, description, device);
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
  app.add_option("--from-text", e.from_text, "Start at the node best matching this text (CLIP)");
  app.add_option("--to-text", e.to_text, "End at the node best matching this text (CLIP)");
  app.add_option("--clip-model", e.clip_model,
                 "CLIP model folder for --from-text/--to-text (default: the map's)");
  AddDeviceFlag(app, e.device, "Device for the CLIP text encoder");
}

void AddModeFlag(CLI::App& app, PlanMode& mode) {
  AddEnumFlag(app, "--mode", mode, "Planning mode (planning/planner.h PlanMode)");
}

namespace {

// "" when `v` is a plain decimal integer: an optional sign, then digits
// without a leading zero (a lone "0" is fine).
std::string CheckDecimal(const std::string& v) {
  std::size_t i = (!v.empty() && (v[0] == '-' || v[0] == '+')) ? 1 : 0;
  if (i == v.size()) return "'" + v + "' is not a number";
  for (std::size_t k = i; k < v.size(); ++k)
    if (v[k] < '0' || v[k] > '9') return "'" + v + "' is not a decimal integer";
  if (v[i] == '0' && v.size() > i + 1) return "'" + v + "': no leading zeros (decimal integers only)";
  return "";
}

std::string CheckFinite(const std::string& v) {
  if (v.empty()) return "'' is not a number";
  for (char c : v)
    if (c == 'x' || c == 'X') return "'" + v + "' is not a decimal number";
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (end != v.c_str() + v.size()) return "'" + v + "' is not a number";
  if (!std::isfinite(d)) return "'" + v + "' is not a finite number";
  return "";
}

}  // namespace

void MakeNumbersStrict(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    const std::string type = o->get_type_name();
    const bool integer = type.find("INT") != std::string::npos;
    const bool real = type.find("FLOAT") != std::string::npos;
    if (!integer && !real) continue;
    const bool none = type.find("|none") != std::string::npos;  // an optional (AddDeclaredFlags)
    o->check(CLI::Validator(
        [integer, none](std::string& value) {
          if (none && value == "none") return std::string();
          return integer ? CheckDecimal(value) : CheckFinite(value);
        },
        "", "strict number"));
  }
  for (CLI::App* sub : app.get_subcommands({})) MakeNumbersStrict(*sub);
}

}  // namespace robohop::cli
