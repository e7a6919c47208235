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
  npy.method = DescriberMethod::kNpy;
  npy.descriptors_dir = "/x";
  EXPECT_TRUE(npy.IsValid(&error)) << error;
  EXPECT_TRUE(ClassicalDescriberOptions{}.IsValid(&error)) << error;
}

// The methods' names are declared once (kDescriberMethodNames): each reads
// back as itself, another name is refused listing the choices, and
// caller-descriptors (a map's record) is read but no choice.
TEST(DescriberMethod, EveryDeclaredNameRoundTripsAndOthersAreRefusedWithTheChoices) {
  for (const auto& n : kDescriberMethodNames) {
    EXPECT_EQ(fields::ParseEnum<DescriberMethod>(n.name, "--descriptor"), n.value) << n.name;
    EXPECT_STREQ(fields::NameOf(n.value), n.name);
  }
  EXPECT_EQ(fields::EnumChoices<DescriberMethod>(), "classical|classical-illum|npy|dinov2|dino|clip");
  try {
    fields::ParseEnum<DescriberMethod>("resnet", "--descriptor");
    ADD_FAILURE() << "resnet accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--descriptor: classical, classical-illum, npy, dinov2, dino or clip, got 'resnet'");
  }
  DescriberOptions o;
  o.method = DescriberMethod::kCallerDescriptors;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "method must be classical, classical-illum, npy, dinov2, dino or clip, got 'caller-descriptors'");
  EXPECT_THROW(CreateDescriber(o), Error);
}

// The devices' names are declared once (core/device.h).
TEST(Device, EveryDeclaredNameRoundTripsAndOthersAreRefusedWithTheChoices) {
  for (const auto& n : kDeviceNames) {
    EXPECT_EQ(fields::ParseEnum<Device>(n.name, "--device"), n.value) << n.name;
    EXPECT_STREQ(fields::NameOf(n.value), n.name);
  }
  EXPECT_EQ(fields::EnumChoices<Device>(), "cpu|cuda");
  try {
    fields::ParseEnum<Device>("tpu", "--device");
    ADD_FAILURE() << "tpu accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--device: cpu or cuda, got 'tpu'");
  }
}

TEST(DescriberOptions, BadFieldsAreNamed) {
  std::string error;
  DescriberOptions o;
  o.method = DescriberMethod::kDino;  // a libtorch model: needs its folder
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "model_dir must be set for method \"dino\" (a model folder written by tools/export/)");
  o.model_dir = "/m";
  o.device = Device::kCuda;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.method = DescriberMethod::kNpy;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("descriptors_dir"), std::string::npos);
}

TEST(CreateDescriber, DispatchesAndRejectsUnknownMethod) {
  const auto classical = CreateDescriber({});
  EXPECT_EQ(classical->Name(), "classical-v1");
  EXPECT_EQ(classical->Dim(), ClassicalDescriberOptions{}.Dim());
  DescriberOptions npy;
  npy.method = DescriberMethod::kNpy;
  npy.descriptors_dir = "/x";
  const auto imported = CreateDescriber(npy);
  EXPECT_EQ(imported->Name(), "npy");
  EXPECT_EQ(imported->Dim(), 0);  // known after the first file
  DescriberOptions bad;
  bad.method = DescriberMethod::kClip;
  try {
    CreateDescriber(bad);
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("clip"), std::string::npos);
  }
}

}  // namespace
}  // namespace robohop
