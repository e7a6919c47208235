#include <gtest/gtest.h>

#include "robohop/queries/relational.h"

namespace robohop {
namespace {

struct Case {
  const char* sentence;
  const char* target;
  const char* reference;
};

TEST(ParseRelational, CommonPhrasings) {
  const Case cases[] = {
      {"the closest chair to the door", "chair", "door"},
      {"nearest sofa to the TV", "sofa", "tv"},
      {"Nearest table to the window.", "table", "window"},
      {"cup next to the sink", "cup", "sink"},
      {"plant near the window", "plant", "window"},
      {"lamp beside bed", "lamp", "bed"},
      {"the bin by the door", "bin", "door"},
      {"chair close to the table", "chair", "table"},
      {"find an apple near the fridge", "apple", "fridge"},
      {"locate the closest available seat to the coffee shop", "available seat", "coffee shop"},
      {"Locate the closest available seat to the coffee shop!", "available seat", "coffee shop"},
      {"the bench in front of the building", "bench", "building"},
      {"the bike behind the car", "bike", "car"},
      {"the cup on the table", "cup", "table"},
      {"the book on top of the shelf", "book", "shelf"},
      {"go to the chair next to the fireplace", "chair", "fireplace"},
      {"take me to the desk near the window?", "desk", "window"},
      {"show me the towel beside the shower", "towel", "shower"},
      {"Where is the remote near the sofa?", "remote", "sofa"},
      {"the chair closest to the door", "chair", "door"},
      {"the mug that is next to the kettle", "mug", "kettle"},
      {"please find me a pillow on the couch", "pillow", "couch"},
      {"the closest chair next to the red door", "chair", "red door"},
      {"the rug under the table", "rug", "table"},
      {"the painting above the fireplace", "painting", "fireplace"},
      {"the kiosk across from the coffee shop", "kiosk", "coffee shop"},
      {"  the   stool ,  near the   bar.  ", "stool", "bar"},
  };
  for (const Case& c : cases) {
    const auto q = ParseRelational(c.sentence);
    ASSERT_TRUE(q.has_value()) << c.sentence;
    EXPECT_EQ(q->target, c.target) << c.sentence;
    EXPECT_EQ(q->reference, c.reference) << c.sentence;
  }
}

TEST(ParseRelational, NoRelation) {
  for (const char* s : {"sofa", "the sofa", "find a chair", "go to the kitchen", "",
                        "   ", "?", "next to the door", "the chair near", "the nearest chair",
                        "where is the remote", "take me to the coffee shop"})
    EXPECT_FALSE(ParseRelational(s).has_value()) << "'" << s << "'";
}

}  // namespace
}  // namespace robohop
