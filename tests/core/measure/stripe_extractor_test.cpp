// Stripe per row on synthetic Gaussian stripes at known sub-pixel columns, and on synthetic
// webcam stripes (tests/core/measure/webcam_stripe.hpp) against their exact centre line.
#include "core/measure/stripe_extractor.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "tests/core/measure/webcam_stripe.hpp"

namespace roughscan::core {
namespace {

namespace wc = ::roughscan::core::testing;

// One row per centre: a Gaussian stripe of width sigma at that (window) column.
cv::Mat Stripes(const std::vector<double>& centres, int width, double sigma, double amp = 150) {
  cv::Mat m = cv::Mat::zeros(static_cast<int>(centres.size()), width, CV_32FC1);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < width; ++c) {
      const double d = (c - centres[r]) / sigma;
      m.at<float>(r, c) = static_cast<float>(amp * std::exp(-0.5 * d * d));
    }
  return m;
}

double RmsError(Extraction kind, double sigma, const std::vector<double>& centres, int offset) {
  const cv::Mat img = Stripes(centres, 60, sigma);
  std::vector<double> col(centres.size());
  std::vector<float> conf(centres.size());
  StripeExtractorOptions o;
  o.extraction = kind;
  ExtractStripe(img, offset, o, col, conf);
  double s = 0;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const double e = col[i] - (centres[i] + offset);
    s += e * e;
    EXPECT_GT(conf[i], 0.99f);
  }
  return std::sqrt(s / centres.size());
}

TEST(StripeExtractorTest, SubPixelCentresOfGaussianStripes) {
  std::vector<double> centres;
  for (int i = 0; i < 41; ++i)
    centres.push_back(20.0 + i * 0.025 * 19);  // 20 .. 39 in 0.475 px steps
  EXPECT_NEAR(RmsError(Extraction::kMax, 1.2, centres, 100), 1 / std::sqrt(12.0), 0.05);
  EXPECT_LT(RmsError(Extraction::kParabola, 1.2, centres, 100), 0.06);
  EXPECT_LT(RmsError(Extraction::kGaussian, 1.2, centres, 100), 1e-4);  // exact for Gaussians
  EXPECT_LT(RmsError(Extraction::kCentroid, 1.2, centres, 100), 0.1);
  // A wider stripe: the centroid's support grows and it gets better.
  EXPECT_LT(RmsError(Extraction::kCentroid, 2.5, centres, 0), 0.02);
}

TEST(StripeExtractorTest, MaxIsTheBrightestPixelWithoutThreshold) {
  // A very weak stripe still wins (no threshold), and ties take the first column.
  cv::Mat m = cv::Mat::zeros(2, 20, CV_32FC1);
  m.at<float>(0, 13) = 0.5f;
  m.at<float>(1, 4) = 3.0f;
  m.at<float>(1, 9) = 3.0f;
  std::vector<double> col(2);
  std::vector<float> conf(2);
  ExtractStripe(m, 0, {}, col, conf);
  EXPECT_EQ(col[0], 13.0);
  EXPECT_EQ(col[1], 4.0);
  EXPECT_FLOAT_EQ(conf[0], 1.0f);
  EXPECT_FLOAT_EQ(conf[1], 0.0f);  // an equal rival outside the guard band
}

TEST(StripeExtractorTest, ConfidenceAndWeakRowRejection) {
  // Row 0: lone stripe. Row 1: a rival at 60 % of the peak. Row 2: nothing at all.
  cv::Mat m = Stripes({10.0, 10.0, 10.0}, 40, 1.0);
  for (int c = 0; c < 40; ++c)
    m.at<float>(1, c) += static_cast<float>(90 * std::exp(-0.5 * (c - 30.0) * (c - 30.0)));
  m.row(2).setTo(0);
  std::vector<double> col(3);
  std::vector<float> conf(3);
  StripeExtractorOptions o;
  o.extraction = Extraction::kParabola;
  ExtractStripe(m, 5, o, col, conf);
  EXPECT_NEAR(col[0], 15.0, 1e-6);
  EXPECT_NEAR(col[1], 15.0, 1e-3);
  EXPECT_TRUE(std::isnan(col[2]));
  EXPECT_NEAR(conf[0], 1.0f, 1e-6);
  EXPECT_NEAR(conf[1], 0.4f, 1e-3);
  EXPECT_EQ(conf[2], 0.0f);
  o.reject_weak_rows = true;
  o.weak_row_confidence = 0.5;
  ExtractStripe(m, 5, o, col, conf);
  EXPECT_NEAR(col[0], 15.0, 1e-6);
  EXPECT_TRUE(std::isnan(col[1]));
}

