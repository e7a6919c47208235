// The robohop binary's error paths: every bad input gets a message naming
// the file or option and a non-zero exit code.
#include <sqlite3.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/cli/declared_flags.h"
#include "robohop/localization/localizer.h"
#include "robohop/report/report.h"
#include "robohop/server/viewer_api.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {


class Cli : public ::testing::Test {
 protected:
  // A small map of the demo sequence, built once per test.
  std::string MakeMap(int frames = 6) {
    simulation::DemoSequenceOptions demo;
    demo.frames = frames;
    const auto images = simulation::RenderDemoSequence(demo);
    std::filesystem::create_directories(tmp_.path() / "images");
    for (std::size_t i = 0; i < images.size(); ++i)
      cv::imwrite(tmp_.File("images/f" + std::to_string(10 + i) + ".png"), images[i]);
    const CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("m.db"), tmp_);
    EXPECT_EQ(r.code, 0) << r.err;
    return tmp_.File("m.db");
  }
  testing::TempDir tmp_;
};

TEST_F(Cli, HelpOnEverySubcommand) {
  for (const char* sub : {"demo", "map", "info", "plan", "localize", "draw", "draw plan", "eval",
                          "eval localization", "eval association", "export", "bench", "pano"}) {
    const CliRun r = RunRobohop(std::string(sub) + " --help", tmp_);
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
  }
}

TEST_F(Cli, MissingFolder) {
  const CliRun r = RunRobohop("map " + tmp_.File("nope") + " -o " + tmp_.File("m.db"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(tmp_.File("nope")), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp_.File("m.db")));
}

