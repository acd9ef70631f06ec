// SurfaceClassifier on synthetic signatures whose generating class is known: power-law
// multiscale variances (the fBm law sigma^2(w) = A w^(2H), docs/design.md §5) with log-normal
// frame-to-frame scatter of known size.
#include "core/classify/surface_classifier.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "tests/core/base/choice_round_trip.hpp"

namespace roughscan::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::vector<double> kScales{0.010, 0.020, 0.030, 0.050, 0.075, 0.100, 0.140, 0.180};

// Log-variance law of one synthetic class: ln sigma^2(w) = ln A + 2H ln w, plus noise
// of standard deviation `spread` per scale.
struct SyntheticClass {
  SurfaceClass surface;
  double std_at_100mm_m;
  double hurst;
  double spread;
};

std::vector<double> Draw(const SyntheticClass& c, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, c.spread);
  std::vector<double> v(kScales.size());
  for (std::size_t k = 0; k < kScales.size(); ++k) {
    const double ln_var =
        2.0 * std::log(c.std_at_100mm_m) + 2.0 * c.hurst * std::log(kScales[k] / 0.1);
    v[k] = std::exp(ln_var + g(rng));
  }
  return v;
}

// Seven classes loosely shaped like Fig. 3 (std at 100 mm, Hurst, scatter in ln variance).
std::vector<SyntheticClass> SevenClasses() {
  return {{SurfaceClass::kSmooth, 0.0003, 0.2, 0.2},
          {SurfaceClass::kDirt, 0.002, 0.75, 0.3},
          {SurfaceClass::kGrass, 0.012, 0.3, 0.5},
          {SurfaceClass::kMulch, 0.006, 0.5, 0.3},
          {SurfaceClass::kGravel, 0.004, 0.7, 0.3},
          {SurfaceClass::kCoarseGravel, 0.010, 0.95, 0.3},
          {SurfaceClass::kRoughPaper, 0.0015, 0.35, 0.3}};
}

TemplateDatabase Build(const std::vector<SyntheticClass>& classes, int per_class,
                       std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  TemplateAccumulator acc(kScales, 0);
  for (const auto& c : classes)
    for (int i = 0; i < per_class; ++i) acc.Add(c.surface, Draw(c, rng), {});
  TemplateDatabase db;
  db.scales_m = kScales;
  db.templates = acc.Finish();
  return db;
}

TEST(SurfaceClassifierTest, ParsesDistanceNames) {
  testing::ExpectChoiceTableRoundTrips<SignatureDistance>();
  EXPECT_EQ(ChoiceList<SignatureDistance>(), "gaussian|z|euclidean");
  EXPECT_FALSE(ParseChoice<SignatureDistance>("manhattan"));
  ClassificationConfig config;
  config.distance = SignatureDistance::kEuclidean;
  EXPECT_EQ(ClassifierOptions::FromConfig(config).distance, SignatureDistance::kEuclidean);
}

TEST(SurfaceClassifierTest, TemplateMeanIsAtDistanceOfItsOwnSpread) {
  // A signature equal to template A's mean: z = 0, so D_A = sum ln s'^2 (gaussian), 0 (z).
  TemplateDatabase db;
  db.scales_m = {0.02, 0.1};
  db.templates = {{SurfaceClass::kDirt, 1, 10, {-14.0, -12.0}, {0.3, 0.4}, {}, {}},
                  {SurfaceClass::kGravel, 1, 10, {-11.0, -9.0}, {0.3, 0.4}, {}, {}}};
  const std::vector<double> signature{std::exp(-14.0), std::exp(-12.0)};
  ClassifierOptions o;
  o.min_log_spread = 0.0;
  SurfaceClassifier gaussian(db, o);
  const Classification g = gaussian.Classify(signature, {});
  EXPECT_EQ(g.surface, SurfaceClass::kDirt);
  EXPECT_EQ(g.features, 2);
  EXPECT_NEAR(g.distance, std::log(0.09) + std::log(0.16), 1e-12);
  // D_gravel = 9/0.09 + 9/0.16 + same log terms: the margin is the z^2 sum.
  EXPECT_NEAR(g.margin, 9.0 / 0.09 + 9.0 / 0.16, 1e-9);
  EXPECT_GT(g.confidence, 0.999999);

  o.distance = SignatureDistance::kZScored;
  EXPECT_NEAR(SurfaceClassifier(db, o).Classify(signature, {}).distance, 0.0, 1e-12);
  o.distance = SignatureDistance::kEuclidean;
  SurfaceClassifier euclid(db, o);
  const Classification e = euclid.Classify(signature, {});
  EXPECT_NEAR(euclid.distances()[1], 9.0 + 9.0, 1e-9);
  EXPECT_NEAR(e.margin, 18.0, 1e-9);
}

