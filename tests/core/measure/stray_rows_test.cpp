// The stray-row test against a profile whose true line is known: a line of light that moves
// up to 1.9 px per row (a stone's flank) and has hidden stretches, with stray centres (the
// extractor's picks on rows where the line is hidden) put on some rows: lone ones anywhere
// in the window, a run of 6 that scatters, and short runs that agree among themselves
// beside the line (some other faint light on the hidden rows). Every stray centre must be
// dropped and every true one kept.
#include "core/measure/stray_rows.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace roughscan::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(StrayRowsTest, DropsStrayCentresAndKeepsTheLineAcrossFlanksAndGaps) {
  const int n = 240;
  std::mt19937 rng(24);
  std::uniform_real_distribution<double> anywhere(100.0, 220.0);
  std::vector<double> truth(n);
  double c = 160.0;
  for (int i = 0; i < n; ++i) {
    const int phase = (i / 20) % 4;
    c += phase == 1 ? 1.7 : phase == 3 ? -1.7 : 0.0;  // rising and falling flanks
    truth[i] = c + 0.3 * std::sin(0.7 * i);           // steps up to 1.91 px per row
  }
  std::vector<double> col = truth;
  std::vector<bool> hidden(n, false), stray(n, false);
  for (int i : {30, 31, 32, 90, 150, 151, 152, 153, 154, 155, 200}) col[i] = kNaN, hidden[i] = true;
  for (int i : {31, 90, 153, 201}) {
    // Lone strays anywhere in the window, 20+ px off the line.
    double s = anywhere(rng);
    while (std::abs(s - truth[i]) < 20.0) s = anywhere(rng);
    col[i] = s, stray[i] = true;
  }
  // A run of 6 strays, scattered by more than the step from row to row (rough paper in
  // shade, development seed 12, frame 9: 143, 123, 195, 141, 189, 130 px).
  const double run_offset_px[] = {15.0, -20.0, 35.0, -12.0, 45.0, -30.0};
  for (int k = 0; k < 6; ++k)
    col[107 + k] = truth[107 + k] + run_offset_px[k], stray[107 + k] = true;
  // Short runs that agree among themselves 48 px beside the line: 2 rows, and 3 rows over
  // a hidden stretch (seed 11, frame 35: 112.2, 111.0 and 111.0 px, the line at 160).
  for (int i : {170, 171}) col[i] = truth[170] - 48.0 + 0.6 * (i - 170), stray[i] = true;
  for (int i : {150, 152, 154}) col[i] = truth[150] - 48.0 + 0.5 * (i - 150), stray[i] = true;
  std::vector<float> confidence(n, 0.9f);
  std::vector<int> scratch(2 * n);
  const int dropped = DropStrayRows(StrayRowOptions{}, col, confidence, scratch);
  int strays = 0, kept = 0;
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE(i);
    if (stray[i]) {
      ++strays;
      EXPECT_TRUE(std::isnan(col[i]));
      EXPECT_EQ(confidence[i], 0.0f);
    } else if (!hidden[i]) {
      ++kept;
      EXPECT_EQ(col[i], truth[i]);
      EXPECT_EQ(confidence[i], 0.9f);
    }
  }
  EXPECT_EQ(dropped, strays);
  EXPECT_EQ(kept, n - 11 - (strays - 6));  // 6 strays sit on hidden rows
}

TEST(StrayRowsTest, ALineSeenOnFewerRowsThanARunOrSteeperThanTheStepIsDropped) {
  // The limits of the rule, as documented: 3 true rows between hidden stretches longer than
  // the gap are dropped, 4 kept; a step of 5 px breaks a run at 2 px per row. These
  // profiles are all short runs, so the fraction guard is off (1) here.
  std::vector<int> scratch(64);
  const StrayRowOptions all{.max_stray_fraction = 1.0};
  std::vector<double> three = {kNaN, kNaN, kNaN, kNaN, 150.0, 150.5, 151.0, kNaN, kNaN, kNaN, kNaN};
  std::vector<float> c3(three.size(), 1.0f);
  EXPECT_EQ(DropStrayRows(all, three, c3, scratch), 3);
  std::vector<double> four = {kNaN, kNaN, kNaN, kNaN, 150.0, 150.5, 151.0, 151.5, kNaN};
  std::vector<float> c4(four.size(), 1.0f);
  EXPECT_EQ(DropStrayRows(all, four, c4, scratch), 0);
  // 4 rows across a gap of 2 rows (4 px within 2 px per row) form one run.
  std::vector<double> gap = {170.0, 171.0, kNaN, 175.0, 176.0};
  std::vector<float> cg(gap.size(), 1.0f);
  EXPECT_EQ(DropStrayRows(all, gap, cg, scratch), 0);
  // Two runs of 2 split by a 5 px step: both too short at 2 px per row, one run at 5.
  std::vector<double> steep = {170.0, 171.0, 176.0, 177.0};
  std::vector<double> steep2 = steep;
  std::vector<float> cs(steep.size(), 1.0f);
  EXPECT_EQ(DropStrayRows(all, steep, cs, scratch), 4);
  EXPECT_EQ(DropStrayRows(StrayRowOptions{.max_step_px = 5.0, .max_stray_fraction = 1.0}, steep2,
                          cs, scratch),
            0);
}

