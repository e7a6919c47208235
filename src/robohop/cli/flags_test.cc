#include "robohop/cli/flags.h"

#include <algorithm>
#include <fstream>
#include <optional>
#include <type_traits>

#include <gtest/gtest.h>

#include "robohop/cli/cli_test_util.h"

namespace robohop::cli {
namespace {

TEST(NameFlags, NamesTheFlagOfAFieldInTheParsedSubcommandOnly) {
  CLI::App app;
  CLI::App* run = app.add_subcommand("run");
  CLI::App* other = app.add_subcommand("other");
  int layers = 0, max_layers = 0, other_layers = 0;
  SetsField(run->add_option("--layers", layers), "layers");
  SetsField(run->add_option("--max-layers", max_layers), "max_layers");
  SetsField(other->add_option("--depth", other_layers), "layers");
  const char* argv[] = {"robohop", "run", "--layers", "9"};
  app.parse(4, const_cast<char**>(argv));
  bool named = false;
  EXPECT_EQ(NameFlags(app, "navigator: layers must be in [0, 8]", &named),
            "navigator: --layers must be in [0, 8]");
  EXPECT_TRUE(named);
  // Whole tokens only; a bound name inside another is left alone.
  EXPECT_EQ(NameFlags(app, "max_layers and layers must be set", &named), "--max-layers and --layers must be set");
  EXPECT_EQ(NameFlags(app, "sublayers or layers_2", &named), "sublayers or layers_2");
  EXPECT_FALSE(named);
  EXPECT_EQ(NameFlags(app, "map file 'x.db' is corrupt", &named), "map file 'x.db' is corrupt");
  EXPECT_FALSE(named);
}

// Only where a message names the field as a rule's subject, as the
// declaration layer writes it ("<field> must be ..."); never a word of a
// path or file name, nor a field's name used as a word in a message about a
// file (that stays bad input, exit 1: main.cc).
TEST(NameFlags, LeavesFileNamesAndWordsAlone) {
  CLI::App app;
  CLI::App* eval = app.add_subcommand("eval");
  std::string shard, combine;
  int episodes = 0;
  SetsField(eval->add_option("--shard", shard), "shard");
  SetsField(eval->add_option("--episodes", episodes), "episodes");
  eval->add_option("--combine", combine);
  const char* argv[] = {"robohop", "eval", "--combine", "x"};
  app.parse(4, const_cast<char**>(argv));
  bool named = true;
  for (const std::string message :
       {"--combine: 1 of 3 shards missing: navigation-shard-00001-of-00003.json",
        "out/navigation-shard-00001-of-00003.json: not a navigation shard file",
        "--combine: out/shard: cannot list",
        "navigation-shard-00001-of-00003.json: shard must be K/N, got 'x'",
        "--combine: 'runs/my shard': shard is not K/N",
        "--combine: shard 1 of 3 given twice: a.json and b.json",
        "--combine: a.json has a grid of 8 episodes, b.json of 6",
        "'shard' must be set"}) {
    EXPECT_EQ(NameFlags(app, message, &named), message);
    EXPECT_FALSE(named) << message;
  }
  // A real option's rule still names the flag.
  EXPECT_EQ(NameFlags(app, "invalid navigation evaluation options: shard must be K/N, got 'x'", &named),
            "invalid navigation evaluation options: --shard must be K/N, got 'x'");
  EXPECT_TRUE(named);
  EXPECT_EQ(NameFlags(app, "invalid options: shard 0/3 needs output_dir (where it goes)", &named),
            "invalid options: --shard 0/3 needs output_dir (where it goes)");
  EXPECT_EQ(NameFlags(app, "invalid options: shard 5/3: K must be in [0, 3)", &named),
            "invalid options: --shard 5/3: K must be in [0, 3)");
  EXPECT_EQ(NameFlags(app, "invalid option: mode 'x' needs shard, or more episodes than shard", &named),
            "invalid option: mode 'x' needs --shard, or more episodes than --shard");
  EXPECT_EQ(NameFlags(app, "shard and episodes must be set", &named), "--shard and --episodes must be set");
  EXPECT_EQ(NameFlags(app, "episodes: needs a grid (shard / episodes: 0)", &named),
            "--episodes: needs a grid (--shard / --episodes: 0)");
}

// Through the binary: a bad file whose name holds a field's name is bad
// input (1), named as given; an option's rule broken is usage (2), naming
// the flag as typed.
TEST(NameFlags, AFileNamedAfterAFieldStaysBadInputAnOptionsRuleIsUsage) {
  const robohop::testing::TempDir tmp;
  const std::string file = tmp.File("navigation-shard-00001-of-00003.json");
  std::ofstream(file) << "x";
  const CliRun bad_file = RunRobohop("eval navigation --combine " + file, tmp);
  EXPECT_EQ(bad_file.code, 1) << bad_file.err;
  EXPECT_NE(bad_file.err.find(file + ": not a navigation shard file"), std::string::npos) << bad_file.err;
  const CliRun bad_shard = RunRobohop("eval navigation --shard 5/3 --output-dir " + tmp.File("out"), tmp);
  EXPECT_EQ(bad_shard.code, 2) << bad_shard.err;
  EXPECT_NE(bad_shard.err.find("--shard 5/3: K must be in [0, 3)"), std::string::npos) << bad_shard.err;
  const CliRun out_of_range = RunRobohop("eval navigation --episodes 0", tmp);
  EXPECT_EQ(out_of_range.code, 2) << out_of_range.err;
  EXPECT_NE(out_of_range.err.find("--episodes: must be in [1, 10000], got 0"), std::string::npos)
      << out_of_range.err;
}

TEST(NameFlags, QualifiedFieldNames) {
  CLI::App app;
  std::string masks;
  SetsField(app.add_option("--masks", masks), "SegmenterOptions.masks_dir");
  app.parse(std::vector<std::string>{});
  bool named = false;
  EXPECT_EQ(NameFlags(app, "invalid option: SegmenterOptions.masks_dir must be set for method \"coco-rle\"",
                      &named),
            "invalid option: --masks must be set for method \"coco-rle\"");
  EXPECT_TRUE(named);
  EXPECT_EQ(NameFlags(app, "SegmenterOptions.masks_directory", &named), "SegmenterOptions.masks_directory");
  EXPECT_FALSE(named);
}

// A struct declared as the library's options are (core/fields.h).
struct DemoInner {
  int hops = 1;
  template <class V>
  void Describe(V& v) {
    v(hops, {.name = "frame_hops", .range = fields::In(-1, 10), .unit = "hops", .doc = "how near"});
  }
};
struct DemoOptions {
  double min_area_fraction = 0.1;
  bool close_loop = false;
  bool lock = true;
  std::string device = "cpu";
  std::vector<std::string> labels = {"floor"};
  std::optional<double> start;
  DemoInner inner;
  template <class V>
  void Describe(V& v) {
    v(min_area_fraction, {.name = "min_area_fraction", .range = {0, 1, false, true}, .unit = "of the image",
                          .doc = "drop smaller segments", .alias = "min_area"});
    v(close_loop, {.name = "close_loop", .doc = "join the ends"});
    v(lock, {.name = "lock", .doc = "lock on"});
    v(device, {.name = "device", .doc = "where", .choices = "cpu|cuda"});
    v(labels, {.name = "labels", .doc = "words"});
    v(start, {.name = "start", .range = fields::In(-1, 1), .doc = "first"});
    v.Group("inner", inner);
  }
};

// Parses `args` (in order) into a fresh app that AddDeclaredFlags fills;
// the CLI11 message of a refusal, "" when parsed.
std::string ParseDemo(DemoOptions& o, std::vector<std::string> args, const DeclaredFlags& how = {},
                      std::string* help = nullptr) {
  CLI::App app;
  int taken = 0;
  app.add_option("--taken", taken);
  AddDeclaredFlags(app, o, how);
  if (help) *help = app.help();
  std::reverse(args.begin(), args.end());  // CLI11 parses a vector from its back
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(DeclaredFlags, OneFlagPerFieldByItsDeclaredName) {
  EXPECT_EQ(DerivedFlagName("", "segmenter.min_area_fraction"), "--segmenter-min-area-fraction");
  EXPECT_EQ(DerivedFlagName("keypoints", "max_keypoints"), "--keypoints-max-keypoints");
  DemoOptions o;
  EXPECT_EQ(ParseDemo(o, {"--min-area-fraction", "0.25", "--close-loop", "true", "--lock", "false", "--device",
                          "cuda", "--labels", "a,b", "--start", "0.5", "--inner-frame-hops", "-1"}),
            "");
  EXPECT_EQ(o.min_area_fraction, 0.25);
  EXPECT_TRUE(o.close_loop);
  EXPECT_FALSE(o.lock);
  EXPECT_EQ(o.device, "cuda");
  EXPECT_EQ(o.labels, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(o.start, 0.5);
  EXPECT_EQ(o.inner.hops, -1);
  EXPECT_EQ(ParseDemo(o, {"--start", "none", "--labels", "x", "y"}), "");
  EXPECT_FALSE(o.start.has_value());
  EXPECT_EQ(o.labels, (std::vector<std::string>{"x", "y"}));
  DemoOptions p;  // the alias (Spec::alias) sets the same field
  EXPECT_EQ(ParseDemo(p, {"--min-area", "0.5"}), "");
  EXPECT_EQ(p.min_area_fraction, 0.5);
}

TEST(DeclaredFlags, AValueOutOfItsRangeIsRefusedNamingTheFlagAsTyped) {
  DemoOptions o;
  EXPECT_EQ(ParseDemo(o, {"--min-area", "2"}), "--min-area: must be in [0, 1), got 2");
  EXPECT_EQ(ParseDemo(o, {"--min-area-fraction", "1"}), "--min-area-fraction: must be in [0, 1), got 1");
  EXPECT_EQ(ParseDemo(o, {"--inner-frame-hops", "11"}), "--inner-frame-hops: must be in [-1, 10], got 11");
  EXPECT_EQ(ParseDemo(o, {"--device", "gpu"}), "--device: must be cpu or cuda, got 'gpu'");
  EXPECT_EQ(ParseDemo(o, {"--lock", "maybe"}), "--lock: expected true or false, got 'maybe'");
  EXPECT_EQ(ParseDemo(o, {"--start", "x"}), "--start: expected a number, got 'x'");
  EXPECT_EQ(o.min_area_fraction, 0.1);  // nothing changed
  EXPECT_EQ(o.device, "cpu");
}

TEST(DeclaredFlags, SwitchesAliasesSkipsAndHelp) {
  DemoOptions o;
  const DeclaredFlags how{.aliases = {{"inner.frame_hops", "--hops"}, {"lock", "--taken"}},
                          .switches = {"close_loop"},
                          .skip = {"device"}};
  std::string help;
  EXPECT_EQ(ParseDemo(o, {"--close-loop", "--hops", "4"}, how, &help), "");  // a bare switch, a command's alias
  EXPECT_TRUE(o.close_loop);
  EXPECT_EQ(o.inner.hops, 4);
  EXPECT_NE(ParseDemo(o, {"--device", "cuda"}, how), "");  // skipped: set by a hand-written flag
  EXPECT_EQ(o.device, "cpu");
  EXPECT_NE(ParseDemo(o, {"--taken", "false"}, how), "");  // taken: the app's own --taken (an int) stays
  EXPECT_TRUE(o.lock);
  // --help: type, default, range and unit, doc; an alias says whose.
  EXPECT_NE(help.find("--min-area-fraction FLOAT=0.1"), std::string::npos) << help;
  EXPECT_NE(help.find("drop smaller segments ([0, 1) of the image)"), std::string::npos) << help;
  EXPECT_NE(help.find("--start FLOAT|none=none"), std::string::npos) << help;
  EXPECT_NE(help.find("Alias of --inner-frame-hops"), std::string::npos) << help;
  EXPECT_NE(help.find("--lock BOOL=true"), std::string::npos) << help;
}

// `robohop map`'s flags (AddBuildFlags) parsing `args`: the CLI11 message
// of a refusal, "" when parsed.
std::string ParseBuild(MapBuildOptions& b, std::vector<std::string> args, std::string* help = nullptr) {
  CLI::App app;
  AddBuildFlags(app, b);
  if (help) *help = app.help();
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

// A field of `b` as text (enums by name).
std::string FieldText(const MapBuildOptions& b, const std::string& field) {
  for (const fields::Info& info : fields::Infos(b))
    if (info.name == field) return info.default_value;
  return "no field " + field;
}

// Issue 25: methods, devices and modes are enums whose names are declared
// once. Every enum field of MapBuildOptions takes each declared name by its
// derived flag, refuses a name only maps record (caller-masks) as a choice,
// and refuses any other name listing the choices.
TEST(BuildFlags, EveryDeclaredNameOfEveryEnumFieldParsesAndOthersAreRefusedWithTheChoices) {
  MapBuildOptions defaults;
  const MapBuildOptions fresh;
  int enums = 0;
  fields::ForEachField(defaults, [&](const std::string& field, auto& member, const fields::Spec&) {
    using T = std::remove_cvref_t<decltype(member)>;
    if constexpr (std::is_enum_v<T>) {
      ++enums;
      const std::string flag = DerivedFlagName("", field);
      const std::string choices = fields::ChoicesText(fields::EnumChoices<T>().c_str());
      for (const auto& n : EnumNames(T{})) {
        MapBuildOptions b;
        const std::string message = ParseBuild(b, {flag, n.name});
        if (n.choice) {
          EXPECT_EQ(message, "") << flag << " " << n.name;
          EXPECT_EQ(FieldText(b, field), fields::NameOf(n.value)) << flag;  // an alias: its value's name
        } else {
          EXPECT_EQ(message, flag + ": must be " + choices + ", got '" + n.name + "'");
        }
      }
      MapBuildOptions b;
      EXPECT_EQ(ParseBuild(b, {flag, "nope"}), flag + ": " + choices + ", got 'nope'");
      EXPECT_EQ(FieldText(b, field), FieldText(fresh, field));  // a refused name changes nothing
    }
  });
  // Three devices, the segmenter's, describer's and keypoints' methods, the
  // verification model, the intra mode, the association, the size policy.
  EXPECT_GE(enums, 9);
}

// Today's names of the method and device flags take the same names.
TEST(BuildFlags, TodaysMethodAndDeviceFlagsTakeTheDeclaredNames) {
  for (const auto& n : kSegmenterMethodNames) {
    MapBuildOptions b;
    EXPECT_EQ(ParseBuild(b, {"--segmenter", n.name}) == "", n.choice) << n.name;
    if (n.choice) EXPECT_EQ(b.segmenter.method, n.value);
  }
  for (const auto& n : kDescriberMethodNames) {
    for (const char* flag : {"--descriptor", "--describer"}) {
      MapBuildOptions b;
      EXPECT_EQ(ParseBuild(b, {flag, n.name}) == "", n.choice) << flag << " " << n.name;
      if (n.choice) EXPECT_EQ(b.describer.method, n.value);
    }
  }
  for (const auto& n : keypoints::kKeypointMethodNames) {
    MapBuildOptions b;
    EXPECT_EQ(ParseBuild(b, {"--keypoints", n.name}), "") << n.name;
    EXPECT_EQ(b.keypoints.method, n.value);
  }
  for (const auto& n : keypoints::kVerificationModelNames) {
    MapBuildOptions b;
    EXPECT_EQ(ParseBuild(b, {"--keypoint-model", n.name}), "") << n.name;
    EXPECT_EQ(b.keypoints.model, n.value);
  }
  for (const auto& n : kDeviceNames) {  // --device: all three models'
    MapBuildOptions b;
    EXPECT_EQ(ParseBuild(b, {"--device", n.name}), "") << n.name;
    EXPECT_EQ(b.segmenter.device, n.value);
    EXPECT_EQ(b.describer.device, n.value);
    EXPECT_EQ(b.clip.device, n.value);
  }
  MapBuildOptions b;
  std::string help;
  EXPECT_EQ(ParseBuild(b, {"--device", "gpu"}, &help), "--device: cpu or cuda, got 'gpu'");
  EXPECT_EQ(b.segmenter.device, Device::kCpu);
  EXPECT_EQ(ParseBuild(b, {"--segmenter", "sam2"}), "--segmenter: felzenszwalb, coco-rle, sam or fastsam, got 'sam2'");
  EXPECT_EQ(ParseBuild(b, {"--descriptor", "resnet"}),
            "--descriptor: classical, classical-illum, npy, dinov2, dino or clip, got 'resnet'");
  // --help lists the choices (not caller-masks) and the default.
  EXPECT_NE(help.find("--device cpu|cuda=cpu"), std::string::npos) << help;
  EXPECT_NE(help.find("--segmenter-method felzenszwalb|coco-rle|sam|fastsam=felzenszwalb"), std::string::npos)
      << help;
  EXPECT_NE(help.find("--keypoints-model fundamental|homography|none=fundamental"), std::string::npos) << help;
}

// The one --device of plan, navigate, query, serve (AddDeviceFlag).
TEST(DeviceFlag, TakesTheDeclaredNamesAndRefusesOthersWithTheChoices) {
  for (const auto& n : kDeviceNames) {
    CLI::App app;
    Device device = Device::kCpu;
    AddDeviceFlag(app, device, "where");
    app.parse(std::vector<std::string>{n.name, "--device"});
    EXPECT_EQ(device, n.value);
  }
  CLI::App app;
  Device device = Device::kCuda;
  AddDeviceFlag(app, device, "where");
  EXPECT_NE(app.help().find("--device cpu|cuda=cuda"), std::string::npos) << app.help();
  try {
    app.parse(std::vector<std::string>{"tpu", "--device"});
    ADD_FAILURE() << "tpu accepted";
  } catch (const CLI::ParseError& e) {
    EXPECT_EQ(std::string(e.what()), "--device: cpu or cuda, got 'tpu'");
  }
  EXPECT_EQ(device, Device::kCuda);
}

}  // namespace
}  // namespace robohop::cli