TEST(SurfaceClassifierTest, ConfidenceIsTheTwoClassPosterior) {
  // Equal spreads, signature half way between the means in ln variance: p = 1/2. At a
  // quarter, D_B - D_A = ((3/4)^2 - (1/4)^2) d^2 / s^2, p_A = 1 / (1 + exp(-(D_B-D_A)/2)).
  TemplateDatabase db;
  db.scales_m = {0.05};
  db.templates = {{SurfaceClass::kSmooth, 1, 5, {-16.0}, {0.5}, {}, {}},
                  {SurfaceClass::kDirt, 1, 5, {-15.0}, {0.5}, {}, {}}};
  ClassifierOptions o;
  o.min_log_spread = 0.0;
  SurfaceClassifier classifier(db, o);
  const std::vector<double> half{std::exp(-15.5)};
  EXPECT_NEAR(classifier.Classify(half, {}).confidence, 0.5, 1e-12);
  const std::vector<double> quarter{std::exp(-15.75)};
  const Classification q = classifier.Classify(quarter, {});
  const double delta = (0.75 * 0.75 - 0.25 * 0.25) / 0.25;
  EXPECT_EQ(q.surface, SurfaceClass::kSmooth);
  EXPECT_NEAR(q.confidence, 1.0 / (1.0 + std::exp(-0.5 * delta)), 1e-12);
  EXPECT_NEAR(q.margin, delta, 1e-12);
}

TEST(SurfaceClassifierTest, TemperatureFromTheDatabaseSoftensTheTwoClassPosterior) {
  // The quarter-way signature of the test above, with T = 4 for this setting in the
  // database: p_A = 1 / (1 + exp(-(D_B - D_A) / 2T)); a setting without a T keeps T = 1.
  TemplateDatabase db;
  db.scales_m = {0.05};
  db.templates = {{SurfaceClass::kSmooth, 1, 5, {-16.0}, {0.5}, {}, {}},
                  {SurfaceClass::kDirt, 1, 5, {-15.0}, {0.5}, {}, {}}};
  db.confidence_temperatures = {{SignatureDistance::kGaussian, false, 1.0, 0.0, 4.0, 10, 0.9}};
  ClassifierOptions o;
  o.min_log_spread = 0.0;
  SurfaceClassifier classifier(db, o);
  EXPECT_TRUE(classifier.calibrated());
  EXPECT_DOUBLE_EQ(classifier.temperature(), 4.0);
  const std::vector<double> quarter{std::exp(-15.75)};
  const double delta = (0.75 * 0.75 - 0.25 * 0.25) / 0.25;
  EXPECT_NEAR(classifier.Classify(quarter, {}).confidence,
              1.0 / (1.0 + std::exp(-0.5 * delta / 4.0)), 1e-12);
  o.distance = SignatureDistance::kZScored;
  SurfaceClassifier other(db, o);
  EXPECT_FALSE(other.calibrated());
  EXPECT_DOUBLE_EQ(other.temperature(), 1.0);
}

