#include "robohop/core/fields.h"

#include <cstdint>
#include <optional>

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

// Lists of numbers, flags, enums and optional numbers (issue 25): each item
// checked by the field's range, as text a comma list (with the field's
// "every" word and integer spans), JSON arrays, listed with the items' rule.
struct Lists {
  std::vector<int> layers{0, 1, 2};
  std::vector<std::uint32_t> seeds{1, 2};
  std::vector<double> gains;
  std::vector<Mode> modes{Mode::kA, Mode::kB};
  std::vector<Mode> plain{Mode::kA};
  std::vector<bool> inter{false, true};
  std::vector<std::optional<float>> thetas;
  template <class V>
  void Describe(V& v) {
    v(layers, {.name = "layers", .range = In(0, 8), .doc = "layers"});
    v(seeds, {.name = "seeds", .doc = "seeds", .spans = true});
    v(gains, {.name = "gains", .range = Above(0), .unit = "rad/s", .doc = "gains"});
    v(modes, {.name = "modes", .doc = "modes", .every = "both"});
    v(plain, {.name = "plain", .doc = "modes without an every word"});
    v(inter, {.name = "inter", .doc = "inter edges", .every = "both"});
    v(thetas, {.name = "thetas", .range = In(-1, 1), .doc = "thresholds"});
  }
};

TEST(Fields, ListsOfNumbersFlagsAndEnumsAreCheckedItemByItem) {
  Lists o;
  std::string error;
  EXPECT_TRUE(CheckRanges(o, &error)) << error;
  // Text: comma lists; spans A-B where declared; the every word; enum and
  // flag lists are sets (each value once, first given first).
  SetByName(o, "layers", std::string("2,0"));
  EXPECT_EQ(o.layers, (std::vector<int>{2, 0}));
  SetByName(o, "seeds", std::string("1-3,7,9-10"));
  EXPECT_EQ(o.seeds, (std::vector<std::uint32_t>{1, 2, 3, 7, 9, 10}));
  EXPECT_THROW(SetByName(o, "seeds", std::string("5-1")), Error);
  EXPECT_THROW(SetByName(o, "seeds", std::string("-1")), Error);  // a uint32
  EXPECT_THROW(SetByName(o, "layers", std::string("1-2")), Error);  // no spans declared
  EXPECT_THROW(SetByName(o, "layers", std::string("0x1")), Error);  // decimal only
  EXPECT_THROW(SetByName(o, "layers", std::string("1,,2")), Error);
  EXPECT_EQ(o.seeds, (std::vector<std::uint32_t>{1, 2, 3, 7, 9, 10}));  // a refused value changes nothing
  SetByName(o, "modes", std::string("b,a,b"));
  EXPECT_EQ(o.modes, (std::vector<Mode>{Mode::kB, Mode::kA}));
  SetByName(o, "modes", std::string("both"));
  EXPECT_EQ(o.modes, (std::vector<Mode>{Mode::kA, Mode::kB}));
  EXPECT_THROW(SetByName(o, "plain", std::string("both")), Error);
  SetByName(o, "inter", std::string("on"));
  EXPECT_EQ(o.inter, (std::vector<bool>{true}));
  SetByName(o, "inter", std::string("both"));
  EXPECT_EQ(o.inter, (std::vector<bool>{false, true}));
  SetByName(o, "thetas", std::string("none,0.9,off"));
  ASSERT_EQ(o.thetas.size(), 3u);
  EXPECT_FALSE(o.thetas[0].has_value());
  EXPECT_FLOAT_EQ(o.thetas[1].value_or(0), 0.9f);
  EXPECT_FALSE(o.thetas[2].has_value());
  SetByName(o, "gains", std::string(""));
  EXPECT_TRUE(o.gains.empty());
  EXPECT_THROW(SetByName(o, "layers", 1.0), Error);  // a list is expected
  // Ranges: each item, named by the field, the item given.
  o.layers = {0, 9};
  EXPECT_FALSE(CheckRanges(o, &error));
  EXPECT_EQ(error, "layers must be in [0, 8], got 9");
  EXPECT_FALSE(CheckField(o, "layers", &error));
  EXPECT_EQ(error, "must be in [0, 8], got 9");
  o.layers = {1};
  o.gains = {1.5, 0};
  EXPECT_FALSE(CheckRanges(o, &error));
  EXPECT_EQ(error, "gains must be > 0, got 0");
  o.gains = {1.5};
  o.thetas = {std::nullopt, 1.5f};
  EXPECT_FALSE(CheckRanges(o, &error));
  EXPECT_EQ(error, "thetas must be in [-1, 1], got 1.5");
  o.thetas = {std::nullopt, 0.5f};
  EXPECT_TRUE(CheckRanges(o, &error)) << error;
  // Text, listing and JSON.
  EXPECT_EQ(ValueText(o.thetas), "none,0.5");
  EXPECT_EQ(ValueText(o.modes), "a,b");
  const std::vector<Info> infos = Infos(o);
  EXPECT_EQ(infos[0].type, "list of int");
  EXPECT_EQ(infos[0].range, "[0, 8]");
  EXPECT_EQ(infos[0].default_value, "1");
  EXPECT_EQ(infos[3].type, "list of " + EnumChoices<Mode>());
  EXPECT_EQ(infos[3].range, EnumChoices<Mode>() + "|both");
  EXPECT_EQ(infos[5].range, "false|true|both");
  EXPECT_EQ(infos[6].type, "list of real or none");
  const nlohmann::json j = ToJson(o);
  EXPECT_EQ(j["modes"], nlohmann::json::array({"a", "b"}));
  EXPECT_EQ(j["inter"], nlohmann::json::array({false, true}));
  EXPECT_TRUE(j["thetas"][0].is_null());
  EXPECT_EQ(j["seeds"], nlohmann::json::array({1, 2, 3, 7, 9, 10}));
  Lists back;
  FromJson(j, back);
  EXPECT_EQ(ToJson(back), j);
  EXPECT_EQ(back.thetas, o.thetas);
  EXPECT_THROW(FromJson(nlohmann::json{{"layers", 3}}, back), Error);           // not a list
  EXPECT_THROW(FromJson(nlohmann::json{{"modes", {"a", "c"}}}, back), Error);   // not a name
  EXPECT_THROW(FromJson(nlohmann::json{{"seeds", {1, -2}}}, back), Error);      // not a uint32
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
