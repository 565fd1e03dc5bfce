// How the local method compares two scores of a patch (remesh/local/star_placement.h): θmax
// first, also when the patch is folded where it stands.
#include "remesh/local/star_placement.h"

#include <gtest/gtest.h>

namespace nonobtuse::local {
namespace {

// A fan folded where it stands (invalid) used to lose to any valid placement, so a move that
// unfolded it could take its faces far over θmax: the beetle's thin parts went from none over
// 90° to faces of 103° and 111° in the rounds after the fallback had met θmax.
TEST(StarScore, AFoldedFanIsNotUnfoldedAtTheCostOfThetaMax) {
  Score folded;
  folded.add({0.2, 0.1});  // its faces' angles as they are: none over θmax
  folded.valid = false;
  Score over;
  over.add({0.3, -0.2});
  EXPECT_FALSE(better(over, folded));
  Score inside;
  inside.add({0.01, 0.05});
  EXPECT_TRUE(better(inside, folded));  // unfolding still wins when θmax holds

  // From a folded fan already over θmax, the way out may not go further over.
  Score folded_over;
  folded_over.add({0.2, -0.1});
  folded_over.valid = false;
  Score less_over, more_over;
  less_over.add({0.2, -0.05});
  more_over.add({0.2, -0.15});
  EXPECT_TRUE(better(less_over, folded_over));
  EXPECT_FALSE(better(more_over, folded_over));
}

}  // namespace
}  // namespace nonobtuse::local
