// Scoring against ground truth: row detection and height error, the true running
// average, paired run averages, medians — each against values worked out by hand.
#include "eval/scoring.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace roughscan::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(ScoringTest, RowsVisibleDetectedAndHeightError) {
  // Five image rows; row 3 is occluded, row 4 has no estimate; row 5's line of light
  // misses the ground (no true lateral position).
  sim::StripeTruth truth;
  truth.lateral_m = {0.01, 0.0, -0.01, -0.02, -0.03, kNaN};
  truth.visible = {1, 1, 1, 0, 1, 0};
  truth.col_px = {100, 101, 102, kNaN, 104, kNaN};
  truth.height_m = {0.001, 0.002, 0.003, kNaN, 0.005, kNaN};
  core::Profile estimate;
  estimate.row = {0, 1, 2, 3, 4, 5};
  estimate.col_px = {100.5, 104.0, 102.0, 50.0, kNaN, kNaN};  // row 1 is 3 px off: not detected
  estimate.height_m = {0.0012, 0.0050, 0.0030, 0.02, kNaN, kNaN};
  const RowScore s = ScoreRows(estimate, truth);
  EXPECT_EQ(s.ground_rows, 5);           // the hidden row 3 counts, the row off the ground does not
  EXPECT_EQ(s.ground_rows_measured, 4);  // rows 0-3 have a height (row 3's is wrong)
  EXPECT_EQ(s.visible, 4);
  EXPECT_EQ(s.detected, 2);
  EXPECT_EQ(s.compared, 3);
  EXPECT_NEAR(s.sum_sq_height_error_m2, 0.0002 * 0.0002 + 0.003 * 0.003, 1e-15);
}