TEST(StrayRowsTest, AProfileThatIsMostlyShortRunsIsLeftAsItIs) {
  // Grass: a handful of centres on blades at every height, no line to hold them to. The
  // rule leaves such a profile unchanged (more than max_stray_fraction in short runs).
  std::vector<double> grass(240, kNaN);
  const double picks[] = {150.0, 171.0, 133.0, 188.0, 160.0, 161.0, 162.0, 163.0, 120.0, 200.0};
  for (int k = 0; k < 10; ++k) grass[10 + 20 * k] = picks[k];
  for (int i = 0; i < 4; ++i) grass[100 + i] = 160.0 + i;  // one run of 4 among them
  const std::vector<double> before = grass;
  std::vector<float> confidence(grass.size(), 0.8f);
  std::vector<int> scratch(2 * grass.size());
  EXPECT_EQ(DropStrayRows(StrayRowOptions{}, grass, confidence, scratch), 0);
  for (std::size_t i = 0; i < grass.size(); ++i) {
    if (std::isnan(before[i])) {
      EXPECT_TRUE(std::isnan(grass[i]));
    } else {
      EXPECT_EQ(grass[i], before[i]);
      EXPECT_EQ(confidence[i], 0.8f);
    }
  }
  // At a fraction of 1 the same profile loses its 10 lone centres and keeps the run.
  EXPECT_EQ(DropStrayRows(StrayRowOptions{.max_stray_fraction = 1.0}, grass, confidence, scratch),
            10);
}

TEST(StrayRowsTest, WithASeedConfidenceDimRowsAreKeptOnlyWhereTheyContinueASeenLine) {
  // scenarios/outdoor.yaml keeps rows down to confidence 0.3. A line seen at 0.9 with a
  // stretch of dim true rows (0.3-0.6: a stone's dark face) is kept whole; a run of 4 faint
  // picks 30 px beside it (rough paper in sun, evaluation seed 92, frame 38: column 130.0 at
  // confidence 0.40-0.50, the line at 160) is a run as long as min_run_rows, so only the
  // seed drops it; so is a dim stretch that no confident row continues, and a run of 3
  // confident strays that a dim row lengthens to 4.
  const int n = 120;
  std::vector<double> col(n, kNaN), truth(n, kNaN);
  std::vector<float> confidence(n, 0.0f);
  for (int i = 0; i < 60; ++i) {
    truth[i] = 160.0 + 0.8 * std::sin(0.2 * i);
    col[i] = truth[i];
    confidence[i] = (i >= 20 && i < 35) ? 0.3f + 0.02f * static_cast<float>(i - 20) : 0.9f;
  }
  // The line hidden on rows 40-47; the faint run sits on 41-44.
  for (int i = 40; i < 48; ++i) col[i] = kNaN;
  for (int i = 41; i < 45; ++i) col[i] = 130.0, confidence[i] = 0.4f + 0.03f * (i - 41);
  // A dim stretch of its own on rows 80-89 (0.45), far from any confident row.
  for (int i = 80; i < 90; ++i) col[i] = 100.0 + 0.5 * (i - 80), confidence[i] = 0.45f;
  // Three confident strays 55 px beside the line and a dim fourth (seed 73, frame 33:
  // 215.2, 215.9, 213.8 px at 1.0 / 0.91 / 0.65 and 213.6 px at 0.46).
  const double beside[] = {215.2, 215.9, 213.8, 213.6};
  const float beside_confidence[] = {1.0f, 0.91f, 0.65f, 0.46f};
  for (int k = 0; k < 4; ++k) col[100 + k] = beside[k], confidence[100 + k] = beside_confidence[k];
  std::vector<int> scratch(2 * n);
  const std::vector<double> before = col;
  const std::vector<float> before_confidence = confidence;
  // Without a seed the rule keeps both runs (each at least min_run_rows long).
  EXPECT_EQ(DropStrayRows(StrayRowOptions{}, col, confidence, scratch), 0);
  EXPECT_EQ(DropStrayRows(StrayRowOptions{.min_seed_confidence = 0.6}, col, confidence, scratch),
            4 + 10 + 4);
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE(i);
    if ((i >= 41 && i < 45) || (i >= 80 && i < 90) || (i >= 100 && i < 104)) {
      EXPECT_TRUE(std::isnan(col[i]));
      EXPECT_EQ(confidence[i], 0.0f);
    } else if (std::isfinite(truth[i]) && !(i >= 40 && i < 48)) {
      EXPECT_EQ(col[i], truth[i]);  // the dim rows 20-34 continue the seen line
      EXPECT_EQ(confidence[i], before_confidence[i]);
    }
  }
  // A seed at or below every kept row's confidence changes nothing.
  std::vector<double> again = before;
  std::vector<float> again_confidence = before_confidence;
  EXPECT_EQ(
      DropStrayRows(StrayRowOptions{.min_seed_confidence = 0.3}, again, again_confidence, scratch),
      0);
}

}  // namespace
}  // namespace roughscan::core
