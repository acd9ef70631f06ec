// Nearest-template surface classification of a running-averaged multiscale signature.
//
// Features: y_k = ln(variance_k / 1 m^2) per scale k, and optionally the colour cue
// (core/colour_cue.hpp) c_j. Against the template of class c (mean mu, spread s from the
// template runs, s'^2 = s^2 + s_min^2) the distance is
//   gaussian   D_c = sum_k [ (y_k - mu_ck)^2 / s'_ck^2 + ln s'_ck^2 ]
//                  + w sum_j [ (c_j - m_cj)^2 / t'_cj^2 + ln t'_cj^2 ]
//   z          the same without the ln s'^2 terms (z-scored Euclidean)
//   euclidean  sum_k (y_k - mu_ck)^2 + w sum_j (c_j - m_cj)^2
// and the class is the one with the smallest D. A template with a common-offset spread t
// (ln_variance_common_std: a terrain rougher than its class's average lifts every scale
// alike) uses the covariance S + t^2 1 1^T over the scales instead of the diagonal S:
// gaussian and z subtract t^2 (sum_k e_k / s'_k^2)^2 / (1 + t^2 sum_k 1 / s'_k^2) from
// the roughness terms (Sherman-Morrison), gaussian adds ln(1 + t^2 sum_k 1 / s'_k^2)
// (the log-determinant), and q (below) takes the same correction.
//
// Why the logarithm: the classes' variances span four orders of magnitude (a board at
// ~0.1 mm, coarse gravel at ~10 mm), a K-frame average of per-frame variances has a
// spread roughly proportional to its value (each frame's variance is a sum of squares), and
// occlusion and jitter inflate variance by factors; on ln variance all three become
// additive offsets of comparable size at every scale, and a fractal surface is a straight
// line in log-log, so the template is the curve of Fig. 3 itself. Why the spread: scales
// differ in how reliably they separate surfaces (the smallest ones sit near the 1.2 mm/px
// quantisation floor for every smooth class), so each is weighted by its measured
// reliability. Why ln s'^2 (the default): with it, D_c is twice the negative
// log-likelihood of a diagonal Gaussian (up to a constant), so a class whose signatures
// spread widely (grass) does not win every ambiguous frame merely by being wide.
//
// Confidence: the posterior of the chosen class with equal priors and a temperature T,
// p_c = exp(-D_c / 2T) / sum_j exp(-D_j / 2T). With T = 1 and `gaussian` this is the
// likelihood ratio of independent features; but the scales are not independent (nested
// windows over one profile, one running average) and the colour cue of a class can be
// nearly constant, so T = 1 is over-confident (0.9999997 on wrong frames). The database
// therefore carries a T per classifier setting, fitted by `roughscan templates build` on
// the template seeds leave one seed out (FitConfidenceTemperature): on signatures of a
// seed the templates did not see, the mean confidence equals the smoothed accuracy. A
// database without a T for the run's setting gives T = 1 (calibrated() is false).
// Calibrated confidence (databases whose setting has `confidence_logistic`): the posterior
// above answers "which class, given that the signature is one of these templates as
// built", and stays near 1 for a signature of a condition the templates never saw (the
// classes' spreads are narrow, the errors are systematic). Builds of the previous version
// therefore also fitted, on the held-out signatures (leave one condition out), the
// probability that the nearest class is right as a logistic function of two numbers the
// classifier has (builds now fit none: on the transfer's development seed it was more
// confident on wrong signatures, 0.85, than the posterior at a temperature fitted on
// harder held-out folds, 0.68; docs/templates.md):
//   P(right) = 1 / (1 + exp(-(a + b x + c u))),
//   x = ln(1 + M), M = D_second - D_best (the margin, in the distance's units),
//   u = ln(q + 0.01), q = min_c q_c (how far the signature is from its nearest template),
// FitConfidenceLogistic; the confidence reported is then that probability. It does not
// change which class wins.
// Reliability (databases whose setting has a reliability curve, every build since issue 22's
// third round): the posterior answers "which class, if the signature is like the templates'
// own"; how far the signature is from its nearest template says how often that answer holds
// on conditions the templates never saw. The build measures it on its held-out folds (every
// condition alone and every subset of up to half of them held out together, each subset
// size weighing the same): R(q), the fraction of held-out signatures whose nearest template
// was right, as a non-increasing function of their q (FitReliability, a weighted isotonic
// fit, Laplace-smoothed per step). The confidence reported is then
//   posterior at T x R(q):
// low when the signature sits between two classes (small margin, the posterior) or far from
// the template it is nearest (large q, R). In the shipped mixed database, roughness alone,
// R falls from 1.00-0.98 below q = 1.1 to 0.69-0.75 between q = 1.1 and 8 (docs/templates.md).
// Unknown: a signature far from every template is not forced into the nearest class. Its
// mean squared z-score against template c, q_c = sum_k w_k (f_k - mu_ck)^2 / s'_ck^2 /
// sum_k w_k (w = 1 for roughness, colour_weight for colour), is compared with the
// database's threshold for the setting (ConfidenceTemperature::unknown_mean_z2, the 99th
// percentile of q on held-out signatures); when min_c q_c exceeds it the class is
// kUnknown and `unknown` is set (the nearest class and its confidence are still given).
// A feature takes part only when the signature has it and every template has a mean for
// it, so all classes are compared on the same terms.
#pragma once