TEST(StripeExtractorTest, SixteenBitRowsGiveTheFirstMaximumAndMatchFloatRows) {
  // Random rows with many ties, widths around the 8-column vector step: the 16-bit path
  // must report the first maximum (found here by a plain scan) and the same columns and
  // confidences as the same values given as float.
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> level(0, 12);
  for (int width : {3, 7, 8, 9, 16, 23, 61}) {
    cv::Mat fixed(40, width, CV_16UC1);
    for (int r = 0; r < fixed.rows; ++r)
      for (int c = 0; c < width; ++c) fixed.at<std::uint16_t>(r, c) = level(rng) * 256;
    cv::Mat real;
    fixed.convertTo(real, CV_32FC1);
    for (Extraction kind :
         {Extraction::kMax, Extraction::kParabola, Extraction::kCentroid, Extraction::kFlanks}) {
      StripeExtractorOptions o;
      o.extraction = kind;
      std::vector<double> col16(fixed.rows), col32(fixed.rows);
      std::vector<float> conf16(fixed.rows), conf32(fixed.rows);
      ExtractStripe(fixed, 100, o, col16, conf16);
      ExtractStripe(real, 100, o, col32, conf32);
      for (int r = 0; r < fixed.rows; ++r) {
        const std::uint16_t* row = fixed.ptr<std::uint16_t>(r);
        int first = 0;
        for (int c = 1; c < width; ++c)
          if (row[c] > row[first]) first = c;
        if (row[first] == 0) {
          EXPECT_TRUE(std::isnan(col16[r]));
          continue;
        }
        if (kind == Extraction::kMax) {
          EXPECT_EQ(col16[r], 100 + first) << "width " << width << " row " << r;
        }
        EXPECT_EQ(col16[r], col32[r]);
        EXPECT_EQ(conf16[r], conf32[r]);
      }
    }
  }
}

TEST(StripeExtractorTest, ParsesKinds) {
  EXPECT_EQ(ParseChoice<Extraction>("max"), Extraction::kMax);
  EXPECT_EQ(ParseChoice<Extraction>("parabola"), Extraction::kParabola);
  EXPECT_EQ(ParseChoice<Extraction>("gaussian"), Extraction::kGaussian);
  EXPECT_EQ(ParseChoice<Extraction>("centroid"), Extraction::kCentroid);
  EXPECT_EQ(ParseChoice<Extraction>("flanks"), Extraction::kFlanks);
  EXPECT_EQ(ParseChoice<Extraction>("cog"), Extraction::kCog);
  EXPECT_EQ(ParseChoice<Extraction>("steger"), Extraction::kSteger);
  EXPECT_EQ(ParseChoice<Extraction>("apex"), Extraction::kApex);
  try {
    ParseChoiceOrThrow<Extraction>("peak", "extraction");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(
        e.what(),
        "extraction must be one of {max,parabola,gaussian,centroid,flanks,cog,steger,apex}, got "
        "'peak'");
  }
}

