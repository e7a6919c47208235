// robohop index (issue 28): the retrieval index stored in the map file and
// the commands that load it; stale, corrupt and foreign indexes.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/localization/index.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

class IndexCli : public ::testing::Test {
 protected:
  // The demo sequence's frames [first, first + n) as images in `folder`, mapped (or appended) into `map`.
  std::string Map(const std::string& folder, int first, int n, const std::string& map, bool append = false) {
    simulation::DemoSequenceOptions demo;
    demo.frames = first + n;
    const auto images = simulation::RenderDemoSequence(demo);
    std::filesystem::create_directories(tmp_.path() / folder);
    for (int i = first; i < first + n; ++i)
      cv::imwrite(tmp_.File(folder + "/f" + std::to_string(10 + i) + ".png"), images[static_cast<std::size_t>(i)]);
    const CliRun r = RunRobohop("map " + tmp_.File(folder) + " -o " + tmp_.File(map) + (append ? " --append" : ""),
                                tmp_);
    EXPECT_EQ(r.code, 0) << r.err;
    return tmp_.File(map);
  }
  // An exhaustive FAISS index (every list probed: exact's hits), or exact without FAISS.
  static std::string Method() { return localization::RetrievalIndex::HasFaiss() ? "IVF4,Flat" : "exact"; }
  testing::TempDir tmp_;
};