TEST(SurfaceClassifierTest, UnknownWhenFarFromEveryTemplate) {
  // Two classes 1 apart in ln variance, spread 0.5 (s_min 0): q_c = (y - mu_c)^2 / 0.25.
  // With the database's threshold q = 9 (3 sigma) a signature 1 above the upper template
  // (q = 4) is classified; one 2 above it (q = 16 against the nearer) is unknown, with
  // the nearest class still given; without the rule it is the nearest class.
  TemplateDatabase db;
  db.scales_m = {0.05};
  db.templates = {{SurfaceClass::kSmooth, 1, 5, {-16.0}, {0.5}, {}, {}},
                  {SurfaceClass::kDirt, 1, 5, {-15.0}, {0.5}, {}, {}}};
  ConfidenceTemperature t{SignatureDistance::kGaussian, false, 1.0, 0.0, 2.0, 10, 0.9};
  t.unknown_mean_z2 = 9.0;
  db.confidence_temperatures = {t};
  ClassifierOptions o;
  o.min_log_spread = 0.0;
  SurfaceClassifier classifier(db, o);
  EXPECT_DOUBLE_EQ(classifier.unknown_mean_z2(), 9.0);
  const Classification near = classifier.Classify(std::vector<double>{std::exp(-14.0)}, {});
  EXPECT_FALSE(near.unknown);
  EXPECT_EQ(near.surface, SurfaceClass::kDirt);
  EXPECT_NEAR(near.mean_z2, 4.0, 1e-9);
  const Classification far = classifier.Classify(std::vector<double>{std::exp(-13.0)}, {});
  EXPECT_TRUE(far.unknown);
  EXPECT_EQ(far.surface, SurfaceClass::kUnknown);
  EXPECT_EQ(far.nearest, SurfaceClass::kDirt);
  EXPECT_NEAR(far.mean_z2, 16.0, 1e-9);
  o.unknown_rule = false;
  SurfaceClassifier forced(db, o);
  EXPECT_EQ(forced.Classify(std::vector<double>{std::exp(-13.0)}, {}).surface, SurfaceClass::kDirt);
}

TEST(SurfaceClassifierTest, FittedTemperatureMakesMeanConfidenceTheSmoothedAccuracy) {
  // Two classes, distances D = (0, g) or (g, 0) for signatures of class 0: with gap g the
  // confidence of the nearest is 1 / (1 + exp(-g / 2T)). 8 of 10 signatures right with
  // gap 4 and 2 wrong with gap 4: every confidence is the same, so the fit must give
  // 1 / (1 + exp(-2 / T)) = (8 + 1) / (10 + 2) = 0.75, i.e. T = 2 / ln 3.
  std::vector<std::vector<double>> d;
  std::vector<int> truth;
  for (int i = 0; i < 10; ++i) {
    d.push_back(i < 8 ? std::vector<double>{0.0, 4.0} : std::vector<double>{4.0, 0.0});
    truth.push_back(0);
  }
  const double t = FitConfidenceTemperature(d, truth);
  EXPECT_NEAR(t, 2.0 / std::log(3.0), 1e-9);
  double mean = 0;
  for (const auto& x : d) mean += ConfidenceAt(x, t) / 10.0;
  EXPECT_NEAR(mean, 0.75, 1e-9);
  // All right: the smoothed accuracy (n + 1) / (n + 2) keeps T finite.
  for (auto& x : d) x = {0.0, 4.0};
  const double t_all = FitConfidenceTemperature(d, truth);
  EXPECT_NEAR(1.0 / (1.0 + std::exp(-2.0 / t_all)), 11.0 / 12.0, 1e-9);
  EXPECT_THROW(FitConfidenceTemperature({}, {}), std::invalid_argument);
}