// ---- Webcam stripes (issue 15) --------------------------------------------------------------
namespace webcam {

// Centres of one synthetic pair by `kind`.
std::vector<double> Centres(const wc::WebcamStripe& s, Extraction kind) {
  std::vector<double> col(s.diff.rows);
  std::vector<float> conf(s.diff.rows);
  StripeExtractorOptions o;
  o.extraction = kind;
  ExtractStripe(s.diff, 0, o, col, conf);
  return col;
}

// RMS residual of the finite centres to their least-squares straight line col = p + q r.
double LineResidual(const std::vector<double>& col) {
  double n = 0, sr = 0, sc = 0, srr = 0, src = 0;
  for (std::size_t r = 0; r < col.size(); ++r) {
    if (!std::isfinite(col[r])) continue;
    n += 1;
    sr += r;
    sc += col[r];
    srr += double(r) * r;
    src += r * col[r];
  }
  const double q = (n * src - sr * sc) / (n * srr - sr * sr), p = (sc - q * sr) / n;
  double s = 0;
  for (std::size_t r = 0; r < col.size(); ++r)
    if (std::isfinite(col[r])) s += std::pow(col[r] - p - q * r, 2);
  return std::sqrt(s / n);
}

// Fraction of rows whose centre is within tol_px of the truth (missing rows count as misses).
double Agreeing(const std::vector<double>& col, const std::vector<double>& truth, double tol_px) {
  int ok = 0;
  for (std::size_t r = 0; r < col.size(); ++r) ok += std::abs(col[r] - truth[r]) <= tol_px;
  return static_cast<double>(ok) / col.size();
}

wc::WebcamStripeSpec Spec(wc::WebcamTarget target, wc::WebcamProfile profile, double width_px,
                          unsigned seed) {
  wc::WebcamStripeSpec s;
  s.target = target;
  s.profile = profile;
  s.line_width_px = width_px;
  s.seed = seed;
  // Saturation, speckle grain and the tail vary with the seed too.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  s.peak_dn = 180 + 220 * u(rng);
  s.speckle_contrast = 0.15;
  s.speckle_grain_px = 1.0 + 1.5 * u(rng);
  s.tail_fraction = 0.1 * u(rng);
  return s;
}

// Development seeds (looked at while the method was chosen) and evaluation seeds (only
// ever asserted on), as a held-out set of photographs would be.
constexpr unsigned kDevSeeds[] = {1, 2, 3};
constexpr unsigned kEvalSeeds[] = {101, 102, 103, 104};

// Pooled over `seeds`, for every extraction (indexed by its enum value): the RMS line
// residual (flat board) or the fraction of rows within 1.5 px of the truth (curved bust).
constexpr int kKinds = 8;
std::array<double, kKinds> Scores(wc::WebcamTarget target, wc::WebcamProfile profile, double w,
                                  std::span<const unsigned> seeds) {
  std::array<double, kKinds> sum{};
  const bool flat = target == wc::WebcamTarget::kFlatBoard;
  for (unsigned seed : seeds) {
    const auto s = wc::MakeWebcamStripe(Spec(target, profile, w, seed));
    for (int k = 0; k < kKinds; ++k) {
      const auto col = Centres(s, static_cast<Extraction>(k));
      sum[k] += flat ? std::pow(LineResidual(col), 2) : Agreeing(col, s.centre, 1.5);
    }
  }
  for (double& v : sum) v = flat ? std::sqrt(v / seeds.size()) : v / seeds.size();
  return sum;
}

}  // namespace webcam

// The two goals on the evaluation seeds, every profile and width 8-20 px: a flat
// target's centres within 0.5 px RMS of a straight line, and >= 95 % of a curved object's
// rows within 1.5 px of the true centre. The old extractors are asserted to fail where
// they do, which is why flanks exists: the integer maximum and the 3-point fits wander
// over saturated tops (flat residuals of 2-5 px, a curved object's rows mostly off), the
// centroid is pulled by the inverted laser-off texture on saturated tops and by the
// one-sided tails of lines on slopes once lines are 12 px and wider.
TEST(StripeExtractorTest, WebcamStripesFlanksCogAndApexMeetTheGoalsWhereOldExtractorsFail) {
  for (auto profile : {wc::WebcamProfile::kGaussian, wc::WebcamProfile::kTopHat})
    for (double w : {8.0, 12.0, 16.0, 20.0}) {
      const auto flat_scores =
          webcam::Scores(wc::WebcamTarget::kFlatBoard, profile, w, webcam::kEvalSeeds);
      const auto curved_scores =
          webcam::Scores(wc::WebcamTarget::kCurvedBust, profile, w, webcam::kEvalSeeds);
      const auto flat = [&](Extraction k) { return flat_scores[static_cast<int>(k)]; };
      const auto curved = [&](Extraction k) { return curved_scores[static_cast<int>(k)]; };
      SCOPED_TRACE(::testing::Message()
                   << "profile " << static_cast<int>(profile) << " width " << w);
      for (Extraction wide_line : {Extraction::kFlanks, Extraction::kCog, Extraction::kApex}) {
        EXPECT_LE(flat(wide_line), 0.5) << int(wide_line);
        EXPECT_GE(curved(wide_line), 0.95) << int(wide_line);
      }
      for (Extraction old : {Extraction::kMax, Extraction::kParabola, Extraction::kGaussian}) {
        EXPECT_GT(flat(old), 1.0);
        EXPECT_LT(curved(old), 0.6);
      }
      if (w >= 12) {
        EXPECT_GT(flat(Extraction::kCentroid), 0.5);
      }
      if (w >= 16) {
        EXPECT_LT(curved(Extraction::kCentroid), 0.95);
      }
    }
}

