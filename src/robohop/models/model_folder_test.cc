#include "robohop/models/model_folder.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/models/test_models.h"

namespace robohop::models {
namespace {

namespace fs = std::filesystem;

class ModelFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("robohop_model_folder_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  static nlohmann::json Dino() {
    return {{"format", "robohop-model"}, {"version", 1}, {"kind", "dinov2"}, {"name", "d"},
            {"files", {{"model", "model.pt"}}}, {"input_size", {28, 42}},
            {"pixel_mean", {1, 2, 3}}, {"pixel_std", {4, 5, 6}}, {"feature_dim", 8},
            {"patch_size", 14}, {"layer", 3}};
  }
  std::string Error(const std::string& kind) {
    try {
      OpenModelFolder(dir_.string(), kind);
    } catch (const robohop::Error& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path dir_;
};

TEST_F(ModelFolderTest, ReadsAValidManifest) {
  Write("model.json", Dino().dump());
  Write("model.pt", "x");
  const ModelFolder f = OpenModelFolder(dir_.string(), "dinov2");
  EXPECT_EQ(f.kind, "dinov2");
  EXPECT_EQ(f.name, "d");
  EXPECT_EQ(f.input_height, 28);
  EXPECT_EQ(f.input_width, 42);
  EXPECT_EQ(f.pixel_mean[2], 3.f);
  EXPECT_EQ(f.pixel_std[0], 4.f);
  EXPECT_EQ(f.feature_dim, 8);
  EXPECT_EQ(f.patch_size, 14);
  EXPECT_EQ(f.File("model"), (dir_ / "model.pt").string());
  EXPECT_THROW(f.File("vocab"), robohop::Error);
}

TEST_F(ModelFolderTest, MissingFolderAndManifest) {
  const std::string missing = (dir_ / "nope").string();
  try {
    OpenModelFolder(missing, "dinov2");
    FAIL();
  } catch (const robohop::Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  EXPECT_NE(Error("dinov2").find("has no model.json"), std::string::npos) << Error("dinov2");
}

TEST_F(ModelFolderTest, ForeignAndBrokenJson) {
  Write("model.json", "{\"some\": \"other tool\"}");
  EXPECT_NE(Error("dinov2").find("not a robohop model manifest"), std::string::npos) << Error("dinov2");
  Write("model.json", "{not json");
  EXPECT_NE(Error("dinov2").find("not valid JSON"), std::string::npos) << Error("dinov2");
  nlohmann::json j = Dino();
  j["version"] = 7;
  Write("model.json", j.dump());
  EXPECT_NE(Error("dinov2").find("unsupported \"version\" 7"), std::string::npos) << Error("dinov2");
}

TEST_F(ModelFolderTest, WrongKindNamesBoth) {
  Write("model.json", Dino().dump());
  Write("model.pt", "x");
  EXPECT_EQ(Error("clip"), dir_.string() + " is a dinov2 model, expected clip");
  nlohmann::json j = Dino();
  j["kind"] = "resnet";
  Write("model.json", j.dump());
  EXPECT_NE(Error("dinov2").find("unknown \"kind\" 'resnet'"), std::string::npos) << Error("dinov2");
}

TEST_F(ModelFolderTest, MissingFileAndRole) {
  Write("model.json", Dino().dump());
  EXPECT_NE(Error("dinov2").find("missing file " + (dir_ / "model.pt").string()), std::string::npos)
      << Error("dinov2");
  nlohmann::json j = Dino();
  j["kind"] = "clip";
  j["patch_size"] = 0;
  Write("model.json", j.dump());
  EXPECT_NE(Error("clip").find("files has no \"image_encoder\" entry"), std::string::npos) << Error("clip");
}

TEST_F(ModelFolderTest, BadSizesAndStatistics) {
  Write("model.pt", "x");
  nlohmann::json j = Dino();
  j["input_size"] = {30, 42};
  Write("model.json", j.dump());
  EXPECT_NE(Error("dinov2").find("multiple of \"patch_size\""), std::string::npos) << Error("dinov2");
  j = Dino();
  j["pixel_std"] = {1, 0, 1};
  Write("model.json", j.dump());
  EXPECT_NE(Error("dinov2").find("\"pixel_std\" must be positive"), std::string::npos) << Error("dinov2");
  j = Dino();
  j["input_size"] = "big";
  Write("model.json", j.dump());
  EXPECT_NE(Error("dinov2").find("\"input_size\" must be [H, W]"), std::string::npos) << Error("dinov2");
  j = Dino();
  j["feature_dim"] = 0;
  Write("model.json", j.dump());
  EXPECT_NE(Error("dinov2").find("\"feature_dim\" > 0"), std::string::npos) << Error("dinov2");
}

// The test-models helper skips only when make_test_models.py said why the
// models are absent (SKIPPED: no torch in python); a folder with neither the
// models nor SKIPPED is a broken build and the tests using it must fail.
TEST_F(ModelFolderTest, TestModelsHelperSkipsOnlyWithASkippedMarker) {
  std::string why;
  bool broken = false;
  EXPECT_EQ(robohop::testing::TestModelsDirAt(dir_.string(), &why, &broken), "");
  EXPECT_TRUE(broken) << "an empty models folder must fail the tests, not skip them";
  EXPECT_NE(why.find("neither the test models"), std::string::npos) << why;
  fs::create_directories(dir_ / "clip_tiny");
  Write("clip_tiny/model.json", "{}");
  EXPECT_EQ(robohop::testing::TestModelsDirAt(dir_.string(), &why, &broken), dir_.string());
  EXPECT_FALSE(broken);
  Write("SKIPPED", "no torch in /usr/bin/python3\n");
  EXPECT_EQ(robohop::testing::TestModelsDirAt(dir_.string(), &why, &broken), "");
  EXPECT_FALSE(broken) << "SKIPPED says the requirement is absent: a skip";
  EXPECT_NE(why.find("no torch"), std::string::npos) << why;
}

}  // namespace
}  // namespace robohop::models
