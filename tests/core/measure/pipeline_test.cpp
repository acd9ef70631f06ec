// RoughnessPipeline end to end on analytic frames: known travel per frame, a known height
// profile under the laser; the measured motion, stripe heights and roughness against truth.
#include "core/measure/pipeline.hpp"

#include <cmath>
#include <functional>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/measure/ground_motion.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "tests/core/measure/synthetic_frames.hpp"

namespace roughscan::core {
namespace {

using testing::RenderFrame;
using testing::StripeSpec;

// A bumpy profile: 4 mm and 1.5 mm sinusoids across the stripe.
double Bumps(double y) { return 0.004 * std::sin(y / 0.021) + 0.0015 * std::cos(y / 0.0047 + 0.3); }

struct SequenceStats {
  std::vector<double> motion_px, true_shift_px, height_rmse_m, detected;
  std::vector<double> instant, truth;  // variance at the 50 mm scale
};

// `flat_green`: green replaced by a constant 3 DN, as behind a 10 nm band-pass filter at the
// laser line (only red then carries the ground's texture). `format`: how the frames say they
// were delivered; `every_frame_measured`: expect a measurement on every frame after the first.
// `change`: what happens to frame f after it is rendered (an exposure step, the head's
// rotation); it returns the image shift (columns) it added to the ground's motion.
using FrameChange = std::function<double(int f, Frame& frame)>;
SequenceStats RunSequence(const ProcessingConfig& pc, int frames, double step_m,
                          bool flat_green = false, PixelFormat format = PixelFormat::kRgb,
                          bool every_frame_measured = true, const FrameChange& change = {}) {
  const Calibration cal = DefaultCalibration();
  RoughnessPipeline pipeline(cal, pc);
  StripeSpec stripe;
  stripe.height_of_lateral = Bumps;
  const GroundMotion ground(cal);
  const Eigen::Vector2d centre(cal.camera.cx_px, cal.camera.cy_px);
  MultiscaleVariance truth_kernel(pc.scales_m, Detrend::kLeastSquares);
  MultiscaleResult truth_result;
  SequenceStats run;
  cv::Mat bgr;
  double previous_added_px = 0.0;
  for (int f = 0; f < frames; ++f) {
    Frame frame;
    RenderFrame(cal, f * step_m, stripe, bgr);
    if (flat_green) {
      cv::Mat planes[3];
      cv::split(bgr, planes);
      planes[1].setTo(3);
      cv::merge(planes, 3, bgr);
    }
    frame.bgr = bgr;
    frame.pixel_format = format;
    frame.index = f;
    frame.time_s = 0.1 * f;
    const double added_px = change ? change(f, frame) : 0.0;
    const FrameResult& r = pipeline.Step(frame);
    if (f == 0) {
      EXPECT_FALSE(r.has_measurement);
      previous_added_px = added_px;
      continue;
    }
    EXPECT_TRUE(r.has_measurement || !every_frame_measured) << "frame " << f;
    run.motion_px.push_back(r.motion_px);
    run.true_shift_px.push_back(ground.ImageShift(centre, Eigen::Vector3d(-step_m, 0, 0)).x() +
                                added_px - previous_added_px);
    previous_added_px = added_px;
    const Profile& p = r.profiles[0];
    double se = 0;
    int n = 0, found = 0;
    std::vector<double> true_z(p.lateral_m.size());
    for (std::size_t i = 0; i < p.row.size(); ++i) {
      true_z[i] = std::isfinite(p.lateral_m[i]) ? Bumps(p.lateral_m[i]) : std::nan("");
      if (!std::isfinite(p.height_m[i])) continue;
      ++found;
      se += (p.height_m[i] - true_z[i]) * (p.height_m[i] - true_z[i]);
      ++n;
    }
    run.height_rmse_m.push_back(std::sqrt(se / n));
    run.detected.push_back(static_cast<double>(found) / p.row.size());
    truth_kernel.Compute(p.lateral_m, true_z, truth_result);
    run.instant.push_back(r.instant_variance_m2[3]);
    run.truth.push_back(truth_result.variance_m2[3]);
  }
  return run;
}

TEST(RoughnessPipelineTest, MeasuresMotionHeightsAndRoughnessOnAnalyticFrames) {
  ProcessingConfig pc;
  pc.extraction = Extraction::kGaussian;
  const SequenceStats run = RunSequence(pc, 6, 0.01);  // 0.1 m/s at 10 fps
  for (std::size_t i = 0; i < run.motion_px.size(); ++i) {
    EXPECT_NEAR(run.motion_px[i], run.true_shift_px[i], 0.25) << "frame " << i + 1;
    EXPECT_LT(run.height_rmse_m[i], 0.0003) << "frame " << i + 1;
    EXPECT_GT(run.detected[i], 0.99);
    EXPECT_NEAR(std::sqrt(run.instant[i]), std::sqrt(run.truth[i]), 0.05 * std::sqrt(run.truth[i]));
  }
}

// The exposure loop steps between frames (x0.55 on every other frame, as the frame's
// exposure_s says): the previous frame is brought to the current exposure before the motion
// search and the difference, so the texture cancels as without the step. Told nothing (an
// exposure of 0: not known), the same frames leave texture in the difference.
TEST(RoughnessPipelineTest, AnExposureStepBetweenFramesIsCompensated) {
  ProcessingConfig pc;
  pc.extraction = Extraction::kGaussian;
  const auto step = [](bool known) {
    return [known](int f, Frame& frame) {
      const double k = f % 2 == 1 ? 0.55 : 1.0;
      frame.bgr.convertTo(frame.bgr, -1, k);
      frame.exposure_s = known ? 1e-3 * k : 0.0;
      return 0.0;
    };
  };
  const SequenceStats run = RunSequence(pc, 6, 0.01, false, PixelFormat::kRgb, true, step(true));
  for (std::size_t i = 0; i < run.motion_px.size(); ++i) {
    EXPECT_NEAR(run.motion_px[i], run.true_shift_px[i], 0.25) << "frame " << i + 1;
    EXPECT_LT(run.height_rmse_m[i], 0.0003) << "frame " << i + 1;
    EXPECT_GT(run.detected[i], 0.99) << "frame " << i + 1;
  }
  const SequenceStats blind =
      RunSequence(pc, 6, 0.01, false, PixelFormat::kRgb, false, step(false));
  double worst = 0.0;
  for (std::size_t i = 0; i < blind.height_rmse_m.size(); ++i)
    worst = std::max(worst, blind.height_rmse_m[i]);
  EXPECT_GT(worst, 0.001);
}

// The head rotates between frames (the wheels following the terrain): the ground's texture
// moves by a further uniform shift R_f of the image (the stripe, fixed to the head, does
// not). The motion search's ground translation scales R by the patch's pixels per metre, off
// at the stripe window; the window alignment measures the shift there and splits it into
// rotation and translation. Without it (window_alignment_px 0) the texture stays in the
// difference.
TEST(RoughnessPipelineTest, TheHeadsRotationBetweenFramesIsAlignedAtTheWindow) {
  const Calibration cal = DefaultCalibration();
  StripeSpec stripe;
  stripe.height_of_lateral = Bumps;
  StripeSpec dark = stripe;
  dark.amplitude = 0.0;
  const double step_m = 0.01;
  const std::vector<double> rotation_px{0.0, 3.0, -2.0, 1.0, 3.5, -3.0};
  const FrameChange rotate = [&](int f, Frame& frame) {
    // The texture alone, shifted by R_f columns, plus the unshifted stripe.
    cv::Mat ground, with_stripe = frame.bgr.clone();
    RenderFrame(cal, f * step_m, dark, ground);
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, rotation_px[f], 0, 1, 0);
    cv::Mat moved;
    cv::warpAffine(ground, moved, shift, ground.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    for (int r = 0; r < moved.rows; ++r)
      for (int c = 0; c < moved.cols; ++c) {
        const int laser = with_stripe.at<cv::Vec3b>(r, c)[2] - ground.at<cv::Vec3b>(r, c)[2];
        moved.at<cv::Vec3b>(r, c)[2] =
            cv::saturate_cast<uchar>(moved.at<cv::Vec3b>(r, c)[2] + laser);
      }
    frame.bgr = moved;
    return rotation_px[f];
  };
  ProcessingConfig pc;
  pc.extraction = Extraction::kGaussian;
  const SequenceStats run = RunSequence(pc, 6, step_m, false, PixelFormat::kRgb, true, rotate);
  for (std::size_t i = 0; i < run.motion_px.size(); ++i) {
    // The rotation's share is measured about 15 % short (the motion error is under 2 px,
    // of 2-7 px without the alignment); the heights are those of the frames without it.
    EXPECT_NEAR(run.motion_px[i], run.true_shift_px[i], 2.0) << "frame " << i + 1;
    EXPECT_LT(run.height_rmse_m[i], 0.0001) << "frame " << i + 1;
    EXPECT_GT(run.detected[i], 0.99) << "frame " << i + 1;
  }
  pc.window_alignment_px = 0;
  const SequenceStats off = RunSequence(pc, 6, step_m, false, PixelFormat::kRgb, false, rotate);
  double worst_px = 0.0, worst_m = 0.0;
  for (std::size_t i = 0; i < off.motion_px.size(); ++i) {
    worst_px = std::max(worst_px, std::abs(off.motion_px[i] - off.true_shift_px[i]));
    worst_m = std::max(worst_m, off.height_rmse_m[i]);
  }
  // Without it the rotation shows, but only by R (k_w / k_p - 1): the motion patch is in the
  // band whose ground scale is nearest the window's (k_w / k_p about 0.6 here), 1.8 px at
  // worst; with the far band, chosen before, it was 2-7 px.
  EXPECT_GT(worst_px, 1.0);
  EXPECT_LT(worst_px, 2.5);
  EXPECT_GT(worst_m, 0.0001);
}

// Behind the band-pass filter in shade the ground is black: the motion grid holds no
// texture (motion_px NaN) and nothing needs cancelling, so the stripe is sought in the
// current frame alone; a search on the black grid would return any shift.
TEST(RoughnessPipelineTest, AGroundWithoutTextureIsSearchedUndifferenced) {
  const Calibration cal = DefaultCalibration();
  StripeSpec dark;
  dark.height_of_lateral = Bumps;
  dark.amplitude = 0.0;
  const FrameChange black_ground = [&](int f, Frame& frame) {
    cv::Mat ground;
    RenderFrame(cal, f * 0.01, dark, ground);
    cv::Mat out(frame.bgr.size(), CV_8UC3, cv::Scalar(0, 0, 0));
    for (int r = 0; r < out.rows; ++r)
      for (int c = 0; c < out.cols; ++c)
        out.at<cv::Vec3b>(r, c)[2] = cv::saturate_cast<uchar>(frame.bgr.at<cv::Vec3b>(r, c)[2] -
                                                              ground.at<cv::Vec3b>(r, c)[2]);
    frame.bgr = out;
    return 0.0;
  };
  ProcessingConfig pc;
  pc.extraction = Extraction::kGaussian;
  const SequenceStats run = RunSequence(pc, 4, 0.01, false, PixelFormat::kRgb, true, black_ground);
  for (std::size_t i = 0; i < run.motion_px.size(); ++i) {
    EXPECT_TRUE(std::isnan(run.motion_px[i])) << "frame " << i + 1;
    EXPECT_LT(run.height_rmse_m[i], 0.0003) << "frame " << i + 1;
    EXPECT_GT(run.detected[i], 0.99) << "frame " << i + 1;
  }
}

TEST(RoughnessPipelineTest, RedMinusGreenSignalMeasuresTheSame) {
  ProcessingConfig pc;
  pc.extraction = Extraction::kGaussian;
  pc.stripe_signal = StripeSignal::kRedGreen;
  const SequenceStats run = RunSequence(pc, 4, 0.02);
  for (std::size_t i = 0; i < run.height_rmse_m.size(); ++i) {
    EXPECT_LT(run.height_rmse_m[i], 0.0003) << "frame " << i + 1;
    EXPECT_GT(run.detected[i], 0.99);
  }
}

// Ground moving 0.3 mm per frame (under a pixel): the previous frame's stripe lands on the
// current one and the difference keeps only slivers of it. drop_cancelled_rows: auto drops
// those rows on frames delivered as MJPEG and keeps them on rgb and yuyv frames; "always"
// and "never" ignore the format.
TEST(RoughnessPipelineTest, CancelledRowsAreDroppedOnMjpegFramesUnderAuto) {
  ProcessingConfig pc;
  pc.extraction = Extraction::kCog;
  const double step_m = 0.0003;
  const auto detected = [&](PixelFormat format) {
    const SequenceStats run = RunSequence(pc, 3, step_m, false, format, false);
    double sum = 0;
    for (double d : run.detected) sum += d;
    return sum / run.detected.size();
  };
  const double rgb = detected(PixelFormat::kRgb), yuyv = detected(PixelFormat::kYuyv);
  const double mjpeg = detected(PixelFormat::kMjpeg);
  EXPECT_GT(rgb, 0.9);  // the slivers are found as lines
  EXPECT_EQ(yuyv, rgb);
  EXPECT_LT(mjpeg, 0.1) << "rgb " << rgb;
  pc.drop_cancelled_rows = CancelledRowPolicy::kAlways;
  EXPECT_EQ(detected(PixelFormat::kRgb), mjpeg);
  pc.drop_cancelled_rows = CancelledRowPolicy::kNever;
  EXPECT_EQ(detected(PixelFormat::kMjpeg), rgb);
  // Ground moving 10 mm per frame: the line is whole and nothing is dropped.
  pc.drop_cancelled_rows = CancelledRowPolicy::kAlways;
  const SequenceStats moving = RunSequence(pc, 3, 0.01, false, PixelFormat::kMjpeg);
  for (double d : moving.detected) EXPECT_GT(d, 0.99);
}

TEST(RoughnessPipelineTest, AutoMotionChannelFollowsRedWhenGreenIsFlat) {
  ProcessingConfig pc;
  pc.extraction = Extraction::kGaussian;
  // Ordinary colour frames: "auto" matches in green, exactly as "green" does.
  const SequenceStats automatic = RunSequence(pc, 3, 0.01);
  pc.motion_channel = MotionChannel::kGreen;
  const SequenceStats green = RunSequence(pc, 3, 0.01);
  ASSERT_EQ(automatic.motion_px.size(), green.motion_px.size());
  for (std::size_t i = 0; i < green.motion_px.size(); ++i)
    EXPECT_EQ(automatic.motion_px[i], green.motion_px[i]);
  // Green flat (band-pass filter): matching in green finds no motion at all, "auto" and
  // "red" follow the true shift.
  const SequenceStats blind = RunSequence(pc, 3, 0.01, true);
  for (std::size_t i = 0; i < blind.motion_px.size(); ++i)
    EXPECT_TRUE(std::isnan(blind.motion_px[i])) << "frame " << i + 1;  // no texture in green
  for (const MotionChannel channel : {MotionChannel::kAuto, MotionChannel::kRed}) {
    pc.motion_channel = channel;
    const SequenceStats run = RunSequence(pc, 3, 0.01, true);
    for (std::size_t i = 0; i < run.motion_px.size(); ++i) {
      EXPECT_NEAR(run.motion_px[i], run.true_shift_px[i], 0.25)
          << ChoiceName(channel) << " frame " << i + 1;
      EXPECT_LT(run.height_rmse_m[i], 0.0003) << ChoiceName(channel) << " frame " << i + 1;
    }
  }
}

TEST(RoughnessPipelineTest, PaperMaximumIsWithinAPixelOfHeight) {
  ProcessingConfig pc;  // extraction "max": whole pixels, ~1.2 mm per pixel
  const SequenceStats run = RunSequence(pc, 3, 0.02);
  for (double e : run.height_rmse_m) {
    EXPECT_LT(e, 0.0012 / std::sqrt(12.0) * 1.5);  // uniform rounding error of one pixel
    EXPECT_GT(e, 0.0001);
  }
}

TEST(RoughnessPipelineTest, RunningAverageAndStageTimes) {
  const Calibration cal = DefaultCalibration();
  ProcessingConfig pc;
  pc.running_average_frames = 3;
  RoughnessPipeline pipeline(cal, pc);
  StripeSpec stripe;
  stripe.height_of_lateral = Bumps;
  cv::Mat bgr;
  std::vector<std::vector<double>> inst;
  for (int f = 0; f < 6; ++f) {
    Frame frame;
    RenderFrame(cal, 0.013 * f, stripe, bgr);
    frame.bgr = bgr;
    frame.index = f;
    const FrameResult& r = pipeline.Step(frame);
    if (!r.has_measurement) continue;
    inst.push_back(r.instant_variance_m2);
    // The average is the mean of the last (up to) 3 instantaneous variances.
    const std::size_t k0 = inst.size() > 3 ? inst.size() - 3 : 0;
    for (std::size_t k = 0; k < pc.scales_m.size(); ++k) {
      double s = 0;
      for (std::size_t j = k0; j < inst.size(); ++j) s += inst[j][k];
      EXPECT_NEAR(r.average_variance_m2[k], s / (inst.size() - k0), 1e-15);
    }
    for (double ms : r.stage_ms) EXPECT_GE(ms, 0.0);
    EXPECT_GT(r.stage_ms[static_cast<int>(Stage::kDifference)], 0.0);
  }
  EXPECT_EQ(inst.size(), 5u);
}

TEST(RoughnessPipelineTest, LaserOffFramesAreNotMeasured) {
  const Calibration cal = DefaultCalibration();
  RoughnessPipeline pipeline(cal, ProcessingConfig{});
  cv::Mat bgr;
  RenderFrame(cal, 0.0, StripeSpec{}, bgr);
  Frame frame;
  frame.bgr = bgr;
  EXPECT_FALSE(pipeline.Step(frame).has_measurement);
  frame.laser_on = false;
  EXPECT_FALSE(pipeline.Step(frame).has_measurement);
  frame.laser_on = true;
  EXPECT_FALSE(pipeline.Step(frame).has_measurement);  // chain restarted
}

TEST(RoughnessPipelineTest, FirstFrameOfEachChainIsMarked) {
  // Frames that open a differencing chain (first laser-on frame, first after a laser-off
  // or an unusable frame) are marked, so a scorer does not count their rows as missed.
  const Calibration cal = DefaultCalibration();
  RoughnessPipeline pipeline(cal, ProcessingConfig{});
  std::vector<cv::Mat> images(3);
  for (int i = 0; i < 3; ++i) RenderFrame(cal, 0.004 * i, StripeSpec{}, images[i]);
  Frame frame;
  const auto step = [&](const cv::Mat& bgr, bool laser_on) {
    frame.bgr = bgr;
    frame.laser_on = laser_on;
    const FrameResult& r = pipeline.Step(frame);
    return std::pair{r.first_of_chain, r.has_measurement};
  };
  EXPECT_EQ(step(images[0], true), std::pair(true, false));
  EXPECT_EQ(step(images[1], true), std::pair(false, true));
  EXPECT_EQ(step(images[1], false), std::pair(false, false));  // laser off: no chain
  EXPECT_EQ(step(images[2], true), std::pair(true, false));
  const cv::Mat dark(images[0].size(), CV_8UC3, cv::Scalar::all(0));
  EXPECT_EQ(step(dark, true), std::pair(false, false));  // refused: a miss, not a start
  EXPECT_EQ(step(images[0], true), std::pair(true, false));
  EXPECT_EQ(step(images[1], true), std::pair(false, true));
}

TEST(RoughnessPipelineTest, TheDebugViewShowsTheDifferenceTheExtractorSearched) {
  // Off by default. On: the first frame is not differenced; on the next, each row's
  // brightest difference pixel lies at the true stripe column of the analytic frame, and
  // the homography maps pixels like the true ground motion (4 mm forward per frame).
  const Calibration cal = DefaultCalibration();
  std::vector<cv::Mat> images(2);
  std::vector<double> true_columns;
  RenderFrame(cal, 0.0, StripeSpec{}, images[0]);
  RenderFrame(cal, 0.004, StripeSpec{}, images[1], &true_columns);
  Frame frame;
  frame.bgr = images[0];
  RoughnessPipeline plain(cal, ProcessingConfig{});
  EXPECT_EQ(plain.Step(frame).debug, nullptr);

  RoughnessPipeline pipeline(cal, ProcessingConfig{}, {.debug_view = true});
  const FrameResult& first = pipeline.Step(frame);
  ASSERT_NE(first.debug, nullptr);
  EXPECT_FALSE(first.debug->differenced);
  frame.bgr = images[1];
  frame.index = 1;
  const FrameResult& r = pipeline.Step(frame);
  ASSERT_TRUE(r.has_measurement);
  ASSERT_NE(r.debug, nullptr);
  ASSERT_TRUE(r.debug->differenced);
  const cv::Rect window = pipeline.stripe_windows()[0];
  ASSERT_EQ(r.debug->difference.size(), 1u);
  const cv::Mat& diff = r.debug->difference[0];
  ASSERT_EQ(diff.size(), window.size());
  ASSERT_EQ(diff.type(), CV_16UC1);
  int checked = 0;
  for (int row = 0; row < window.height; ++row) {
    const double truth = true_columns[window.y + row];
    if (!std::isfinite(truth) || truth < window.x || truth >= window.x + window.width) continue;
    cv::Point peak;
    cv::minMaxLoc(diff.row(row), nullptr, nullptr, nullptr, &peak);
    EXPECT_NEAR(window.x + peak.x, truth, 1.5) << "row " << window.y + row;
    ++checked;
  }
  EXPECT_GT(checked, window.height / 2);
  const Eigen::Matrix3d true_h = GroundMotion(cal).PrevFromCur(Eigen::Vector3d(-0.004, 0, 0));
  const Eigen::Vector3d c(window.x + 0.5 * window.width, window.y + 0.5 * window.height, 1.0);
  const Eigen::Vector3d a = r.debug->prev_from_cur * c, b = true_h * c;
  EXPECT_LT((a.hnormalized() - b.hnormalized()).norm(), 1.0);
  EXPECT_GT((a.hnormalized() - c.hnormalized()).norm(), 1.0);  // it is not the identity
}

// The motion patch is in the band beside the window whose ground scale (image pixels per
// metre of travel) is nearest the window's, where a rotation of the head between frames is
// least amplified by the translation model: checked against the flat-ground geometry at the
// paper's camera and at a webcam's 1280 x 960.
TEST(RoughnessPipelineTest, TheMotionPatchIsWhereTheGroundScaleIsNearestTheWindows) {
  for (const Calibration& cal : {DefaultCalibration(), DefaultCalibration(1280, 960, 1108)}) {
    const RoughnessPipeline pipeline(cal, ProcessingConfig{});
    const cv::Rect w = pipeline.stripe_windows()[0], p = pipeline.motion_patch();
    const GroundMotion ground(cal);
    const double v = 0.5 * (cal.camera.height_px - 1);
    const auto k = [&](double u) {
      return ground.PixelsPerMetreForward(Eigen::Vector2d(u, v)).norm();
    };
    const double k_w = k(w.x + 0.5 * w.width);
    const double k_p = k(p.x + 0.5 * p.width);
    const bool left = p.x + p.width <= w.x;
    const double other_u = left ? 0.5 * (w.x + w.width + cal.camera.width_px) : 0.5 * w.x;
    const double k_o = k(other_u);
    EXPECT_LT(std::abs(k_w / k_p - 1.0), std::abs(k_w / k_o - 1.0)) << cal.camera.width_px;
    EXPECT_LT(std::abs(k_w / k_p - 1.0), 0.6) << cal.camera.width_px;
  }
}

TEST(RoughnessPipelineTest, WindowAndPatchAreDisjointAndRejectBadInput) {
  const Calibration cal = DefaultCalibration();
  RoughnessPipeline pipeline(cal, ProcessingConfig{});
  ASSERT_EQ(pipeline.stripe_windows().size(), 1u);
  EXPECT_TRUE((pipeline.stripe_windows()[0] & pipeline.motion_patch()).empty());
  Frame frame;
  frame.bgr = cv::Mat::zeros(100, 100, CV_8UC3);
  frame.index = 7;
  try {
    pipeline.Step(frame);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "pipeline: frame 7 must be 8-bit BGR 320x240");
  }
  ProcessingConfig two;
  two.stripe_window = "10,0,50,240";
  EXPECT_THROW(RoughnessPipeline(DefaultCalibration(320, 240, 450, 2), two), ConfigError);
}

}  // namespace
}  // namespace roughscan::core
