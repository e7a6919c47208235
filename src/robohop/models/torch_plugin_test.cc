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
  EXPECT_NO_THROW(CheckDevice(Device::kCpu));
#else
  EXPECT_FALSE(TorchEnabled());
  EXPECT_NE(TorchDisabledMessage().find("built without libtorch"), std::string::npos) << TorchDisabledMessage();
  SegmenterOptions o;
  o.method = SegmenterMethod::kSam;
  EXPECT_THROW(CreateSamSegmenter(o), Error);
  EXPECT_THROW(CheckDevice(Device::kCpu), Error);
#endif
  // A device is a Device (core/device.h): its names are checked where a
  // front end reads them (fields::ParseEnum), not here.
}

}  // namespace
}  // namespace robohop::models