// On clean lines flanks is a sub-pixel centre too: exact midpoints of symmetric profiles
// (narrow simulator-like and wide lines, unclipped and clipped at 40 % of their peak), and
// the width it reports is the full width at half maximum.
TEST(StripeExtractorTest, FlanksCentresAndWidthsOfCleanAndClippedLines) {
  std::vector<double> centres;
  for (int i = 0; i < 41; ++i) centres.push_back(40.0 + i * 0.475);
  for (double sigma : {1.2, 2.5, 6.0}) {
    for (double clip : {1.0, 0.4}) {
      cv::Mat img = Stripes(centres, 120, sigma);
      cv::min(img, 150 * clip, img);
      std::vector<double> col(centres.size());
      std::vector<float> conf(centres.size()), width(centres.size());
      StripeExtractorOptions o;
      o.extraction = Extraction::kFlanks;
      ExtractStripe(img, 7, o, col, conf, width);
      double s = 0;
      for (std::size_t r = 0; r < centres.size(); ++r) {
        s += std::pow(col[r] - 7 - centres[r], 2);
        EXPECT_GT(conf[r], 0.99f);
      }
      const double rms = std::sqrt(s / centres.size());
      EXPECT_LT(rms, sigma < 2 ? 0.08 : 0.03) << "sigma " << sigma << " clip " << clip;
      // The FWHM of the Gaussian seen through the 5-px mean (variance (25 - 1) / 12 added).
      if (clip == 1.0 && sigma > 2) {
        EXPECT_NEAR(width[0], 2.3548 * std::sqrt(sigma * sigma + 2), 0.25);
      }
    }
  }
}

// The confidence of flanks and apex (cog's and steger's are the same function) means the
// same on a narrow clean line and a wide, saturated, speckled one:
// a rival of the line's own shape at 60 % of it gives 0.4 on both; a lone line gives ~1
// even where speckle and noise make single pixels compete; a weak row is rejected.
TEST(StripeExtractorTest, WideLineConfidenceMeansTheSameOnNarrowAndWebcamLines) {
  for (Extraction kind : {Extraction::kFlanks, Extraction::kApex}) {
    SCOPED_TRACE(::testing::Message() << "kind " << int(kind));
    StripeExtractorOptions o;
    o.extraction = kind;
    // Narrow clean line (simulator-like) with and without a 60 % copy 30 px away.
    cv::Mat narrow = Stripes({20.0, 20.0}, 80, 1.2);
    for (int c = 0; c + 30 < 80; ++c) narrow.at<float>(1, c + 30) += 0.6f * narrow.at<float>(1, c);
    std::vector<double> col(2);
    std::vector<float> conf(2);
    ExtractStripe(narrow, 0, o, col, conf);
    EXPECT_GT(conf[0], 0.99f);
    EXPECT_NEAR(conf[1], 0.4f, 0.02f);
    // Webcam line (flat board, 14 px) and the same rows with a 60 % copy 100 px away.
    auto spec = webcam::Spec(wc::WebcamTarget::kFlatBoard, wc::WebcamProfile::kGaussian, 14, 7);
    spec.width = 400;
    const auto s = wc::MakeWebcamStripe(spec);
    cv::Mat rival = s.diff.clone();
    const int shift = s.centre[0] < 200 ? 100 : -100;
    for (int r = 0; r < rival.rows; ++r)
      for (int c = 0; c < rival.cols; ++c)
        if (c + shift >= 0 && c + shift < rival.cols)
          rival.at<float>(r, c + shift) += 0.6f * s.diff.at<float>(r, c);
    std::vector<double> wcol(s.diff.rows);
    std::vector<float> lone(s.diff.rows), paired(s.diff.rows);
    ExtractStripe(s.diff, 0, o, wcol, lone);
    ExtractStripe(rival, 0, o, wcol, paired);
    std::vector<float> sorted_lone = lone, sorted_paired = paired;
    std::sort(sorted_lone.begin(), sorted_lone.end());
    std::sort(sorted_paired.begin(), sorted_paired.end());
    EXPECT_GT(sorted_lone[sorted_lone.size() / 20], 0.85f);  // 95 % of rows
    EXPECT_NEAR(sorted_paired[sorted_paired.size() / 2], 0.4f, 0.05f);
    // Weak-row rejection on the paired rows.
    o.reject_weak_rows = true;
    o.weak_row_confidence = 0.5;
    ExtractStripe(rival, 0, o, wcol, paired);
    int rejected = 0;
    for (double c : wcol) rejected += std::isnan(c);
    EXPECT_GT(rejected, 0.9 * s.diff.rows);
  }
}

