// The stray-row test against a profile whose true line is known: a line of light that moves
// up to kStrayMaxStepPx per row (a stone's flank) and has hidden stretches, with stray
// centres (the extractor's pick on rows where the line is hidden: scattered over the
// window) put on some rows. Every stray centre must be dropped and every true one kept.
#include "core/measure/stray_rows.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace roughscan::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(StrayRowsTest, DropsScatteredCentresAndKeepsTheLineAcrossFlanksAndGaps) {
  // The true line over 240 rows: flat stretches, flanks of 1.7 px/row, hidden stretches of
  // 1-6 rows (NaN), and stray centres on hidden rows and beside the line (runs up to 6).
  const int n = 240;
  std::mt19937 rng(24);
  std::uniform_real_distribution<double> anywhere(100.0, 220.0);
  std::vector<double> truth(n), col(n);
  std::vector<bool> stray(n, false);
  double c = 160.0;
  for (int i = 0; i < n; ++i) {
    const int phase = (i / 20) % 4;
    c += phase == 1 ? 1.7 : phase == 3 ? -1.7 : 0.0;  // rising and falling flanks
    truth[i] = c + 0.3 * std::sin(0.7 * i);
  }
  col = truth;
  std::vector<bool> hidden(n, false);
  for (int i : {30, 31, 32, 90, 150, 151, 152, 153, 154, 155, 200}) col[i] = kNaN, hidden[i] = true;
  for (int i : {31, 90, 153, 201}) {
    // Lone strays anywhere in the window, 10+ px off the line.
    double s = anywhere(rng);
    while (std::abs(s - truth[i]) < 10.0) s = anywhere(rng);
    col[i] = s, stray[i] = true;
  }
  // A run of 6 strays, scattered by more than the step from row to row (as the extractor's
  // picks on a hidden stretch are: rough paper in shade, 143, 123, 195, 141, 189, 130 px).
  const double run_offset_px[] = {15.0, -20.0, 30.0, -12.0, 25.0, -18.0};
  for (int k = 0; k < 6; ++k)
    col[107 + k] = truth[107 + k] + run_offset_px[k], stray[107 + k] = true;
  std::vector<float> confidence(n, 0.9f);
  std::vector<double> scratch(n);
  const int dropped = DropStrayRows(kStrayMaxGapRows, kStrayMaxStepPx, col, confidence, scratch);
  int strays = 0;
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE(i);
    if (stray[i]) {
      ++strays;
      EXPECT_TRUE(std::isnan(col[i]));
      EXPECT_EQ(confidence[i], 0.0f);
    } else if (!hidden[i]) {
      EXPECT_EQ(col[i], truth[i]);
      EXPECT_EQ(confidence[i], 0.9f);
    }
  }
  EXPECT_EQ(dropped, strays);
  // The true rows kept: all but the hidden ones (each true row here has a true neighbour
  // within the gap on one side at least).
  int kept = 0;
  for (int i = 0; i < n; ++i) kept += std::isfinite(col[i]) ? 1 : 0;
  EXPECT_EQ(kept, n - 11 - strays + 3);  // 3 strays sit on hidden rows (31, 90, 153)
}

TEST(StrayRowsTest, AFlankSteeperThanTheStepOrALoneCentreIsDropped) {
  // The limits of the rule, as documented: a jump of more than max_step_px per row between
  // two otherwise isolated centres, and a centre with no other within max_gap_rows.
  std::vector<double> col = {kNaN, 150.0, kNaN, kNaN, kNaN, kNaN, 170.0, 172.5, kNaN, 160.0};
  std::vector<float> confidence(col.size(), 1.0f);
  std::vector<double> scratch(col.size());
  EXPECT_EQ(DropStrayRows(3, 2.0, col, confidence, scratch), 4);
  for (double c : col) EXPECT_TRUE(std::isnan(c));
  // Within the step per row of gap, the same pair is kept: 2.5 px over 1 row at 2.5 px/row.
  std::vector<double> pair = {170.0, 172.5};
  std::vector<float> pc(2, 1.0f);
  EXPECT_EQ(DropStrayRows(3, 2.5, pair, pc, scratch), 0);
  // Across a gap of 2 rows, 4 px is within 2 px/row.
  std::vector<double> gap = {170.0, kNaN, 174.0};
  std::vector<float> gc(3, 1.0f);
  EXPECT_EQ(DropStrayRows(3, 2.0, gap, gc, scratch), 0);
}

}  // namespace
}  // namespace roughscan::core