#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "core/base/surface_class.hpp"
#include "core/classify/classification_config.hpp"
#include "core/classify/template_database.hpp"

namespace roughscan::core {

struct ClassifierOptions {
  SignatureDistance distance = SignatureDistance::kGaussian;
  bool use_colour = false;
  double colour_weight = 1.0;
  double min_log_spread = 0.05;
  // Apply the database's unknown threshold for this setting (when it has one).
  bool unknown_rule = true;

  // From the scenario section; throws ConfigError on an unknown distance name.
  static ClassifierOptions FromConfig(const ClassificationConfig& config);
};

struct Classification {
  SurfaceClass surface = SurfaceClass::kUnknown;  // kUnknown when no feature was usable
  double confidence = 0.0;                        // posterior of `surface`, 0..1
  double distance = 0.0;                          // D of the chosen class (NaN when unknown)
  double margin = 0.0;     // D of the runner-up minus D of the chosen class (NaN: one class)
  double posterior = 0.0;  // posterior of `surface` at the temperature (= confidence
                           // unless the database has a calibrated confidence model)
  int features = 0;        // terms that entered the distance
  // Far from every template (see above): `surface` is kUnknown, `nearest` the nearest class.
  bool unknown = false;
  SurfaceClass nearest = SurfaceClass::kUnknown;
  double mean_z2 = 0.0;  // min over templates of q_c (NaN when no feature was usable)
};

class SurfaceClassifier {
 public:
  // Throws std::invalid_argument when colour is requested but the database has none.
  SurfaceClassifier(TemplateDatabase database, const ClassifierOptions& options);

  // `variance_m2` per scale of the database (NaN: missing), `colour` per colour feature
  // of the database (empty: shape only for this signature). Allocates nothing.
  // Throws std::invalid_argument on a size mismatch.
  Classification Classify(std::span<const double> variance_m2, std::span<const double> colour);

  // Distances of the last Classify, one per template (NaN before the first).
  std::span<const double> distances() const { return distances_; }
  // q_c of the last Classify, one per template.
  std::span<const double> mean_z2() const { return mean_z2_; }
  // The unknown threshold in use (0: none).
  double unknown_mean_z2() const { return unknown_mean_z2_; }
  // The reliability curve in use (empty: none; see above).
  std::span<const double> reliability_mean_z2() const { return reliability_q_; }
  // The calibrated confidence model in use ({a, b, c}; empty: the posterior is reported).
  std::span<const double> confidence_logistic() const { return logistic_; }
  // The confidence temperature in use, and whether the database supplied it.
  double temperature() const { return temperature_; }
  bool calibrated() const { return calibrated_; }
  const TemplateDatabase& database() const { return database_; }
  const ClassifierOptions& options() const { return options_; }

