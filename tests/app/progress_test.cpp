// The progress display's text: bar, counts, rate and ETA from the mean rate so far.
#include "app/progress.hpp"

#include <gtest/gtest.h>

namespace roughscan::app {
namespace {

TEST(ProgressTest, PlainLineHasCountsRateAndEta) {
  // 25 of 100 frames in 5 s: 5 frames/s, 75 left -> 15 s.
  EXPECT_EQ(Progress::Line("run q", 25, 100, "frames", 5.0, false),
            "run q: 25/100 frames ( 25%), 5.0 frames/s, ETA 15 s");
  EXPECT_EQ(Progress::Line("run q", 100, 100, "frames", 20.0, false),
            "run q: 100/100 frames (100%), 5.0 frames/s, ETA 0 s");
}

TEST(ProgressTest, BarFillsWithTheFraction) {
  EXPECT_EQ(Progress::Line("s", 1, 2, "runs", 60.0, true),
            "s [###############...............] 1/2 runs ( 50%), 0.0 runs/s, ETA 1 min 00 s");
}

}  // namespace
}  // namespace roughscan::app
