// `robohop merge` end to end (issue 26): the binary on maps of the demo
// sequence, its exit codes and messages, --json, --into beside a reader.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

class MergeCli : public ::testing::Test {
 protected:
  static constexpr int kFrames = 16;
  void SetUp() override {
    simulation::DemoSequenceOptions demo;
    demo.frames = kFrames;
    demo.width = 160;
    demo.height = 120;
    images_ = simulation::RenderDemoSequence(demo);
  }

  // A map of the demo frames [first, last), in a folder of its own.
  std::string MapOf(const std::string& name, int first, int last, const std::string& flags = "") {
    const fs::path dir = tmp_.path() / ("images_" + name);
    fs::create_directories(dir);
    for (int i = first; i < last; ++i)
      cv::imwrite((dir / ("f" + std::to_string(100 + i) + ".png")).string(), images_[static_cast<std::size_t>(i)]);
    const std::string db = tmp_.File(name + ".db");
    const CliRun r = Run("map " + dir.string() + " -o " + db + flags);
    EXPECT_EQ(r.code, 0) << r.err;
    return db;
  }
  CliRun Run(const std::string& args) { return RunRobohop(args, tmp_); }
  json Info(const std::string& map) {
    const CliRun r = Run("info " + map + " --json");
    EXPECT_EQ(r.code, 0) << r.err;
    json j = r.code == 0 ? r.Json() : json();
    j.erase("map");
    return j;
  }

  testing::TempDir tmp_;
  std::vector<cv::Mat> images_;
};