TEST(SurfaceClassifierTest, FittedConfidenceLogisticRecoversTheGeneratingModel) {
  // Held-out signatures drawn from a known model: margin M and q log-uniform, right with
  // probability 1 / (1 + exp(-(a + b ln(1 + M) + c ln(q + 0.01)))) for a = -1, b = 1.2,
  // c = -0.8. Maximum likelihood on 20000 draws recovers the coefficients within a few
  // standard errors (about 0.03 here), and the calibrated confidence is that model.
  std::mt19937_64 rng(2207);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double a = -1.0, b = 1.2, c = -0.8;
  std::vector<double> margin, q;
  std::vector<bool> right;
  for (int i = 0; i < 20000; ++i) {
    margin.push_back(std::exp(std::log(0.1) + u(rng) * std::log(1e4)));  // 0.1 .. 1000
    q.push_back(std::exp(std::log(0.05) + u(rng) * std::log(2e3)));      // 0.05 .. 100
    const double t = a + b * std::log1p(margin.back()) + c * std::log(q.back() + 0.01);
    right.push_back(u(rng) < 1.0 / (1.0 + std::exp(-t)));
  }
  const std::vector<double> w = FitConfidenceLogistic(margin, q, right);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NEAR(w[0], a, 0.15);
  EXPECT_NEAR(w[1], b, 0.06);
  EXPECT_NEAR(w[2], c, 0.06);
  EXPECT_NEAR(CalibratedConfidence(std::vector<double>{a, b, c}, 9.0, 0.99),
              1.0 / (1.0 + std::exp(-(a + b * std::log(10.0) + c * std::log(1.0)))), 1e-12);
  // All right: the two pseudo-signatures keep the fit finite, and the confidence below 1.
  std::vector<bool> all(right.size(), true);
  const std::vector<double> w_all = FitConfidenceLogistic(margin, q, all);
  for (double x : w_all) EXPECT_TRUE(std::isfinite(x));
  EXPECT_LT(CalibratedConfidence(w_all, 10.0, 1.0), 1.0);
  EXPECT_GT(CalibratedConfidence(w_all, 10.0, 1.0), 0.99);
  EXPECT_THROW(FitConfidenceLogistic(margin, q, std::vector<bool>(3)), std::invalid_argument);
  // A weight counts like repeated signatures: the first 2000 draws at weight 3 fit as
  // those draws listed three times (the two pseudo-signatures weigh 1 in both).
  std::vector<double> m3, q3, w3;
  std::vector<bool> r3;
  for (int rep = 0; rep < 3; ++rep)
    for (int i = 0; i < 2000; ++i) {
      m3.push_back(margin[i]);
      q3.push_back(q[i]);
      r3.push_back(right[i]);
    }
  const std::vector<double> m1(margin.begin(), margin.begin() + 2000),
      q1(q.begin(), q.begin() + 2000);
  const std::vector<bool> r1(right.begin(), right.begin() + 2000);
  const std::vector<double> repeated = FitConfidenceLogistic(m3, q3, r3);
  const std::vector<double> weighted =
      FitConfidenceLogistic(m1, q1, r1, std::vector<double>(2000, 3.0));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(weighted[k], repeated[k], 1e-6);
  EXPECT_THROW(FitConfidenceLogistic(m1, q1, r1, std::vector<double>(3, 1.0)),
               std::invalid_argument);
}

TEST(SurfaceClassifierTest, ConfidenceIsTheDatabasesLogisticWhenItHasOne) {
  // Two classes 1 apart, spread 0.5, s_min 0: a signature at the upper template has
  // D = (4, 0) + the common ln 0.25 terms, so the margin is 4 and q = 0; the confidence
  // is the logistic at (M = 4, q = 0), the posterior at T stays available and the class
  // is unchanged.
  TemplateDatabase db;
  db.scales_m = {0.05};
  db.templates = {{SurfaceClass::kSmooth, 1, 5, {-16.0}, {0.5}, {}, {}},
                  {SurfaceClass::kDirt, 1, 5, {-15.0}, {0.5}, {}, {}}};
  ConfidenceTemperature t{SignatureDistance::kGaussian, false, 1.0, 0.0, 2.0, 10, 0.9};
  t.confidence_logistic = {0.5, -1.0, 0.0};
  db.confidence_temperatures = {t};
  ClassifierOptions o;
  o.min_log_spread = 0.0;
  SurfaceClassifier classifier(db, o);
  const Classification c = classifier.Classify(std::vector<double>{std::exp(-15.0)}, {});
  EXPECT_EQ(c.surface, SurfaceClass::kDirt);
  EXPECT_NEAR(c.margin, 4.0, 1e-9);
  EXPECT_NEAR(c.posterior, 1.0 / (1.0 + std::exp(-4.0 / 4.0)), 1e-12);
  EXPECT_NEAR(c.confidence, 1.0 / (1.0 + std::exp(-(0.5 - std::log(5.0)))), 1e-12);
}

