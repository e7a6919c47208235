#include "robohop/description/describer.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/description/classical.h"

namespace robohop {
namespace {

TEST(DescriberOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(DescriberOptions{}.IsValid(&error)) << error;
  DescriberOptions npy;
  npy.method = "npy";
  npy.descriptors_dir = "/x";
  EXPECT_TRUE(npy.IsValid(&error)) << error;
  EXPECT_TRUE(ClassicalDescriberOptions{}.IsValid(&error)) << error;
}

TEST(DescriberOptions, BadFieldsAreNamed) {
  std::string error;
  DescriberOptions o;
  o.method = "resnet";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("method"), std::string::npos);
  EXPECT_NE(error.find("classical"), std::string::npos);
  o.method = "dino";  // a libtorch model: needs its folder
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("model_dir"), std::string::npos) << error;
  o.model_dir = "/m";
  o.device = "tpu";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("device"), std::string::npos) << error;
  o.method = "npy";  // the device is checked whatever the method
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "device must be cpu or cuda, got 'tpu'");
  o.device = "cpu";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("descriptors_dir"), std::string::npos);
}

TEST(CreateDescriber, DispatchesAndRejectsUnknownMethod) {
  const auto classical = CreateDescriber({});
  EXPECT_EQ(classical->Name(), "classical-v1");
  EXPECT_EQ(classical->Dim(), ClassicalDescriberOptions{}.Dim());
  DescriberOptions npy;
  npy.method = "npy";
  npy.descriptors_dir = "/x";
  const auto imported = CreateDescriber(npy);
  EXPECT_EQ(imported->Name(), "npy");
  EXPECT_EQ(imported->Dim(), 0);  // known after the first file
  DescriberOptions bad;
  bad.method = "clip";
  try {
    CreateDescriber(bad);
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("clip"), std::string::npos);
  }
}

}  // namespace
}  // namespace robohop
