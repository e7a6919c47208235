// The libtorch backend is a plugin: in a build with libtorch the tests of
// this module run against librobohop_torch.so (found in the build tree), and
// a build without it says how to get it.
#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/models/runtime.h"
#include "robohop/models/segmenters.h"

namespace robohop::models {
namespace {

TEST(TorchPlugin, LoadsInABuildWithLibtorch) {
#ifdef ROBOHOP_TORCH_PLUGIN_BUILT
  EXPECT_TRUE(TorchEnabled()) << TorchDisabledMessage();
  EXPECT_NO_THROW(CheckDevice("cpu"));
#else
  EXPECT_FALSE(TorchEnabled());
  EXPECT_NE(TorchDisabledMessage().find("built without libtorch"), std::string::npos) << TorchDisabledMessage();
  SegmenterOptions o;
  o.method = "sam";
  EXPECT_THROW(CreateSamSegmenter(o), Error);
#endif
  try {
    CheckDevice("gpu");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'cpu' or 'cuda'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace robohop::models