// ---- Wide-line centres against analytic truth (cog, steger; issue 15) ----------------------
namespace wide {

// A straight line col(r) = c0 + slope r (px per row) whose profile across the line, at
// perpendicular distance d, is amp * profile(d): point-sampled at the pixel centres, plus
// seeded Gaussian noise of noise_dn, then clipped to [0, clip].
template <class Profile>
cv::Mat Line(int rows, int cols, double c0, double slope, Profile profile, double noise_dn = 0,
             double clip = 1e9, unsigned seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_dn > 0 ? noise_dn : 1.0);
  cv::Mat m(rows, cols, CV_32FC1);
  const double cos_a = 1.0 / std::sqrt(1.0 + slope * slope);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      double v = profile((c - c0 - slope * r) * cos_a);
      if (noise_dn > 0) v += noise(rng);
      m.at<float>(r, c) = static_cast<float>(std::clamp(v, 0.0, clip));
    }
  return m;
}

// RMS and largest |error| of the centres of `kind` against the truth c0 + slope r, over the
// middle 40 rows of 100: Steger's smoothing reaches up to 20 rows up and down, and rows past
// the image's edge are clamped (a bent line there).
struct Errors {
  double rms = 0, worst = 0;
  int missing = 0;
};
Errors Score(const cv::Mat& img, Extraction kind, double c0, double slope) {
  std::vector<double> col(img.rows);
  std::vector<float> conf(img.rows), width(img.rows);
  StripeExtractorOptions o;
  o.extraction = kind;
  ExtractStripe(img, 0, o, col, conf, width);
  Errors e;
  double s = 0;
  int n = 0;
  for (int r = 30; r < 70; ++r) {
    if (!std::isfinite(col[r])) {
      ++e.missing;
      continue;
    }
    const double d = col[r] - (c0 + slope * r);
    s += d * d;
    ++n;
    e.worst = std::max(e.worst, std::abs(d));
  }
  e.rms = n ? std::sqrt(s / n) : 1e9;
  return e;
}

}  // namespace wide