TEST_F(MergeCli, MergesLinksAndReportsAsJson) {
  const std::string a = MapOf("a", 0, 8), b = MapOf("b", 5, 13);
  const std::string out = tmp_.File("out.db");
  const CliRun r = Run("merge " + a + " " + b + " -o " + out + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // no warning: the two connect; no progress bar when piped
  const json j = r.Json();
  EXPECT_EQ(j["map"], out);
  EXPECT_EQ(j["into"], false);
  EXPECT_EQ(j["sessions_out"], 2);
  EXPECT_EQ(j["connected"], true);
  ASSERT_EQ(j["cross_session_edges"].size(), 1u);
  EXPECT_EQ(j["cross_session_edges"][0]["a"], 0);
  EXPECT_EQ(j["cross_session_edges"][0]["b"], 1);
  EXPECT_GT(j["cross_session_edges"][0]["edges"].get<int>(), 0);
  EXPECT_EQ(j["session_groups"], json::parse("[[0, 1]]"));
  EXPECT_EQ(j["sessions"][1]["file"], b);
  EXPECT_EQ(j["sessions"][1]["linked"], true);
  EXPECT_EQ(j["components"].get<int>(), 1);
  // The first map's ids, the keys and a plan across the sessions.
  const TopologicalMap ma = LoadMap(a), mb = LoadMap(b), m = LoadMap(out);
  ASSERT_EQ(m.NumSessions(), 2u);
  EXPECT_EQ(m.sessions[0].id, ma.sessions[0].id);
  EXPECT_EQ(m.sessions[1].id, mb.sessions[0].id);
  EXPECT_EQ(j["sessions"][1]["id"], mb.sessions[0].id);
  for (std::uint32_t i = 0; i < ma.NumNodes(); ++i) EXPECT_EQ(m.nodes[i].x, ma.nodes[i].x);
  for (std::uint32_t i = 0; i < mb.NumNodes(); ++i)
    EXPECT_EQ(m.nodes[m.NodeOf({1, i}).value().value].x, mb.nodes[i].x);
  const CliRun plan = Run("plan " + out + " --from-frame 0 --to-frame " + std::to_string(m.NumFrames() - 1));
  EXPECT_EQ(plan.code, 0) << plan.err;
  // Text output names the sessions and pairs.
  const CliRun text = Run("merge " + a + " " + b + " -o " + tmp_.File("text.db"));
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("2 sessions from 2 maps"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("sessions 0 - 1:"), std::string::npos) << text.out;
}

TEST_F(MergeCli, MergingTwoThenAThirdEqualsMergingThreeAtOnce) {
  const std::string a = MapOf("a", 0, 7), b = MapOf("b", 4, 11), c = MapOf("c", 8, 16);
  ASSERT_EQ(Run("merge " + a + " " + b + " -o " + tmp_.File("ab.db")).code, 0);
  ASSERT_EQ(Run("merge " + tmp_.File("ab.db") + " " + c + " -o " + tmp_.File("ab_c.db")).code, 0);
  ASSERT_EQ(Run("merge " + a + " " + b + " " + c + " -o " + tmp_.File("abc.db")).code, 0);
  const TopologicalMap ab_c = LoadMap(tmp_.File("ab_c.db")), abc = LoadMap(tmp_.File("abc.db"));
  testing::ExpectMapsEqual(abc, ab_c);
  EXPECT_GT(abc.CountEdges(EdgeType::kCrossSession), 0u);
}

TEST_F(MergeCli, IntoReplacesTheMapWhileAReaderKeepsItsOwn) {
  const std::string a = MapOf("a", 0, 8), b = MapOf("b", 5, 13);
  const json before = Info(a);
  // A reader that opened the map before the merge (the viewer, a Navigator).
  const std::unique_ptr<MapStore> reader = OpenMapStore(a, OpenMode::kReadOnly);
  const CliRun r = Run("merge --into " + a + " " + b + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.Json()["into"], true);
  EXPECT_EQ(r.Json()["inputs"][0], a);
  const TopologicalMap old = reader->Load();  // the file it opened, whole
  EXPECT_EQ(old.NumSessions(), 1u);
  EXPECT_EQ(old.NumFrames(), 8u);
  EXPECT_EQ(Info(a)["frames"], 16);
  EXPECT_EQ(LoadMap(a).NumSessions(), 2u);
  EXPECT_NE(Info(a), before);
  // Nothing left beside it (partial files, the lock).
  for (const auto& e : fs::directory_iterator(tmp_.path()))
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
  EXPECT_FALSE(fs::exists(a + ".lock"));
  // The same session again is refused, naming it; the map is unchanged.
  const json merged = Info(a);
  const CliRun again = Run("merge --into " + a + " " + b);
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("already in the output"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find(LoadMap(b).sessions[0].id), std::string::npos) << again.err;
  EXPECT_EQ(Info(a), merged);
}

TEST_F(MergeCli, UsageErrorsExit2) {
  const std::string a = MapOf("a", 0, 3), b = MapOf("b", 3, 6);
  for (const std::string& args :
       {"merge " + a + " " + b, "merge " + a + " -o " + tmp_.File("x.db"), "merge --into " + a,
        "merge " + a + " " + b + " -o " + tmp_.File("x.db") + " --into " + a,
        "merge --into " + a + " " + b + " --overwrite", "merge " + a + " " + b + " -o " + a,
        "merge --into " + a + " " + a, "merge " + a + " " + b + " -o " + tmp_.File("x.db") + " --link-layers 9",
        "merge " + a + " " + b + " -o " + tmp_.File("x.db") + " --bogus"}) {
    SCOPED_TRACE(args);
    const CliRun r = Run(args);
    EXPECT_EQ(r.code, 2) << r.err;
  }
  EXPECT_NE(Run("merge " + a + " " + b + " -o " + tmp_.File("x.db") + " --link-layers 9").err.find("--link-layers"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(tmp_.File("x.db")));
}

TEST_F(MergeCli, BadInputsExit1NamingTheFiles) {
  const std::string a = MapOf("a", 0, 4), b = MapOf("b", 4, 8);
  const std::string wide = MapOf("wide", 4, 8, " --width 128");
  const std::string illum = MapOf("illum", 4, 8, " --describer classical-illum");
  const std::string x = tmp_.File("x.db");
  struct Case {
    std::string args;
    std::vector<std::string> parts;
  };
  for (const Case& c : std::vector<Case>{
           {"merge " + a + " " + wide + " -o " + x, {wide, a, "processing size 128x96", "320x240"}},
           {"merge " + a + " " + illum + " -o " + x, {illum, a, "descriptor", "'classical-illum"}},
           {"merge " + a + " " + tmp_.File("missing.db") + " -o " + x, {tmp_.File("missing.db")}},
           {"merge " + a + " " + a + " -o " + x, {"already in the output", a}},
       }) {
    SCOPED_TRACE(c.args);
    const CliRun r = Run(c.args);
    EXPECT_EQ(r.code, 1) << r.err;
    for (const std::string& part : c.parts) EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(x));
  }
  // An existing output is kept without --overwrite, replaced with it.
  ASSERT_EQ(Run("merge " + a + " " + b + " -o " + x).code, 0);
  const CliRun exists = Run("merge " + a + " " + b + " -o " + x);
  EXPECT_EQ(exists.code, 1);
  EXPECT_NE(exists.err.find("--overwrite"), std::string::npos) << exists.err;
  EXPECT_EQ(Run("merge " + a + " " + b + " -o " + x + " --overwrite").code, 0);
}

TEST_F(MergeCli, DisconnectedSessionsWarnAndRequireConnectedRefuses) {
  const std::string a = MapOf("a", 0, 4);
  // Frames of three flat stripes: too few segments for any verified link.
  images_.clear();
  for (int i = 0; i < 4; ++i) {
    cv::Mat im(120, 160, CV_8UC3, cv::Scalar(40, 80 + 10 * i, 200));
    im(cv::Rect(0, 40, 160, 40)).setTo(cv::Scalar(200, 60, 30 + 10 * i));
    im(cv::Rect(0, 80, 160, 40)).setTo(cv::Scalar(90, 200, 120));
    images_.push_back(im);
  }
  const std::string far = MapOf("far", 0, 4);
  const CliRun r = Run("merge " + a + " " + far + " -o " + tmp_.File("x.db") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  EXPECT_EQ(j["connected"], false);
  ASSERT_EQ(j["disconnected_sessions"].size(), 1u);
  EXPECT_EQ(j["disconnected_sessions"][0]["file"], far);
  EXPECT_NE(r.err.find("warning: no cross-session edge joins images_far"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--require-connected"), std::string::npos) << r.err;
  const CliRun strict = Run("merge " + a + " " + far + " -o " + tmp_.File("y.db") + " --require-connected");
  EXPECT_EQ(strict.code, 1);
  EXPECT_NE(strict.err.find(far), std::string::npos) << strict.err;
  EXPECT_NE(strict.err.find("nothing was written"), std::string::npos) << strict.err;
  EXPECT_FALSE(fs::exists(tmp_.File("y.db")));
  // --into as well: the map is unchanged.
  const json before = Info(a);
  EXPECT_EQ(Run("merge --into " + a + " " + far + " --require-connected").code, 1);
  EXPECT_EQ(Info(a), before);
}

TEST_F(MergeCli, EightMapsAtOnce) {
  std::string args = "merge";
  for (int i = 0; i < 8; ++i) args += " " + MapOf("m" + std::to_string(i), 2 * i, 2 * i + 2);
  const CliRun r = Run(args + " -o " + tmp_.File("eight.db") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  EXPECT_EQ(j["sessions_out"], 8);
  EXPECT_EQ(j["frames"], kFrames);
  const TopologicalMap m = LoadMap(tmp_.File("eight.db"));
  EXPECT_EQ(m.NumSessions(), 8u);
  for (std::uint32_t s = 0; s < 8; ++s) EXPECT_EQ(m.SessionFrames(s).first.value, 2 * s);
}

TEST_F(MergeCli, OldSingleSessionMapFilesMergeAndStayAsTheyWere) {
  const std::string a = MapOf("old_a", 0, 8), b = MapOf("old_b", 5, 13);
  testing::MakeOldSchema(a, 2);
  testing::MakeOldSchema(b, 2);
  ASSERT_EQ(Info(b)["schema_version"], 2);
  const std::string bytes_a = testing::ReadFileBytes(a), bytes_b = testing::ReadFileBytes(b);
  const CliRun r = Run("merge " + a + " " + b + " -o " + tmp_.File("ab.db") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.Json();
  EXPECT_EQ(j["sessions"][0]["name"], "old_a");  // ImplicitSession: the file's stem
  EXPECT_EQ(j["sessions"][1]["name"], "old_b");
  EXPECT_EQ(j["sessions"][1]["id"], LoadMap(b).sessions.at(0).id);
  EXPECT_GT(j["added_cross_session_edges"].get<int>(), 0);
  EXPECT_EQ(Info(tmp_.File("ab.db"))["schema_version"], kMapSchemaVersion);
  // The inputs were only read.
  EXPECT_EQ(testing::ReadFileBytes(a), bytes_a);
  EXPECT_EQ(testing::ReadFileBytes(b), bytes_b);
  // --into an old map migrates it by replacing it with the merged one.
  ASSERT_EQ(Run("merge --into " + a + " " + b).code, 0);
  EXPECT_EQ(Info(a)["schema_version"], kMapSchemaVersion);
  testing::ExpectMapsEqual(LoadMap(tmp_.File("ab.db")), LoadMap(a));
}

}  // namespace
}  // namespace robohop