// The reliability curve is the held-out accuracy as a non-increasing function of q: on
// held-out signatures drawn with P(right | q) = 1 for q < 1 and 0.5 above, the isotonic fit
// recovers both levels (smoothed as (right + 1) / (n + 2)) and a weight counts like repeated
// signatures; the classifier then reports the posterior times R(q).
TEST(SurfaceClassifierTest, ReliabilityCurveIsTheHeldOutAccuracyAtTheSignaturesDistance) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> q;
  std::vector<bool> right;
  for (int i = 0; i < 4000; ++i) {
    const double qi = 2.0 * u(rng);
    q.push_back(qi);
    right.push_back(qi < 1.0 || u(rng) < 0.5);
  }
  const auto [bound, value] = FitReliability(q, right);
  ASSERT_FALSE(bound.empty());
  for (std::size_t i = 1; i < value.size(); ++i) {
    EXPECT_GT(bound[i], bound[i - 1]);
    EXPECT_LE(value[i], value[i - 1]);
  }
  EXPECT_GT(ReliabilityAt(bound, value, 0.5), 0.99);
  EXPECT_NEAR(ReliabilityAt(bound, value, 1.5), 0.5, 0.06);
  EXPECT_NEAR(ReliabilityAt(bound, value, 50.0), value.back(), 0.0);
  EXPECT_TRUE(std::isnan(ReliabilityAt(bound, value, kNaN)));
  // Two signatures, one right at q = 1 and one wrong at q = 2: steps (1 + 1) / 3 and 1 / 3
  // with the bound between them at 1.5; a weight of 3 on the wrong one is (0 + 1) / 5.
  const std::vector<double> two{1.0, 2.0};
  const auto [b2, v2] = FitReliability(two, {true, false});
  ASSERT_EQ(b2.size(), 2u);
  EXPECT_DOUBLE_EQ(b2[0], 1.5);
  EXPECT_DOUBLE_EQ(v2[0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(v2[1], 1.0 / 3.0);
  const std::vector<double> w{1.0, 3.0};
  EXPECT_DOUBLE_EQ(FitReliability(two, {true, false}, w).second[1], 1.0 / 5.0);
  // A wrong signature at small q and a right one at large q pool into one step.
  const auto [b3, v3] = FitReliability(two, {false, true});
  ASSERT_EQ(v3.size(), 1u);
  EXPECT_DOUBLE_EQ(v3[0], 2.0 / 4.0);
  EXPECT_THROW(FitReliability(two, {true}), std::invalid_argument);

  // In the classifier: two classes 1 apart, spread 0.5, s_min 0; at the upper template
  // q = 0 and the confidence is the posterior times R(0); 1 above it (q = 4), times R(4).
  TemplateDatabase db;
  db.scales_m = {0.05};
  db.templates = {{SurfaceClass::kSmooth, 1, 5, {-16.0}, {0.5}, {}, {}},
                  {SurfaceClass::kDirt, 1, 5, {-15.0}, {0.5}, {}, {}}};
  ConfidenceTemperature t{SignatureDistance::kGaussian, false, 1.0, 0.0, 2.0, 10, 0.9};
  t.reliability_mean_z2 = {1.0, 3.0};
  t.reliability_right = {0.9, 0.4};
  db.confidence_temperatures = {t};
  ClassifierOptions o;
  o.min_log_spread = 0.0;
  SurfaceClassifier classifier(db, o);
  const Classification at = classifier.Classify(std::vector<double>{std::exp(-15.0)}, {});
  EXPECT_EQ(at.surface, SurfaceClass::kDirt);
  EXPECT_NEAR(at.posterior, 1.0 / (1.0 + std::exp(-4.0 / 4.0)), 1e-12);
  EXPECT_NEAR(at.confidence, 0.9 * at.posterior, 1e-12);
  const Classification above = classifier.Classify(std::vector<double>{std::exp(-14.0)}, {});
  EXPECT_NEAR(above.mean_z2, 4.0, 1e-9);
  EXPECT_NEAR(above.confidence, 0.4 * above.posterior, 1e-12);
}

TEST(SurfaceClassifierTest, CommonOffsetDistanceIsTheFullCovarianceGaussian) {
  // Three scales, spreads s' = (0.3, 0.4, 0.5) (s_min 0), common std t = 0.6: the gaussian
  // distance must be e' C^-1 e + ln det C with C = diag(s'^2) + t^2 1 1^T, computed here
  // by Eigen's LDLT, for an offset common to every scale and for an alternating one.
  TemplateDatabase db;
  db.scales_m = {0.02, 0.05, 0.1};
  db.templates = {{SurfaceClass::kDirt, 2, 10, {-16.0, -15.0, -14.0}, {0.3, 0.4, 0.5}, {}, {}},
                  {SurfaceClass::kGravel, 2, 10, {-12.0, -11.0, -10.0}, {0.3, 0.4, 0.5}, {}, {}}};
  db.templates[0].ln_variance_common_std = 0.6;
  ClassifierOptions o;
  o.min_log_spread = 0.0;
  SurfaceClassifier classifier(db, o);
  Eigen::Matrix3d cov = Eigen::Vector3d(0.09, 0.16, 0.25).asDiagonal();
  cov.array() += 0.36;
  for (const Eigen::Vector3d& e :
       {Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(0.5, -0.5, 0.5)}) {
    std::vector<double> v(3);
    for (int k = 0; k < 3; ++k) v[k] = std::exp(db.templates[0].ln_variance_mean[k] + e[k]);
    classifier.Classify(v, {});
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(cov);
    const double expected = e.dot(ldlt.solve(e)) + std::log(cov.determinant());
    EXPECT_NEAR(classifier.distances()[0], expected, 1e-9);
  }
}

TEST(SurfaceClassifierTest, SeparatesSevenPowerLawClassesOnUnseenDraws) {
  // Templates from one seed, evaluation on another: the classes of SevenClasses() are
  // several spreads apart at most scales, so (almost) every draw is classified right.
  const auto classes = SevenClasses();
  SurfaceClassifier classifier(Build(classes, 300, 11), ClassifierOptions{});
  std::mt19937_64 rng(12);
  int right = 0, total = 0;
  for (const auto& c : classes)
    for (int i = 0; i < 200; ++i) {
      const Classification r = classifier.Classify(Draw(c, rng), {});
      right += r.surface == c.surface;
      ++total;
    }
  EXPECT_GE(static_cast<double>(right) / total, 0.97) << right << " of " << total;
}

TEST(SurfaceClassifierTest, LogTermStopsAWideClassFromCapturingANarrowOne) {
  // Class A narrow (s = 0.1), class B wide (s = 1.0), means 0.3 apart at every scale.
  // Bayes (equal priors, Gaussian classes) is what `gaussian` computes; `z` ignores the
  // normalisation and hands A's tail draws to B. Draws from A must be classified better
  // by `gaussian`, and close to the analytic Bayes rate, which for one scale is
  // P(|e| < t) with t where the two likelihoods cross; with 8 independent scales it is
  // near 1.
  std::vector<SyntheticClass> classes{{SurfaceClass::kDirt, 0.002, 0.7, 0.1},
                                      {SurfaceClass::kGravel, 0.002 * std::exp(0.15), 0.7, 1.0}};
  const TemplateDatabase db = Build(classes, 2000, 21);
  ClassifierOptions og;
  og.min_log_spread = 0.0;
  ClassifierOptions oz = og;
  oz.distance = SignatureDistance::kZScored;
  SurfaceClassifier gaussian(db, og), zscored(db, oz);
  std::mt19937_64 rng(22);
  int g_right = 0, z_right = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const auto v = Draw(classes[0], rng);
    g_right += gaussian.Classify(v, {}).surface == SurfaceClass::kDirt;
    z_right += zscored.Classify(v, {}).surface == SurfaceClass::kDirt;
  }
  EXPECT_GT(g_right, z_right);
  EXPECT_GE(static_cast<double>(g_right) / n, 0.99);
}