// Gaussian lines of full width at half maximum 8-20 px at sub-pixel centres that step
// through every phase (the slope 0.0377 px/row moves the centre by 1.5 px over 40 rows):
// without noise both wide-line centres are exact to a few hundredths of a pixel; with sensor
// noise of 2 DN on a 150 DN line, within a tenth.
TEST(StripeExtractorTest, WideGaussianLinesAtKnownSubPixelCentres) {
  for (double fwhm : {8.0, 12.0, 16.0, 20.0}) {
    const double sigma = fwhm / 2.3548;
    const auto gauss = [&](double d) { return 150.0 * std::exp(-0.5 * d * d / (sigma * sigma)); };
    const double c0 = 60.3, slope = 0.0377;
    const cv::Mat clean = wide::Line(100, 140, c0, slope, gauss);
    const cv::Mat noisy = wide::Line(100, 140, c0, slope, gauss, 2.0, 1e9, 3);
    for (Extraction kind : {Extraction::kCog, Extraction::kSteger, Extraction::kApex}) {
      SCOPED_TRACE(::testing::Message() << "fwhm " << fwhm << " kind " << int(kind));
      const auto e = wide::Score(clean, kind, c0, slope);
      EXPECT_EQ(e.missing, 0);
      EXPECT_LT(e.worst, 0.03);
      const auto en = wide::Score(noisy, kind, c0, slope);
      EXPECT_EQ(en.missing, 0);
      EXPECT_LT(en.rms, 0.1);
    }
  }
}

// A saturated line: a Gaussian 2.5 times brighter than full scale clipped to a flat top
// (FWHM 12 px before clipping, ~17 px at the clip); the centre of a symmetric profile is its
// midpoint whether clipped or not: both exact to a few hundredths.
TEST(StripeExtractorTest, ClippedFlatToppedLineCentres) {
  const double sigma = 12.0 / 2.3548;
  const auto gauss = [&](double d) { return 640.0 * std::exp(-0.5 * d * d / (sigma * sigma)); };
  const double c0 = 50.71, slope = -0.041;
  const cv::Mat img = wide::Line(100, 120, c0, slope, gauss, 0.0, 255.0);
  for (Extraction kind : {Extraction::kCog, Extraction::kSteger, Extraction::kApex}) {
    const auto e = wide::Score(img, kind, c0, slope);
    EXPECT_EQ(e.missing, 0) << int(kind);
    EXPECT_LT(e.worst, 0.03) << int(kind);
  }
}

// Slanted lines (1 and 2 px per row): the row cut of a straight line with a symmetric profile
// is symmetric about the true crossing, so cog is exact, and Steger's tangent through the
// sub-pixel point crosses the row there (its 2-D smoothing sees a straight line).
TEST(StripeExtractorTest, SlantedLineCentres) {
  const double sigma = 10.0 / 2.3548;
  const auto gauss = [&](double d) { return 150.0 * std::exp(-0.5 * d * d / (sigma * sigma)); };
  for (double slope : {1.0, 2.0}) {
    const double c0 = 20.37;
    const cv::Mat img = wide::Line(100, 300, c0, slope, gauss);
    for (Extraction kind : {Extraction::kCog, Extraction::kSteger, Extraction::kApex}) {
      const auto e = wide::Score(img, kind, c0, slope);
      EXPECT_EQ(e.missing, 0) << "slope " << slope << " kind " << int(kind);
      EXPECT_LT(e.worst, 0.05) << "slope " << slope << " kind " << int(kind);
    }
  }
}

// An asymmetric line (on a slope): a Gaussian core (FWHM 12 px) plus a one-sided exponential
// tail at 15 % of the peak that starts at the centre and decays over 8 px downhill. The true
// centre is the core's. The plain centroid integrates the tail (its offset is the tail's
// moment over its window); cog's band [20, 50] % of the top lies mostly above the tail, and
// steger's smoothed maximum moves by the tail's slope over the line's curvature.
TEST(StripeExtractorTest, AsymmetricLineCentresStayNearTheCore) {
  const double sigma = 12.0 / 2.3548;
  const auto tailed = [&](double d) {
    return 150.0 *
           (std::exp(-0.5 * d * d / (sigma * sigma)) + (d > 0 ? 0.15 * std::exp(-d / 8) : 0));
  };
  const double c0 = 40.2, slope = 0.03;
  const cv::Mat img = wide::Line(100, 120, c0, slope, tailed);
  // Measured: centroid 0.47 px RMS, cog 0.31 px worst, steger 0.46 px worst (flanks 0.32).
  EXPECT_GT(wide::Score(img, Extraction::kCentroid, c0, slope).rms, 0.4);
  EXPECT_LT(wide::Score(img, Extraction::kCog, c0, slope).worst, 0.35);
  EXPECT_LT(wide::Score(img, Extraction::kSteger, c0, slope).worst, 0.5);
  // apex reads the tail as curvature of the surface (the fit's upper levels lie above the
  // tail, the lower ones on it): 0.54 px at worst, the largest of the wide-line centres here.
  EXPECT_LT(wide::Score(img, Extraction::kApex, c0, slope).worst, 0.6);
}