TEST(ScoringTest, RunAveragesArePairedAndCountNoMeasurementFrames) {
  Scorer scorer({0.02, 0.1}, 2);
  core::FrameResult none;  // the first frame: no measurement
  none.has_measurement = false;
  scorer.Add(none, 0, 0.0, 0.0, {}, {}, true, 0.0, "dirt", 0.2, 5.0);
  core::FrameResult m;
  m.has_measurement = true;
  m.instant_variance_m2 = {4e-6, 9e-6};
  m.average_variance_m2 = {4e-6, 9e-6};
  const double t1[] = {1e-6, 4e-6};
  RowScore rows{10, 9, 10, 10 * 1e-8};
  scorer.Add(m, 1, 0.1, 0.01, t1, rows, true, 1.5, "dirt", 0.4, 7.0);
  m.instant_variance_m2 = {16e-6, 1e-6};
  const double t2[] = {9e-6, kNaN};  // truth missing at 100 mm: this frame is not paired there
  scorer.Add(m, 2, 0.2, 0.02, t2, rows, true, 1.5, "dirt", 0.3, 6.0);
  const RunScores r = scorer.Finish();
  EXPECT_EQ(r.frames, 3);
  EXPECT_EQ(r.measured_frames, 2);
  EXPECT_EQ(r.no_measurement_frames, 1);
  EXPECT_EQ(r.paired_frames, (std::vector<int>{2, 1}));
  EXPECT_NEAR(r.estimated_std_m[0], std::sqrt(10e-6), 1e-15);
  EXPECT_NEAR(r.true_std_m[0], std::sqrt(5e-6), 1e-15);
  EXPECT_NEAR(r.paired_relative_error[0], std::sqrt(2.0) - 1, 1e-12);
  EXPECT_TRUE(std::isnan(r.relative_error[0]));  // no ground truth was given
  EXPECT_NEAR(r.estimated_std_m[1], 3e-3, 1e-15);
  EXPECT_NEAR(r.true_std_m[1], 2e-3, 1e-15);
  EXPECT_NEAR(r.height_rmse_m, 1e-4, 1e-15);
  EXPECT_NEAR(r.detected_fraction, 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(r.core_ms_median, 0.3);
  EXPECT_DOUBLE_EQ(r.render_ms_median, 6.0);
  // The true running average over K = 2 measured frames.
  const auto& last = scorer.frames().back();
  EXPECT_NEAR(last.true_avg_variance_m2[0], 5e-6, 1e-18);
  EXPECT_NEAR(last.true_avg_variance_m2[1], 4e-6, 1e-18);
  EXPECT_TRUE(std::isnan(scorer.frames().front().est_variance_m2[0]));
}

// The occlusion correction: the headline sigma times 1 + gain f, f the fraction of the
// measured profiles' rows without a height (a frame opening a differencing chain, or one
// without a measurement, has no stripe and is not counted); gain 0 leaves it as it is.
TEST(ScoringTest, OcclusionGainScalesTheHeadlineByTheMissingRows) {
  for (const double gain : {0.0, 2.0}) {
    SCOPED_TRACE(gain);
    Scorer scorer({0.02}, 2);
    scorer.SetOcclusionGain(gain);
    core::FrameResult m;
    m.has_measurement = true;
    m.instant_variance_m2 = {4e-6};
    m.average_variance_m2 = {4e-6};
    m.profiles.resize(2);
    m.profiles[0].height_m = {0.001, kNaN, 0.002, 0.0, 0.001};  // 1 of 5 missing
    m.profiles[1].height_m = {kNaN, 0.001, 0.002, 0.0, kNaN};   // 2 of 5 missing
    const double paired[] = {4e-6}, ground[] = {6.25e-6};
    scorer.Add(m, 0, 0.0, 0.0, paired, {}, true, 0.0, "gravel", 0.1, 1.0, ground);
    core::FrameResult chain = m;  // all rows missing, but the chain's first frame: skipped
    chain.first_of_chain = true;
    for (auto& p : chain.profiles) p.height_m.assign(5, kNaN);
    scorer.Add(chain, 1, 0.1, 0.0, paired, {}, true, 0.0, "gravel", 0.1, 1.0, ground);
    const RunScores r = scorer.Finish();
    EXPECT_NEAR(r.profile_missing_fraction, 0.3, 1e-12);  // 3 of 10 rows
    EXPECT_EQ(r.occlusion_gain, gain);
    const double factor = 1.0 + gain * 0.3;
    EXPECT_NEAR(r.occlusion_factor, factor, 1e-12);
    EXPECT_NEAR(r.estimated_std_m[0], 2e-3 * factor, 1e-15);
    EXPECT_NEAR(r.relative_error[0], 2e-3 * factor / 2.5e-3 - 1, 1e-12);
    EXPECT_NEAR(r.paired_relative_error[0], factor - 1, 1e-12);
  }
}

TEST(ScoringTest, HeadlineErrorIsAgainstTheGroundTruthAndThePairedOneIsKept) {
  Scorer scorer({0.02, 0.1}, 2);
  core::FrameResult m;
  m.has_measurement = true;
  m.instant_variance_m2 = {4e-6, 9e-6};
  m.average_variance_m2 = {4e-6, 9e-6};
  // 10 rows meet the ground, 8 are seen (20 % hidden), 7 have a height (30 % missing).
  RowScore rows{8, 8, 8, 0.0, 10, 7};
  const double paired1[] = {4e-6, 9e-6}, ground1[] = {9e-6, 16e-6};
  scorer.Add(m, 0, 0.0, 0.0, paired1, rows, true, 0.0, "gravel", 0.1, 1.0, ground1);
  // The ground truth missing at 100 mm on the second frame: averaged over the first alone.
  const double paired2[] = {4e-6, 9e-6}, ground2[] = {16e-6, kNaN};
  scorer.Add(m, 1, 0.1, 0.01, paired2, rows, true, 0.0, "gravel", 0.1, 1.0, ground2);
  const RunScores r = scorer.Finish();
  EXPECT_NEAR(r.paired_true_std_m[0], 2e-3, 1e-15);
  EXPECT_EQ(r.true_std_m, r.paired_true_std_m);  // the documented alias
  EXPECT_NEAR(r.paired_relative_error[0], 0.0, 1e-12);
  EXPECT_NEAR(r.ground_true_std_m[0], std::sqrt(12.5e-6), 1e-15);
  EXPECT_NEAR(r.relative_error[0], 2e-3 / std::sqrt(12.5e-6) - 1, 1e-12);
  EXPECT_NEAR(r.ground_true_std_m[1], 4e-3, 1e-15);
  EXPECT_NEAR(r.relative_error[1], -0.25, 1e-12);
  EXPECT_EQ(r.ground_rows, 20);
  EXPECT_NEAR(r.hidden_fraction, 0.2, 1e-12);
  EXPECT_NEAR(r.missing_fraction, 0.3, 1e-12);
  // The ground truth's running average over K = 2 frames.
  EXPECT_NEAR(scorer.frames().back().ground_avg_variance_m2[0], 12.5e-6, 1e-18);
  EXPECT_NEAR(scorer.frames().back().ground_avg_variance_m2[1], 16e-6, 1e-18);
}

TEST(ScoringTest, WithoutTruthOnlyTheEstimate) {
  Scorer scorer({0.05}, 20);
  core::FrameResult m;
  m.has_measurement = true;
  m.instant_variance_m2 = {4e-6};
  scorer.Add(m, 0, 0.0, kNaN, {}, {}, false, kNaN, "unknown", 0.1, 1.0);
  const RunScores r = scorer.Finish();
  EXPECT_FALSE(r.has_truth);
  EXPECT_NEAR(r.estimated_std_m[0], 2e-3, 1e-15);
  EXPECT_TRUE(std::isnan(r.true_std_m[0]));
  EXPECT_TRUE(std::isnan(r.ground_true_std_m[0]));
  EXPECT_TRUE(std::isnan(r.relative_error[0]));
  EXPECT_TRUE(std::isnan(r.paired_relative_error[0]));
  EXPECT_TRUE(std::isnan(r.hidden_fraction));
  EXPECT_TRUE(std::isnan(r.height_rmse_m));
  EXPECT_TRUE(std::isnan(r.detected_fraction));
}

TEST(ScoringTest, MedianOfFiniteValues) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(Median({kNaN, 5}), 5.0);
  EXPECT_TRUE(std::isnan(Median({})));
}

}  // namespace
}  // namespace roughscan::eval