TEST_F(Cli, OutputDirectoryMustExist) {
  MakeMap(2);
  const CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("no/dir/m.db"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--output"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

TEST_F(Cli, EmptyFolder) {
  std::filesystem::create_directories(tmp_.path() / "empty");
  const CliRun r = RunRobohop("map " + tmp_.File("empty") + " -o " + tmp_.File("m.db"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no image files"), std::string::npos) << r.err;
}

TEST_F(Cli, NonImageFileLeavesNoMap) {
  MakeMap(3);
  std::ofstream(tmp_.File("images/zz_broken.png")) << "this is text";
  const CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("new.db"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("zz_broken.png"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp_.File("new.db")));
  EXPECT_FALSE(std::filesystem::exists(tmp_.File("new.db.partial")));
}

TEST_F(Cli, MixedSizesRefused) {
  MakeMap(3);
  cv::imwrite(tmp_.File("images/zz_big.png"), cv::Mat(100, 100, CV_8UC3, cv::Scalar(1, 2, 3)));
  const CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("new.db"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("zz_big.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--resize"), std::string::npos) << r.err;
}

TEST_F(Cli, ExistingMapNotOverwrittenSilently) {
  const std::string map = MakeMap(3);
  const CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + map, tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--append"), std::string::npos) << r.err;
}

TEST_F(Cli, MissingAndCorruptMaps) {
  CliRun r = RunRobohop("info " + tmp_.File("missing.db"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.db"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp_.File("missing.db")));
  std::ofstream(tmp_.File("text.db")) << "not a database at all, just some text";
  r = RunRobohop("info " + tmp_.File("text.db"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("text.db"), std::string::npos) << r.err;
  r = RunRobohop("plan " + tmp_.File("text.db") + " --from 0 --to 1", tmp_);
  EXPECT_EQ(r.code, 1);
}

TEST_F(Cli, NewerSchemaRefused) {
  const std::string map = MakeMap(3);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(map.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA user_version = 999;", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  const CliRun r = RunRobohop("info " + map, tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("newer"), std::string::npos) << r.err;
}

TEST_F(Cli, InfoReportsTheFilesSchemaVersion) {
  const std::string map = MakeMap(3);
  CliRun r = RunRobohop("info " + map + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["schema_version"], kMapSchemaVersion);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(map.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "DROP TABLE keypoints; PRAGMA user_version = 1;", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);  // as robohop 1 wrote it
  r = RunRobohop("info " + map + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["schema_version"], 1);
}

// Issue 25: localize takes every declared LocalizerOptions field by its
// derived flag and its alias (--threshold, the switch --sequence); a value
// given reaches the localizer, one out of range is refused at parse.
TEST_F(Cli, LocalizeTakesEveryDeclaredLocalizerOption) {
  const std::string map = MakeMap(3);
  CliRun r = RunRobohop("localize --help", tmp_);
  LocalizerOptions walk;
  int seen = 0;
  fields::ForEachField(walk, [&](const std::string& name, auto&, const fields::Spec& spec) {
    ++seen;
    EXPECT_NE(r.out.find(cli::DerivedFlagName("", name) + " "), std::string::npos) << cli::DerivedFlagName("", name);
    if (*spec.alias) {
      EXPECT_NE(r.out.find(cli::DerivedFlagName("", spec.alias) + " "), std::string::npos) << spec.alias;
    }
  });
  EXPECT_EQ(seen, 9);  // layers, match_threshold, query_sequence, verify_frames, index.* (5)
  r = RunRobohop("localize " + map + " " + tmp_.File("images") + " --match-threshold 0.5 --layers 1 --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(r.Json()["match_threshold"].get<double>(), 0.5, 1e-6);
  r = RunRobohop("localize " + map + " " + tmp_.File("images") + " --json", tmp_);  // the descriptor's default
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(r.Json()["match_threshold"].get<double>(), 0.97, 1e-6);
  r = RunRobohop("localize " + map + " " + tmp_.File("images") + " --threshold 1.5", tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--threshold: must be in [-1, 1], got 1.5"), std::string::npos) << r.err;
}

TEST_F(Cli, OptionOutOfRangeNamesTheOption) {
  const std::string map = MakeMap(3);
  CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("x.db") + " --threshold 2", tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--threshold"), std::string::npos) << r.err;
  r = RunRobohop("localize " + map + " " + tmp_.File("images") + " --layers 20", tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--layers"), std::string::npos) << r.err;
  r = RunRobohop("plan " + map + " --from 0 --to 999999", tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--to"), std::string::npos) << r.err;
  r = RunRobohop("plan " + map + " --from-frame 0 --to-frame 77", tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--to-frame"), std::string::npos) << r.err;
  r = RunRobohop("plan " + map + " --from 0", tmp_);  // no target: usage
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--to"), std::string::npos) << r.err;
  r = RunRobohop("map " + tmp_.File("images") + " -o " + map + " --append --overwrite", tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--append and --overwrite"), std::string::npos) << r.err;
  r = RunRobohop("navigate " + map + " --goal-node 0 --sim --images " + tmp_.File("images"), tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("exactly one of --sim"), std::string::npos) << r.err;
  r = RunRobohop("plan " + map + " --from 0 --to 1 --mode sideways", tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--mode"), std::string::npos) << r.err;
}

// Numbers as a user means them: decimal integers only (no octal "010",
// hex, or empty value), finite floats; a usage error naming flag and value.
TEST_F(Cli, NumbersAreDecimalAndFinite) {
  const std::string map = MakeMap(3);
  CliRun r = RunRobohop("plan " + map + " --from-frame 0 --to-frame 2 --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto plan = r.Json();
  for (const std::string bad : {"--to-frame 02", "--to-frame 0x2", "--to-frame ''", "--to-frame 2.0"}) {
    r = RunRobohop("plan " + map + " --from-frame 0 " + bad, tmp_);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--to-frame"), std::string::npos) << bad << ": " << r.err;
  }
  r = RunRobohop("plan " + map + " --from-frame 010 --to-frame 2", tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'010'"), std::string::npos) << r.err;
  for (const std::string bad : {"nan", "inf", "0x1p-1", "''"}) {
    r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("y.db") + " --threshold " + bad, tmp_);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--threshold"), std::string::npos) << bad << ": " << r.err;
  }
  r = RunRobohop("navigate " + map + " --goal-node 0 --sim --start nan,0,0", tmp_);
  EXPECT_EQ(r.code, 2) << r.err;
  // Plain decimals still work, negative ones where the option allows them.
  r = RunRobohop("plan " + map + " --from-frame 0 --to-frame +2 --json", tmp_);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.Json()["cost"], plan["cost"]);
  EXPECT_FALSE(std::filesystem::exists(tmp_.File("y.db")));
}

// File names are bytes: --json replaces what is not UTF-8 and never fails
// after the work is done.
TEST_F(Cli, JsonOfNonUtf8FileNames) {
  MakeMap(2);
  const std::string odd = tmp_.File("odd");
  std::filesystem::create_directories(odd);
  std::filesystem::copy_file(tmp_.File("images/f10.png"), odd + "/f\xff\xfe.png");
  std::filesystem::copy_file(tmp_.File("images/f11.png"), odd + "/g.png");
  const CliRun r = RunRobohop("map " + odd + " -o " + tmp_.File("odd\xff.db") + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\xEF\xBF\xBD"), std::string::npos) << r.out;  // U+FFFD
  EXPECT_NO_THROW(r.Json());
}

TEST_F(Cli, UnknownCommandsAndOptionsAreNamed) {
  CliRun r = RunRobohop("frobnicate", tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'frobnicate'"), std::string::npos) << r.err;
  r = RunRobohop("map --bogus", tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'--bogus'"), std::string::npos) << r.err;
  r = RunRobohop("eval navigation --sedes 1", tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'--sedes'"), std::string::npos) << r.err;
  r = RunRobohop("map", tmp_);  // known tokens: CLI11's own message
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--output"), std::string::npos) << r.err;
  r = RunRobohop("map -o " + tmp_.File("m.db"), tmp_);  // images or a bag, one of them
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--bag"), std::string::npos) << r.err;
  r = RunRobohop("map " + tmp_.File("x") + " --every 2 -o " + tmp_.File("m.db"), tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--every"), std::string::npos) << r.err;
}

TEST_F(Cli, ImageWithNoSegments) {
  std::filesystem::create_directories(tmp_.path() / "flat");
  cv::imwrite(tmp_.File("flat/a.png"), cv::Mat(60, 80, CV_8UC3, cv::Scalar(50, 50, 50)));
  std::ofstream(tmp_.File("flat/a.json")) << "[]";
  const CliRun r = RunRobohop("map " + tmp_.File("flat") + " -o " + tmp_.File("f.db") +
                               " --segmenter coco-rle --masks " + tmp_.File("flat"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("a.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no segments"), std::string::npos) << r.err;
}

// One map summary (issue 25): `map --json`, `info --json` and the viewer's
// /api/info answer with the same keys and values, report::MapSummaryJson's.
TEST_F(Cli, MapInfoAndViewerReportTheSameMapSummary) {
  simulation::DemoSequenceOptions demo;
  demo.frames = 4;
  const auto images = simulation::RenderDemoSequence(demo);
  std::filesystem::create_directories(tmp_.path() / "images");
  for (std::size_t i = 0; i < images.size(); ++i)
    cv::imwrite(tmp_.File("images/f" + std::to_string(10 + i) + ".png"), images[i]);
  const std::string path = tmp_.File("s.db");
  CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + path + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json mapped = nlohmann::json::parse(r.out);
  r = RunRobohop("info " + path + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json info = nlohmann::json::parse(r.out);
  auto map = std::make_shared<const TopologicalMap>(OpenMapStore(path, OpenMode::kReadOnly)->Load());
  const server::ViewerApi api(map, "s.db", {});
  const server::ApiResponse answer = api.Handle("GET", "/api/info", {});
  ASSERT_EQ(answer.status, 200) << answer.body;
  const nlohmann::json viewer = nlohmann::json::parse(answer.body);
  nlohmann::json summary = report::MapSummaryJson(report::Summarize(*map));
  ASSERT_GT(summary["frames"].get<int>(), 0);
  ASSERT_GT(summary["nodes"].get<int>(), 0);
  for (const auto& [key, value] : summary.items()) {
    EXPECT_EQ(mapped[key], value) << "map --json: " << key;
    EXPECT_EQ(info[key], value) << "info --json: " << key;
    EXPECT_EQ(viewer[key], value) << "/api/info: " << key;
  }
  EXPECT_EQ(info["schema_version"], kMapSchemaVersion);  // info reads it from the file
  // The viewer's old names, kept for one release.
  EXPECT_EQ(viewer["descriptor"], viewer["descriptor_name"]);
  EXPECT_EQ(viewer["clip"], viewer["has_clip"]);
}

TEST_F(Cli, JsonContractAndPipedOutputHasNoProgressBar) {
  const std::string map = MakeMap(6);
  CliRun r = RunRobohop("info " + map + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto info = nlohmann::json::parse(r.out);
  for (const char* k : {"frames", "nodes", "intra_edges", "inter_edges", "descriptor_dim", "schema_version"})
    EXPECT_TRUE(info.contains(k)) << k;
  EXPECT_EQ(info["frames"], 6);
  r = RunRobohop("plan " + map + " --from-frame 0 --to-frame 5 --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto plan = nlohmann::json::parse(r.out);
  int cost = 0;
  for (const auto& e : plan["edges"]) {
    EXPECT_EQ(e["weight"].get<int>(), e["type"] == "intra" ? 1 : 0);
    cost += e["weight"].get<int>();
  }
  EXPECT_EQ(plan["cost"].get<int>(), cost);
  for (const char* k : {"node", "frame", "segment", "x", "y"}) EXPECT_TRUE(plan["nodes"][0].contains(k));
  EXPECT_EQ(plan["nodes"][0]["frame"], 0);
  EXPECT_EQ(plan["nodes"].back()["frame"], 5);
  r = RunRobohop("localize " + map + " " + tmp_.File("images/f12.png") + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto loc = nlohmann::json::parse(r.out);
  EXPECT_EQ(loc["images"][0]["frame"], 2);
  EXPECT_TRUE(loc["images"][0].contains("matches"));
  EXPECT_EQ(r.err.find("localizing ["), std::string::npos);  // no bar when piped
}

TEST_F(Cli, AppendAddsFrames) {
  const std::string map = MakeMap(4);
  simulation::DemoSequenceOptions demo;
  demo.frames = 6;
  const auto images = simulation::RenderDemoSequence(demo);
  std::filesystem::create_directories(tmp_.path() / "more");
  cv::imwrite(tmp_.File("more/g1.png"), images[4]);
  cv::imwrite(tmp_.File("more/g2.png"), images[5]);
  CliRun r = RunRobohop("map " + tmp_.File("more") + " -o " + map + " --append --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["frames"], 6);
  r = RunRobohop("info " + map + " --json", tmp_);
  EXPECT_EQ(nlohmann::json::parse(r.out)["frames"], 6);
}

// Issue 13 case 5: --append used to ignore --width and --segmenter silently.
TEST_F(Cli, AppendRefusesBuildOptionsThatDifferFromTheMaps) {
  const std::string map = MakeMap(4);
  const std::string more = tmp_.File("images/f12.png");
  for (const std::string& flags :
       {std::string("--width 64"), "--segmenter coco-rle --masks " + tmp_.File("images"),
        std::string("--threshold 0.5 --min-area 0.01")}) {
    CliRun r = RunRobohop("map " + more + " -o " + map + " --append " + flags, tmp_);
    EXPECT_EQ(r.code, 2) << flags << ": " << r.err;
    // The given flags are named as typed.
    EXPECT_NE(r.err.find(flags.substr(0, flags.find(' ', 2) + 3)), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--append processes new frames with the options"), std::string::npos) << r.err;
    r = RunRobohop("info " + map + " --json", tmp_);
    EXPECT_EQ(nlohmann::json::parse(r.out)["frames"], 4) << "the map must be unchanged";
  }
  // The options the map was built with (here the defaults) are accepted.
  const CliRun r = RunRobohop("map " + more + " -o " + map + " --append --width 320", tmp_);
  EXPECT_EQ(r.code, 0) << r.err;
}

// Issue 31: a map built before model_input (its build options have none,
// read as "processed") takes --append with the flags it was built with:
// model_input is no flag, so it is the map's, not a difference.
TEST_F(Cli, AppendToAMapBuiltBeforeModelInputTakesItsOwnFlags) {
  const std::string map = MakeMap(4);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(map.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "UPDATE metadata SET value = json_remove(value, '$.model_input') "
                         "WHERE key = 'build_options_json';",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  CliRun r = RunRobohop("map " + tmp_.File("images/f12.png") + " -o " + map + " --append --width 320", tmp_);
  EXPECT_EQ(r.code, 0) << r.err;
  r = RunRobohop("info " + map + " --json", tmp_);
  EXPECT_EQ(nlohmann::json::parse(r.out)["frames"], 5);
}

// Issue 14: the illumination-robust describer and the photometric
// normalisation are chosen by flag, stored with the map (info names them),
// used for its queries, and --append refuses the other describer.
TEST_F(Cli, IlluminationOptionsAreStoredWithTheMap) {
  simulation::DemoSequenceOptions demo;
  demo.frames = 3;
  const auto images = simulation::RenderDemoSequence(demo);
  std::filesystem::create_directories(tmp_.path() / "images");
  for (std::size_t i = 0; i < images.size(); ++i)
    cv::imwrite(tmp_.File("images/f" + std::to_string(10 + i) + ".png"), images[i]);
  const std::string map = tmp_.File("illum.db");
  CliRun r = RunRobohop("map " + tmp_.File("images/f10.png") + " " + tmp_.File("images/f11.png") +
                            " -o " + map + " --describer classical-illum --normalize-photometry",
                        tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  r = RunRobohop("info " + map + " --json", tmp_);
  const nlohmann::json info = nlohmann::json::parse(r.out);
  EXPECT_EQ(info["descriptor_name"], "classical-illum-v1");
  EXPECT_EQ(info["build_options"]["describer"]["method"], "classical-illum");
  EXPECT_EQ(info["build_options"]["normalize_photometry"], true);  // the declared layout (issue 25)
  r = RunRobohop("localize " + map + " " + tmp_.File("images/f11.png") + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["images"][0]["frame"], 1);  // described as the map was
  r = RunRobohop("map " + tmp_.File("images/f12.png") + " -o " + map + " --append --describer classical", tmp_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--append processes new frames with the options"), std::string::npos) << r.err;
  r = RunRobohop("map " + tmp_.File("images/f12.png") + " -o " + map + " --append", tmp_);
  EXPECT_EQ(r.code, 0) << r.err;
}

// Issue 13 case 6: option messages named internal fields
// (SegmenterOptions.masks_dir); they name the flag and exit 2.
TEST_F(Cli, OptionMessagesNameTheFlag) {
  MakeMap(2);
  CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("n.db") + " --segmenter coco-rle",
                        tmp_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--masks must be set"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("SegmenterOptions"), std::string::npos) << r.err;
  r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("n.db") + " --describer npy", tmp_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--descriptors"), std::string::npos) << r.err;
  // The ranges are the structs' IsValid rules (one home), also for the
  // options of the method not chosen, and the flag is named.
  for (const std::string& bad : {std::string("--sam-box-nms 0"), std::string("--fastsam-imgsz 33"),
                                 std::string("--min-area 1"), std::string("--segmenter bogus"),
                                 std::string("--felzenszwalb-k -1")}) {
    r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("n.db") + " " + bad, tmp_);
    EXPECT_EQ(r.code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find(bad.substr(0, bad.find(' '))), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("Options."), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(tmp_.File("n.db")));
}

// Issue 14: keypoint association and verification through the CLI.
TEST_F(Cli, KeypointMapsAssociateStoreAndVerify) {
  const std::string plain = MakeMap(4);
  const std::string map = tmp_.File("k.db");
  CliRun r = RunRobohop("map " + tmp_.File("images") + " -o " + map + " --keypoints sift --association either --json",
                        tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  r = RunRobohop("info " + map + " --json", tmp_);
  const nlohmann::json info = nlohmann::json::parse(r.out);
  EXPECT_EQ(info["build_options"]["keypoints"]["method"], "sift");
  EXPECT_EQ(info["build_options"]["graph"]["association"], "either");
  EXPECT_GT(info["inter_edges"].get<int>(), 0);
  // The query is one of the map's own images: verified against its frame.
  r = RunRobohop("localize " + map + " " + tmp_.File("images/f11.png") + " --verify-frames 2 --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json loc = nlohmann::json::parse(r.out)["images"][0];
  EXPECT_EQ(loc["frame"], 1);
  EXPECT_GT(loc["verified_matches"].get<int>(), 15);
  // Appending keeps the map's keypoints (its own options).
  r = RunRobohop("map " + tmp_.File("images/f12.png") + " -o " + map + " --append", tmp_);
  EXPECT_EQ(r.code, 0) << r.err;
  // Errors name the flags.
  r = RunRobohop("localize " + plain + " " + tmp_.File("images/f11.png") + " --verify-frames 2", tmp_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--verify-frames needs keypoints"), std::string::npos) << r.err;
  r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("n.db") + " --association keypoints", tmp_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--association 'keypoints' needs --keypoints"), std::string::npos) << r.err;
  r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("n.db") + " --association all", tmp_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--association: descriptor, keypoints, either or both, got 'all'"), std::string::npos)
      << r.err;
  r = RunRobohop("map " + tmp_.File("images") + " -o " + tmp_.File("n.db") + " --keypoints sift --min-inliers 2", tmp_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--min-inliers: must be in [4, 100000], got 2"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp_.File("n.db")));
}

TEST_F(Cli, DrawWritesPngs) {
  const std::string map = MakeMap(5);
  CliRun r = RunRobohop("draw frame " + map + " 1 -o " + tmp_.File("f.png"), tmp_);
  EXPECT_EQ(r.code, 0) << r.err;
  r = RunRobohop("draw matches " + map + " 1 2 -o " + tmp_.File("m.png"), tmp_);
  EXPECT_EQ(r.code, 0) << r.err;
  r = RunRobohop("draw plan " + map + " --from-frame 0 --to-frame 4 -o " + tmp_.File("p.png"), tmp_);
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* f : {"f.png", "m.png", "p.png"}) EXPECT_FALSE(cv::imread(tmp_.File(f)).empty()) << f;
  r = RunRobohop("draw frame " + map + " 1 -o " + tmp_.File("no/such/dir/f.png"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no/such/dir/f.png"), std::string::npos) << r.err;
}

// localize --sequence treats the query images as one sequence: their
// segments are aggregated over inter-image (Eq. 1) edges between the
// queries too. Checked against localizing each image alone: every image
// still lands on its own map frame with the same segments; the
// similarities differ (the inter edges joined the aggregation, so the
// flag took effect); and without --sequence, several images at once give
// exactly the per-image answers (only intra edges), as does --sequence on
// a single image (no neighbour to join).
TEST_F(Cli, LocalizeSequenceAgreesWithPerImageLocalize) {
  const std::string map = MakeMap(6);  // images/f10..f15.png are frames 0..5
  const std::vector<std::string> queries = {"f11", "f12", "f13"};
  std::vector<nlohmann::json> alone;
  std::string all;
  for (const std::string& q : queries) {
    const std::string image = tmp_.File("images/" + q + ".png");
    all += " " + image;
    const CliRun r = RunRobohop("localize " + map + " " + image + " --json", tmp_);
    ASSERT_EQ(r.code, 0) << r.err;
    alone.push_back(r.Json()["images"][0]);
    const CliRun one = RunRobohop("localize " + map + " " + image + " --sequence --json", tmp_);
    ASSERT_EQ(one.code, 0) << one.err;
    EXPECT_EQ(one.Json()["images"][0], alone.back()) << q;
  }
  CliRun r = RunRobohop("localize " + map + all + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json together = r.Json()["images"];
  ASSERT_EQ(together.size(), queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) EXPECT_EQ(together[i], alone[i]) << queries[i];

  r = RunRobohop("localize " + map + all + " --sequence --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json seq = r.Json()["images"];
  ASSERT_EQ(seq.size(), queries.size());
  int changed = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    EXPECT_EQ(seq[i]["path"], alone[i]["path"]);
    EXPECT_EQ(seq[i]["segments"], alone[i]["segments"]);
    EXPECT_EQ(alone[i]["frame"], 1 + i) << queries[i];
    EXPECT_EQ(seq[i]["frame"], alone[i]["frame"]) << queries[i];
    EXPECT_GT(seq[i]["votes"].get<int>(), 0) << queries[i];
    changed += seq[i]["matches"] != alone[i]["matches"];
  }
  EXPECT_GT(changed, 0) << "--sequence changed no match: the query sequence's inter edges were not used";
}

}  // namespace
}  // namespace robohop