// The image of a thick laser sheet on a surface that curves along travel (apex; issue 15):
// with xi the distance from the sheet's centre plane along travel, the surface's column on
// the row is u(xi) = u0 + J xi + (c / 2) xi^2 and a pixel at u reads the sheet's Gaussian
// profile there, A exp(-xi(u)^2 / (2 sigma^2)) (point-sampled at the pixel centres, xi(u) the
// root of the quadratic nearest 0). The true centre is u0, where the centre plane meets the
// surface. The level sets' midpoints lie on a line in the squared half-width through u0, so
// apex is exact to the model's O(c^2) terms; a centre of gravity of the sheet's band reads
// u0 + O(c sigma^2): 0.3-0.7 px here.
TEST(StripeExtractorTest, ApexFindsWhereTheSheetsCentreMeetsACurvedSurface) {
  constexpr double kSigma = 4.0, kJ = 1.0, kAmp = 150.0;  // FWHM 9.4 px, below full scale
  for (double c : {-0.03, 0.02, 0.04}) {
    const double c0 = 60.3, slope = 0.0377;  // every sub-pixel phase over the rows
    cv::Mat img(100, 120, CV_32FC1);
    for (int r = 0; r < img.rows; ++r)
      for (int col = 0; col < img.cols; ++col) {
        const double d = col - (c0 + slope * r);  // u - u0
        const double disc = kJ * kJ + 2 * c * d;
        const double xi = disc > 0 ? 2 * d / (kJ + std::sqrt(disc)) : 1e9;
        img.at<float>(r, col) =
            static_cast<float>(kAmp * std::exp(-0.5 * xi * xi / (kSigma * kSigma)));
      }
    const auto apex = wide::Score(img, Extraction::kApex, c0, slope);
    const auto cog = wide::Score(img, Extraction::kCog, c0, slope);
    // Measured: apex 0.04-0.06 px at worst, cog 0.38-0.75 px RMS (c = 0.02, -0.03, 0.04).
    EXPECT_EQ(apex.missing, 0) << "c " << c;
    EXPECT_LT(apex.worst, 0.1) << "c " << c;
    EXPECT_GT(cog.rms, 0.3) << "c " << c;
  }
}

// Not a test: prints the webcam-pair scores of every extraction (docs/roughness.md's tables),
// on the development seeds with ROUGHSCAN_DEV_SEEDS=1 in the environment, else the evaluation
// seeds. Run with --gtest_also_run_disabled_tests --gtest_filter='*PrintScores*'.
TEST(StripeExtractorTest, DISABLED_PrintScores) {
  const bool dev = std::getenv("ROUGHSCAN_DEV_SEEDS") != nullptr;
  const std::span<const unsigned> seeds = dev ? std::span<const unsigned>(webcam::kDevSeeds)
                                              : std::span<const unsigned>(webcam::kEvalSeeds);
  std::printf("kinds: max parabola gaussian centroid flanks cog steger apex; %s seeds\n",
              dev ? "development" : "evaluation");
  for (auto profile : {wc::WebcamProfile::kGaussian, wc::WebcamProfile::kTopHat})
    for (double w : {8.0, 12.0, 16.0, 20.0}) {
      const auto f = webcam::Scores(wc::WebcamTarget::kFlatBoard, profile, w, seeds);
      const auto c = webcam::Scores(wc::WebcamTarget::kCurvedBust, profile, w, seeds);
      std::printf("profile %d w %2.0f flat", int(profile), w);
      for (double v : f) std::printf(" %5.2f", v);
      std::printf(" | curved");
      for (double v : c) std::printf(" %5.1f", 100 * v);
      std::printf("\n");
    }
}

}  // namespace
}  // namespace roughscan::core
