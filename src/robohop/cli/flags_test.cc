#include "robohop/cli/flags.h"

#include <gtest/gtest.h>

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
  EXPECT_EQ(NameFlags(app, "max_layers and layers.", &named), "--max-layers and --layers.");
  EXPECT_EQ(NameFlags(app, "sublayers or layers_2", &named), "sublayers or layers_2");
  EXPECT_FALSE(named);
  EXPECT_EQ(NameFlags(app, "map file 'x.db' is corrupt", &named), "map file 'x.db' is corrupt");
  EXPECT_FALSE(named);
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

}  // namespace
}  // namespace robohop::cli