 private:
  TemplateDatabase database_;
  ClassifierOptions options_;
  // Per template, per feature (scales first, then colour): mean, 1/s'^2 and ln s'^2.
  std::vector<std::vector<double>> mean_, inv_var_, log_var_;
  std::vector<double> common_var_;   // per template, ln_variance_common_std^2
  std::vector<bool> feature_known_;  // every template has a mean for the feature
  std::vector<double> features_;     // the signature's features
  std::vector<double> distances_, mean_z2_;
  double temperature_ = 1.0;
  double unknown_mean_z2_ = 0.0;
  std::vector<double> logistic_;
  std::vector<double> reliability_q_, reliability_right_;
  bool calibrated_ = false;
};

// The calibrated confidence P(right) = 1 / (1 + exp(-(a + b ln(1 + margin) + c ln(q + 0.01))))
// for `logistic` = {a, b, c} (see above); NaN margin or q give NaN.
double CalibratedConfidence(std::span<const double> logistic, double margin, double mean_z2);

// Fits {a, b, c} of CalibratedConfidence by maximum likelihood (Newton's method) to
// held-out signatures: their margin, min q and whether the nearest template was right.
// Two pseudo-signatures at the mean (x, u), one right and one wrong, keep the fit finite
// when every held-out signature is right (or wrong), as the temperature's (right + 1) /
// (n + 2) does. `weight` (empty: all 1) weighs each signature's log-likelihood, as if it
// were listed that many times (the pseudo-signatures weigh 1). Non-finite entries and weights <= 0
// are skipped. Throws std::invalid_argument on mismatched sizes or no finite entry.
std::vector<double> FitConfidenceLogistic(std::span<const double> margin,
                                          std::span<const double> mean_z2,
                                          const std::vector<bool>& right,
                                          std::span<const double> weight = {});

// R(q) of a reliability curve (steps: `right[i]` for q <= `mean_z2[i]`, the last beyond);
// NaN for a NaN q or an empty curve.
double ReliabilityAt(std::span<const double> mean_z2, std::span<const double> right, double q);

// The reliability curve of held-out signatures: their min q, whether their nearest template
// was right and (empty: all 1) a weight each. Weighted isotonic regression (pool adjacent
// violators, ties pooled) of right on q, non-increasing; each step's value is then smoothed as
// (weighted right + 1) / (weight + 2), as the temperature's accuracy is, and the steps
// kept non-increasing. Returns {mean_z2 upper bounds, right}: the upper bound of a step is
// the midpoint between its largest q and the next step's smallest (the last step's: its
// largest q). Non-finite q and weights <= 0 are skipped. Throws std::invalid_argument on
// mismatched sizes or no usable signature.
std::pair<std::vector<double>, std::vector<double>> FitReliability(
    std::span<const double> mean_z2, const std::vector<bool>& right,
    std::span<const double> weight = {});

// Posterior of the nearest template at temperature T from one signature's distances
// (NaN entries ignored): 1 / sum_j exp(-(D_j - D_min) / 2T).
double ConfidenceAt(std::span<const double> distances, double temperature);

// The temperature at which the mean confidence of the given signatures (their distances
// to every template, as Classify computes them) equals their Laplace-smoothed accuracy
// (right + 1) / (n + 2), right counting the signatures whose nearest template is
// `truth[i]` (an index into the templates). The mean confidence falls monotonically from
// 1 (T -> 0) to 1 / templates (T -> infinity), so the root is unique; it is found by
// bisection on ln T in [1e-3, 1e6] and clamped there. Smoothing keeps T finite when every
// held-out signature is right. `weight` (empty: all 1) counts each signature as if it were
// listed that many times. Throws std::invalid_argument on empty or mismatched input.
double FitConfidenceTemperature(const std::vector<std::vector<double>>& distances,
                                const std::vector<int>& truth, std::span<const double> weight = {});

}  // namespace roughscan::core