TEST_F(IndexCli, StoredIndexIsLoadedByLocalizeAndLocalizesAsExact) {
  const std::string map = Map("a", 0, 8, "m.db");
  CliRun r = RunRobohop("index " + map + " --index " + Method() + " --nprobe 4 --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.Json()["method"], Method());
  EXPECT_EQ(r.Json()["rows"], "nodes");
  EXPECT_EQ(r.Json()["layers"], 2);
  EXPECT_GT(r.Json()["bytes"].get<long>(), 0);
  r = RunRobohop("index " + map + " --index " + Method() + " --nprobe 4", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(map + ": stored the " + Method() + " index of its"), std::string::npos) << r.out;

  r = RunRobohop("localize " + map + " " + tmp_.File("a") + " --index-stored require --nprobe 4 --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json stored = r.Json();
  EXPECT_EQ(stored["index"]["stored"], true);
  EXPECT_EQ(stored["index"]["method"], Method());
  r = RunRobohop("localize " + map + " " + tmp_.File("a") + " --index exact --index-stored ignore --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json exact = r.Json();
  EXPECT_EQ(exact["index"]["stored"], false);
  EXPECT_EQ(exact["index"]["method"], "exact");
  ASSERT_EQ(stored["images"].size(), exact["images"].size());
  for (std::size_t i = 0; i < exact["images"].size(); ++i) {
    EXPECT_EQ(stored["images"][i]["frame"], exact["images"][i]["frame"]) << i;
    // The same nodes (similarities as FAISS sums them: equal within float rounding).
    const nlohmann::json& sm = stored["images"][i]["matches"];
    const nlohmann::json& em = exact["images"][i]["matches"];
    ASSERT_EQ(sm.size(), em.size()) << i;
    for (std::size_t m = 0; m < em.size(); ++m) {
      EXPECT_EQ(sm[m]["node"], em[m]["node"]) << i;
      EXPECT_NEAR(sm[m]["similarity"].get<double>(), em[m]["similarity"].get<double>(), 1e-5) << i;
    }
  }
  // Other layers than stored: built in memory, with a warning on stderr.
  r = RunRobohop("localize " + map + " " + tmp_.File("a") + " --layers 1 --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.Json()["index"]["stored"], false);
  EXPECT_NE(r.err.find("robohop: warning: " + map + ": its stored retrieval index 'nodes' was built for 2 layers"),
            std::string::npos)
      << r.err;
}

TEST_F(IndexCli, AppendDropsTheIndexAndAStaleOneIsRebuiltWithAWarningOrRefused) {
  const std::string map = Map("a", 0, 5, "m.db");
  ASSERT_EQ(RunRobohop("index " + map + " --index " + Method() + " --nprobe 4", tmp_).code, 0);
  // Kept aside: the index of the 5-frame map.
  const std::string keep = tmp_.File("keep.db");
  testing::ExecuteRawSql(map, "ATTACH '" + keep + "' AS k; CREATE TABLE k.saved AS SELECT * FROM retrieval_indexes; "
                              "DETACH k;");
  Map("b", 5, 3, "m.db", /*append=*/true);
  EXPECT_EQ(testing::QueryRawText(map, "SELECT count(*) FROM retrieval_indexes"), "0");
  CliRun r = RunRobohop("localize " + map + " " + tmp_.File("b") + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.Json()["index"]["stored"], false);
  EXPECT_EQ(r.err, "");
  r = RunRobohop("localize " + map + " " + tmp_.File("b") + " --index-stored require", tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(map + ": no stored retrieval index 'nodes'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("run robohop index " + map), std::string::npos) << r.err;
  // The index of before the append put back (as a writer that kept it
  // would leave it: robohop before issue 28): stale by its fingerprint.
  testing::ExecuteRawSql(map, "ATTACH '" + keep + "' AS k; INSERT INTO retrieval_indexes SELECT * FROM k.saved; "
                              "DETACH k;");
  r = RunRobohop("localize " + map + " " + tmp_.File("b") + " --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.Json()["index"]["stored"], false);
  EXPECT_NE(r.err.find("robohop: warning: " + map + ": its stored retrieval index 'nodes' is stale: built for "),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("in 5 frames"), std::string::npos) << r.err;
  r = RunRobohop("localize " + map + " " + tmp_.File("b") + " --index-stored require", tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(map + ": its stored retrieval index 'nodes' is stale"), std::string::npos) << r.err;
  // robohop index again: current.
  ASSERT_EQ(RunRobohop("index " + map + " --index " + Method() + " --nprobe 4", tmp_).code, 0);
  r = RunRobohop("localize " + map + " " + tmp_.File("b") + " --index-stored require --json", tmp_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.Json()["index"]["stored"], true);
}

TEST_F(IndexCli, CorruptForeignAndBadOptionsAreRefusedNamingThem) {
  const std::string map = Map("a", 0, 5, "m.db");
  const std::string other = Map("b", 2, 5, "o.db");
  ASSERT_EQ(RunRobohop("index " + map + " --index " + Method() + " --nprobe 4", tmp_).code, 0);
  ASSERT_EQ(RunRobohop("index " + other + " --index " + Method() + " --nprobe 4", tmp_).code, 0);
  // Another map's index in this map's file: never used.
  testing::ExecuteRawSql(map, "ATTACH '" + other + "' AS o; DELETE FROM retrieval_indexes; INSERT INTO "
                              "retrieval_indexes SELECT * FROM o.retrieval_indexes; DETACH o;");
  CliRun r = RunRobohop("localize " + map + " " + tmp_.File("a"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(map + ": its stored retrieval index 'nodes' is an index of another map"), std::string::npos)
      << r.err;
  // Its own index again, then corrupt bytes.
  ASSERT_EQ(RunRobohop("index " + map + " --index " + Method() + " --nprobe 4", tmp_).code, 0);
  testing::ExecuteRawSql(map, "UPDATE retrieval_indexes SET bytes = zeroblob(40)");
  r = RunRobohop("localize " + map + " " + tmp_.File("a"), tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(map + ": its stored retrieval index 'nodes': not a robohop retrieval index"), std::string::npos)
      << r.err;
  // Ignored when asked.
  r = RunRobohop("localize " + map + " " + tmp_.File("a") + " --index-stored ignore", tmp_);
  EXPECT_EQ(r.code, 0) << r.err;
  // Bad options.
  r = RunRobohop("index " + map + " --nprobe 0", tmp_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--nprobe: must be in [1, 65536], got 0"), std::string::npos) << r.err;
  r = RunRobohop("index " + map + " --rows clip", tmp_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(map + ": the map has no CLIP vectors"), std::string::npos) << r.err;
  if (localization::RetrievalIndex::HasFaiss()) {
    r = RunRobohop("index " + map + " --index HNSWx", tmp_);
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.err.find("'HNSWx': FAISS cannot build it"), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace robohop
