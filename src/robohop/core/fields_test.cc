#include "robohop/core/fields.h"

#include <gtest/gtest.h>

#include "robohop/core/options_json.h"

namespace robohop::fields {
namespace {

enum class Mode { kA, kB };
constexpr EnumName<Mode> kModeNames[] = {{Mode::kA, "a"}, {Mode::kB, "b"}, {Mode::kB, "b-alias"}};
constexpr std::span<const EnumName<Mode>> EnumNames(Mode) { return kModeNames; }

struct Inner {
  std::string device = "cpu";
  std::vector<std::string> labels{"floor", "wall"};
  template <class V>
  void Describe(V& v) {
    v(device, {.name = "device", .doc = "where", .choices = "cpu|cuda"});
    v(labels, {.name = "labels", .doc = "labels"});
  }
};

struct Outer {
  double gain = 3.0;
  int count = 2;
  Mode mode = Mode::kA;
  std::string path;
  Inner inner;
  template <class V>
  void Describe(V& v) {
    v(gain, {.name = "gain", .range = Above(0), .unit = "rad/s", .doc = "gain", .alias = "k"});
    v(count, {.name = "count", .range = In(1, 8), .doc = "count"});
    v(mode, {.name = "mode", .doc = "mode"});
    v(path, {.name = "path", .doc = "a path"});
    v.Group("inner", inner);
  }
};

TEST(Fields, StringsAndListsAreFieldsWithTheirChoicesChecked) {
  Outer o;
  EXPECT_EQ(Names<Outer>(), (std::vector<std::string>{"gain", "count", "mode", "path", "inner.device",
                                                      "inner.labels"}));
  std::string error;
  EXPECT_TRUE(CheckRanges(o, &error)) << error;
  SetByName(o, "inner.device", std::string("gpu"));
  EXPECT_FALSE(CheckRanges(o, &error));
  EXPECT_EQ(error, "inner.device must be cpu or cuda, got 'gpu'");
  SetByName(o, "inner.device", std::string("cuda"));
  SetByName(o, "inner.labels", std::string("sky,road"));
  EXPECT_EQ(o.inner.labels, (std::vector<std::string>{"sky", "road"}));
  SetByName(o, "path", std::string("/tmp/x y"));
  EXPECT_EQ(o.path, "/tmp/x y");
  EXPECT_THROW(SetByName(o, "path", 3.0), Error);
  EXPECT_TRUE(CheckRanges(o, &error)) << error;
  SetByName(o, "mode", std::string("b-alias"));
  EXPECT_EQ(o.mode, Mode::kB);
  EXPECT_STREQ(NameOf(o.mode), "b");
}

TEST(Fields, CheckFieldGivesTheRuleWithoutTheName) {
  Outer o;
  o.count = 9;
  std::string error;
  EXPECT_TRUE(CheckField(o, "gain", &error));
  EXPECT_FALSE(CheckField(o, "count", &error));
  EXPECT_EQ(error, "must be in [1, 8], got 9");
  o.inner.device = "tpu";
  EXPECT_FALSE(CheckField(o, "inner.device", &error));
  EXPECT_EQ(error, "must be cpu or cuda, got 'tpu'");
  EXPECT_THROW(CheckField(o, "nope", &error), Error);
}

TEST(Fields, InfosListChoicesAndJsonRoundTripsStringsAndLists) {
  Outer o;
  o.inner.labels = {"a", "b,c"};
  o.path = "p";
  const std::vector<Info> infos = Infos(o);
  ASSERT_EQ(infos.size(), 6u);
  EXPECT_EQ(infos[4].range, "cpu|cuda");
  EXPECT_EQ(infos[4].type, "text");
  EXPECT_EQ(infos[5].type, "list");
  const nlohmann::json j = ToJson(o);
  EXPECT_EQ(j["inner"]["labels"], nlohmann::json::array({"a", "b,c"}));
  Outer back;
  FromJson(j, back);
  EXPECT_EQ(back.inner.labels, o.inner.labels);
  EXPECT_EQ(back.path, "p");
  EXPECT_THROW(FromJson(nlohmann::json{{"path", 1}}, back), Error);
  EXPECT_THROW(FromJson(nlohmann::json{{"inner", {{"labels", {1, 2}}}}}, back), Error);
}

// Unknown keys: refused by default (user input), ignored on request (a file
// written by a newer version); wrong kinds of value are refused either way.
TEST(Fields, FromJsonRefusesOrIgnoresUnknownKeys) {
  const nlohmann::json j = {{"count", 4}, {"later", 1}, {"inner", {{"device", "cuda"}, {"new", true}}}};
  Outer o;
  try {
    FromJson(j, o, "opts");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "opts: unknown option 'inner.new'");
  }
  EXPECT_EQ(o.count, 2);  // a refused JSON changes nothing
  FromJson(j, o, "opts", UnknownKeys::kIgnore);
  EXPECT_EQ(o.count, 4);
  EXPECT_EQ(o.inner.device, "cuda");
  EXPECT_THROW(FromJson(nlohmann::json{{"count", "4"}, {"later", 1}}, o, "opts", UnknownKeys::kIgnore), Error);
}

// A name only records hold (EnumName::choice false, the map's
// "caller-masks"): read from JSON and by name, written back, but no choice:
// left out of the choices and refused by CheckRanges.
enum class Kind { kOwn, kGiven };
constexpr EnumName<Kind> kKindNames[] = {{Kind::kOwn, "own"}, {Kind::kGiven, "given", false}};
constexpr std::span<const EnumName<Kind>> EnumNames(Kind) { return kKindNames; }
struct Recorded {
  Kind kind = Kind::kOwn;
  template <class V>
  void Describe(V& v) {
    v(kind, {.name = "kind", .doc = "whose"});
  }
};

TEST(Fields, ANameOnlyRecordsHoldIsReadAndWrittenButNoChoice) {
  EXPECT_EQ(EnumChoices<Kind>(), "own");
  EXPECT_EQ(Infos(Recorded{})[0].range, "own");
  Recorded r;
  FromJson(nlohmann::json{{"kind", "given"}}, r);
  EXPECT_EQ(r.kind, Kind::kGiven);
  EXPECT_EQ(ToJson(r), (nlohmann::json{{"kind", "given"}}));
  std::string error;
  EXPECT_FALSE(CheckRanges(r, &error));
  EXPECT_EQ(error, "kind must be own, got 'given'");
  EXPECT_FALSE(CheckField(r, "kind", &error));
  EXPECT_EQ(error, "must be own, got 'given'");
  try {
    ParseEnum<Kind>("theirs", "--kind");
    ADD_FAILURE() << "theirs accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--kind: own, got 'theirs'");  // the choices only
  }
}

}  // namespace
}  // namespace robohop::fields