TEST(SurfaceClassifierTest, SkipsMissingScalesForEveryClassAlike) {
  const auto classes = SevenClasses();
  TemplateDatabase db = Build(classes, 200, 31);
  SurfaceClassifier classifier(db, ClassifierOptions{});
  std::mt19937_64 rng(32);
  auto v = Draw(classes[3], rng);
  v[0] = kNaN;
  v[7] = kNaN;
  const Classification r = classifier.Classify(v, {});
  EXPECT_EQ(r.features, 6);
  EXPECT_EQ(r.surface, SurfaceClass::kMulch);
  // No usable scale: unknown with zero confidence.
  const std::vector<double> none(kScales.size(), kNaN);
  const Classification u = classifier.Classify(none, {});
  EXPECT_EQ(u.surface, SurfaceClass::kUnknown);
  EXPECT_EQ(u.confidence, 0.0);
  EXPECT_TRUE(std::isnan(u.distance));
  // A scale no template measured is left out even when the signature has it.
  db.templates[2].ln_variance_mean[4] = kNaN;
  SurfaceClassifier partial(db, ClassifierOptions{});
  EXPECT_EQ(partial.Classify(Draw(classes[1], rng), {}).features, 7);
}

TEST(SurfaceClassifierTest, ColourSeparatesClassesOfEqualRoughness) {
  // Same roughness law, different chromaticity: shape alone is a coin toss (confidence
  // near 1/2), the colour cue decides.
  TemplateDatabase db;
  db.scales_m = kScales;
  db.colour_features = {"chroma_r", "chroma_g", "ln_texture"};
  TemplateAccumulator acc(kScales, 3);
  std::mt19937_64 rng(41);
  std::normal_distribution<double> noise(0.0, 0.01);
  const SyntheticClass law{SurfaceClass::kGrass, 0.01, 0.5, 0.3};
  for (int i = 0; i < 500; ++i) {
    acc.Add(SurfaceClass::kGrass, Draw(law, rng),
            std::vector<double>{0.28 + noise(rng), 0.45 + noise(rng), -2.0 + noise(rng)});
    acc.Add(SurfaceClass::kMulch, Draw(law, rng),
            std::vector<double>{0.45 + noise(rng), 0.33 + noise(rng), -2.0 + noise(rng)});
  }
  db.templates = acc.Finish();
  ClassifierOptions with;
  with.use_colour = true;
  SurfaceClassifier shape(db, ClassifierOptions{}), colour(db, with);
  int shape_right = 0, colour_right = 0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const auto v = Draw(law, rng);
    const std::vector<double> c{0.28 + noise(rng), 0.45 + noise(rng), -2.0 + noise(rng)};
    shape_right += shape.Classify(v, c).surface == SurfaceClass::kGrass;
    const Classification r = colour.Classify(v, c);
    colour_right += r.surface == SurfaceClass::kGrass;
    EXPECT_EQ(r.features, 11);
  }
  EXPECT_EQ(colour_right, n);
  EXPECT_GT(shape_right, n / 4);
  EXPECT_LT(shape_right, 3 * n / 4);
}

TEST(SurfaceClassifierTest, RejectsMismatchedInputWithTheSizes) {
  TemplateDatabase db = Build(SevenClasses(), 50, 51);
  SurfaceClassifier classifier(db, ClassifierOptions{});
  const std::vector<double> short_signature(3, 1e-6);
  try {
    classifier.Classify(short_signature, {});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("3 variances for 8 template scales"), std::string::npos);
  }
  ClassifierOptions colour;
  colour.use_colour = true;
  try {
    SurfaceClassifier c(db, colour);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no colour statistics"), std::string::npos);
  }
}

}  // namespace
}  // namespace roughscan::core
