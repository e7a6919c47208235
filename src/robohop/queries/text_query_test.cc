#include "robohop/queries/text_query.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/queries/fake_text_encoder.h"

namespace robohop {
namespace {

using testing::Ids;

TopologicalMap FourNodes() {
  return testing::MapWithClip({2, 2}, {{1, 0}, {0, 1}, {0.6f, 0.8f}, {1.2f, 1.6f}});
}

TEST(RankNodes, ExactOrderTiesByIdAndClamp) {
  const TopologicalMap map = FourNodes();
  Vector q(2);
  q << 2, 0;  // not normalized: cosine all the same
  const auto all = RankNodes(map, q, 10);
  EXPECT_EQ(Ids(all), (std::vector<std::uint32_t>{0, 2, 3, 1}));
  EXPECT_NEAR(all[0].score, 1.f, 1e-6f);
  EXPECT_NEAR(all[1].score, 0.6f, 1e-6f);
  EXPECT_NEAR(all[2].score, 0.6f, 1e-6f);  // unnormalized row, same cosine
  EXPECT_NEAR(all[3].score, 0.f, 1e-6f);
  EXPECT_EQ(Ids(RankNodes(map, q, 2)), (std::vector<std::uint32_t>{0, 2}));
  EXPECT_TRUE(RankNodes(map, q, 0).empty());
  Vector q2(2);
  q2 << 0, 1;
  EXPECT_EQ(Ids(RankNodes(map, q2, 3)), (std::vector<std::uint32_t>{1, 2, 3}));
}

TEST(RankNodes, ExcludeMaskRespected) {
  const TopologicalMap map = FourNodes();
  Vector q(2);
  q << 1, 0;
  const std::vector<bool> exclude{true, false, true, false};
  EXPECT_EQ(Ids(RankNodes(map, q, 10, &exclude)), (std::vector<std::uint32_t>{3, 1}));
  const std::vector<bool> wrong_size{true};
  EXPECT_THROW(RankNodes(map, q, 1, &wrong_size), Error);
}

TEST(RankNodes, MissingClipAndDimensionErrors) {
  TopologicalMap map = FourNodes();
  Vector q3(3);
  q3 << 1, 0, 0;
  try {
    RankNodes(map, q3, 1);
    FAIL() << "no throw";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("(3)"), std::string::npos) << m;
    EXPECT_NE(m.find("(2)"), std::string::npos) << m;
  }
  Vector q(2);
  q << 1, 0;
  EXPECT_THROW(RankNodes(map, q, -1), Error);
  map.clip.reset();
  try {
    RankNodes(map, q, 1);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "the map has no CLIP vectors (build it with a CLIP describer)");
  }
}

TEST(RankNodes, EmptyMap) {
  TopologicalMap map;
  map.clip = Matrix(0, 2);
  Vector q(2);
  q << 1, 0;
  EXPECT_TRUE(RankNodes(map, q, 3).empty());
}

}  // namespace
}  // namespace robohop
