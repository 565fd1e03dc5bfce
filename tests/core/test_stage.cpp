// The stage facilities every method shares: the stop token and the angle bound.
#include "quality/angle_bounds.h"
#include "remesh/stage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace nonobtuse {
namespace {

TEST(StopToken, DefaultNeverStops) {
  const StopToken stop;
  EXPECT_FALSE(stop.expired());
  EXPECT_FALSE(stop.has_progress());
  EXPECT_NO_THROW(stop.checkpoint(0.5, "anything"));
  EXPECT_EQ(stop.time_budget_s(), 0);
}

TEST(StopToken, PartsMapProgressOntoTheirSlice) {
  std::vector<double> seen;
  const StopToken stop([&](double f, std::string_view) {
    seen.push_back(f);
    return true;
  });
  const StopToken second_half = stop.part(0.5, 1.0);
  const StopToken inner = second_half.part(0.5, 1.0);  // [0.75, 1] of the whole
  stop.checkpoint(0.25, "a");
  second_half.checkpoint(0.0, "b");
  second_half.checkpoint(0.5, "b");
  inner.checkpoint(0.0, "c");
  inner.checkpoint(1.0, "c");
  EXPECT_EQ(seen, (std::vector<double>{0.25, 0.5, 0.75, 0.75, 1.0}));
}

TEST(StopToken, CancellingThrowsAtTheNextCheckpoint) {
  int calls = 0;
  const StopToken stop([&](double, std::string_view stage) {
    ++calls;
    return stage != "stop here";
  });
  EXPECT_NO_THROW(stop.checkpoint(0.1, "go on"));
  EXPECT_THROW(stop.part(0.2, 0.4).checkpoint(0.5, "stop here"), Cancelled);
  EXPECT_EQ(calls, 2);
  EXPECT_FALSE(stop.expired());  // cancelling is not running out of time
}

TEST(StopToken, BudgetExpiresAndPartsShareTheDeadline) {
  const StopToken stop({}, 0.02);
  const StopToken part = stop.part(0, 0.5);
  EXPECT_FALSE(stop.expired());
  EXPECT_DOUBLE_EQ(part.time_budget_s(), 0.02);
  std::this_thread::sleep_for(std::chrono::milliseconds(40));
  EXPECT_TRUE(stop.expired());
  EXPECT_TRUE(part.expired());
  EXPECT_GE(stop.elapsed_s(), 0.02);
  EXPECT_NO_THROW(stop.checkpoint(1, "late"));  // running out of time is not cancelling
}

TEST(AngleBounds, RangesAreCheckedOnce) {
  EXPECT_NO_THROW(validate(AngleBounds{}));
  EXPECT_NO_THROW(validate(AngleBounds{.min_angle_deg = 0, .max_angle_deg = 180}));
  EXPECT_NO_THROW(validate(AngleBounds{.min_angle_deg = 60, .max_angle_deg = 60}));
  for (const AngleBounds bad :
       {AngleBounds{.min_angle_deg = -1}, AngleBounds{.min_angle_deg = 61},
        AngleBounds{.min_angle_deg = std::nan("")}, AngleBounds{.max_angle_deg = 59.9},
        AngleBounds{.max_angle_deg = 181}, AngleBounds{.max_angle_deg = std::nan("")}}) {
    EXPECT_THROW(validate(bad), std::invalid_argument)
        << bad.min_angle_deg << " " << bad.max_angle_deg;
  }
  try {
    validate(AngleBounds{.max_angle_deg = 200});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max angle"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nonobtuse
