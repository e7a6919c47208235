#include "robohop/graph/graph_options.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"

namespace robohop {
namespace {

TEST(GraphOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(GraphOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(GraphOptions{}.IsValid(nullptr));
}

TEST(GraphOptions, RejectsBadWindow) {
  GraphOptions o;
  o.inter_window = 0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("inter_window"), std::string::npos) << error;
}

TEST(GraphOptions, RejectsBadThreshold) {
  for (float t : {-1.5f, 1.01f, std::numeric_limits<float>::quiet_NaN()}) {
    GraphOptions o;
    o.inter_threshold = t;
    std::string error;
    EXPECT_FALSE(o.IsValid(&error)) << t;
    EXPECT_NE(error.find("inter_threshold"), std::string::npos) << error;
  }
  GraphOptions edge_values;
  edge_values.inter_threshold = -1.f;
  EXPECT_TRUE(edge_values.IsValid(nullptr));
  edge_values.inter_threshold = 1.f;
  EXPECT_TRUE(edge_values.IsValid(nullptr));
}

TEST(IntraMode, NamesRoundTrip) {
  for (IntraMode m : {IntraMode::kDelaunay, IntraMode::kComplete})
    EXPECT_EQ(ParseIntraMode(IntraModeName(m)), m);
  EXPECT_EQ(ParseIntraMode("intra-dt"), IntraMode::kDelaunay);
  EXPECT_EQ(ParseIntraMode("Intra-All"), IntraMode::kComplete);
  EXPECT_THROW(ParseIntraMode("voronoi"), Error);
  try {
    ParseIntraMode("voronoi");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("voronoi"), std::string::npos);
  }
}

}  // namespace
}  // namespace robohop
