#include "core/classify/surface_classifier.hpp"
#include "core/base/math.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace roughscan::core {

namespace {
using core::kNaN;  // core/base/math.hpp
}  // namespace

ClassifierOptions ClassifierOptions::FromConfig(const ClassificationConfig& config) {
  ClassifierOptions o;
  o.distance = config.distance;
  o.use_colour = config.colour;
  o.colour_weight = config.colour_weight;
  o.min_log_spread = config.min_log_spread;
  return o;
}

SurfaceClassifier::SurfaceClassifier(TemplateDatabase database, const ClassifierOptions& options)
    : database_(std::move(database)), options_(options) {
  database_.Validate("template database");
  if (options_.use_colour && !database_.has_colour())
    throw std::invalid_argument(
        "colour classification requested but the template database has no colour statistics "
        "(rebuild it with `roughscan templates build`)");
  const std::size_t scales = database_.scales_m.size();
  const std::size_t colours = options_.use_colour ? database_.colour_features.size() : 0;
  const std::size_t n = scales + colours;
  const double floor2 = options_.min_log_spread * options_.min_log_spread;

  // Precompute each template's per-feature mean, inverse variance and log variance.
  feature_known_.assign(n, true);
  for (const SurfaceTemplate& t : database_.templates) {
    std::vector<double> mean(n), inv(n), logv(n);
    for (std::size_t k = 0; k < n; ++k) {
      const bool shape = k < scales;
      const double mu = shape ? t.ln_variance_mean[k] : t.colour_mean[k - scales];
      double sd = shape ? t.ln_variance_std[k] : t.colour_std[k - scales];
      if (!std::isfinite(sd)) sd = 0.0;
      const double var = sd * sd + floor2;
      mean[k] = mu;
      if (!std::isfinite(mu)) feature_known_[k] = false;
      // A zero floor and a zero spread: the feature cannot be weighed; leave it out.
      if (!(var > 0) && options_.distance != SignatureDistance::kEuclidean)
        feature_known_[k] = false;
      inv[k] = var > 0 ? 1.0 / var : 0.0;
      logv[k] = var > 0 ? std::log(var) : 0.0;
    }
    common_var_.push_back(t.ln_variance_common_std * t.ln_variance_common_std);
    mean_.push_back(std::move(mean));
    inv_var_.push_back(std::move(inv));
    log_var_.push_back(std::move(logv));
  }
  features_.assign(n, kNaN);
  distances_.assign(database_.templates.size(), kNaN);
  mean_z2_.assign(database_.templates.size(), kNaN);
  // The confidence temperature fitted for exactly this setting, if the database has one.
  for (const ConfidenceTemperature& t : database_.confidence_temperatures)
    if (t.distance == options_.distance && t.colour == options_.use_colour &&
        std::abs(t.colour_weight - options_.colour_weight) <= 1e-12 &&
        std::abs(t.min_log_spread - options_.min_log_spread) <= 1e-12) {
      temperature_ = t.temperature;
      calibrated_ = true;
      if (options_.unknown_rule) unknown_mean_z2_ = t.unknown_mean_z2;
      logistic_ = t.confidence_logistic;
      reliability_q_ = t.reliability_mean_z2;
      reliability_right_ = t.reliability_right;
    }
}

double ConfidenceAt(std::span<const double> distances, double temperature) {
  double best = std::numeric_limits<double>::infinity();
  for (double d : distances)
    if (std::isfinite(d)) best = std::min(best, d);
  if (!std::isfinite(best)) return kNaN;
  double sum = 0.0;
  for (double d : distances)
    if (std::isfinite(d)) sum += std::exp(-0.5 * (d - best) / temperature);
  return 1.0 / sum;
}

double FitConfidenceTemperature(const std::vector<std::vector<double>>& distances,
                                const std::vector<int>& truth, std::span<const double> weight) {
  if (distances.empty() || distances.size() != truth.size() ||
      (!weight.empty() && weight.size() != truth.size()))
    throw std::invalid_argument("FitConfidenceTemperature: " + std::to_string(distances.size()) +
                                " signatures, " + std::to_string(truth.size()) + " labels and " +
                                std::to_string(weight.size()) + " weights");
  const auto w = [&](std::size_t i) { return weight.empty() ? 1.0 : weight[i]; };
  // Accuracy of the nearest template, smoothed (weights count like repeated signatures).
  double right = 0, n = 0;
  for (std::size_t i = 0; i < distances.size(); ++i) {
    const auto& d = distances[i];
    std::size_t best = 0;
    for (std::size_t c = 1; c < d.size(); ++c)
      if (d[c] < d[best]) best = c;
    right += w(i) * (static_cast<int>(best) == truth[i]);
    n += w(i);
  }
  const double target = (right + 1.0) / (n + 2.0);
  const auto mean_confidence = [&](double t) {
    double sum = 0;
    for (std::size_t i = 0; i < distances.size(); ++i) sum += w(i) * ConfidenceAt(distances[i], t);
    return sum / n;
  };
  // Bisection on ln T: mean_confidence decreases with T.
  double lo = std::log(1e-3), hi = std::log(1e6);
  if (mean_confidence(std::exp(lo)) <= target) return std::exp(lo);
  if (mean_confidence(std::exp(hi)) >= target) return std::exp(hi);
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mean_confidence(std::exp(mid)) > target)
      lo = mid;
    else
      hi = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

double ReliabilityAt(std::span<const double> mean_z2, std::span<const double> right, double q) {
  if (mean_z2.empty() || mean_z2.size() != right.size() || std::isnan(q)) return kNaN;
  const auto it = std::lower_bound(mean_z2.begin(), mean_z2.end(), q);
  return it == mean_z2.end() ? right.back() : right[static_cast<std::size_t>(it - mean_z2.begin())];
}

std::pair<std::vector<double>, std::vector<double>> FitReliability(std::span<const double> mean_z2,
                                                                   const std::vector<bool>& right,
                                                                   std::span<const double> weight) {
  if (mean_z2.size() != right.size() || (!weight.empty() && weight.size() != right.size()))
    throw std::invalid_argument("FitReliability: " + std::to_string(mean_z2.size()) +
                                " distances, " + std::to_string(right.size()) + " labels, " +
                                std::to_string(weight.size()) + " weights");
  // The usable signatures in order of q.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < mean_z2.size(); ++i)
    if (std::isfinite(mean_z2[i]) && (weight.empty() || weight[i] > 0)) order.push_back(i);
  if (order.empty()) throw std::invalid_argument("FitReliability: no usable signature");
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return mean_z2[a] < mean_z2[b]; });
  // Pool adjacent violators for a non-increasing fit: a step is merged with the one before
  // while its mean is not below it (ties pool too, so a run of right signatures is one
  // step, not many of one each). Signatures of equal q share a step.
  struct Step {
    double right = 0, weight = 0, q_min = 0, q_max = 0;
  };
  std::vector<Step> steps;
  for (std::size_t i : order) {
    const double w = weight.empty() ? 1.0 : weight[i];
    const double y = right[i] ? 1.0 : 0.0;
    if (!steps.empty() && steps.back().q_max == mean_z2[i]) {
      steps.back().right += w * y;
      steps.back().weight += w;
    } else {
      steps.push_back({w * y, w, mean_z2[i], mean_z2[i]});
    }
    while (steps.size() > 1) {
      const Step& b = steps.back();
      Step& a = steps[steps.size() - 2];
      if (a.right / a.weight > b.right / b.weight) break;
      a.right += b.right;
      a.weight += b.weight;
      a.q_max = b.q_max;
      steps.pop_back();
    }
  }
  // Smoothed values, kept non-increasing; upper bounds between steps.
  std::vector<double> q, r;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    double value = (steps[k].right + 1.0) / (steps[k].weight + 2.0);
    if (!r.empty()) value = std::min(value, r.back());
    q.push_back(k + 1 < steps.size() ? 0.5 * (steps[k].q_max + steps[k + 1].q_min)
                                     : steps[k].q_max);
    r.push_back(value);
  }
  return {std::move(q), std::move(r)};
}

namespace {
// The logistic model's inputs (see the header).
double MarginFeature(double margin) { return std::log1p(std::max(0.0, margin)); }
double DistanceFeature(double mean_z2) { return std::log(std::max(0.0, mean_z2) + 0.01); }
double Sigmoid(double t) { return 1.0 / (1.0 + std::exp(-t)); }
}  // namespace

double CalibratedConfidence(std::span<const double> logistic, double margin, double mean_z2) {
  if (logistic.size() != 3 || !std::isfinite(margin) || !std::isfinite(mean_z2)) return kNaN;
  return Sigmoid(logistic[0] + logistic[1] * MarginFeature(margin) +
                 logistic[2] * DistanceFeature(mean_z2));
}

std::vector<double> FitConfidenceLogistic(std::span<const double> margin,
                                          std::span<const double> mean_z2,
                                          const std::vector<bool>& right,
                                          std::span<const double> weight) {
  if (margin.size() != mean_z2.size() || margin.size() != right.size() ||
      (!weight.empty() && weight.size() != margin.size()))
    throw std::invalid_argument("FitConfidenceLogistic: " + std::to_string(margin.size()) +
                                " margins, " + std::to_string(mean_z2.size()) + " distances, " +
                                std::to_string(right.size()) + " labels, " +
                                std::to_string(weight.size()) + " weights");
  // Design rows (1, x, u), labels and weights; then the two pseudo-signatures at the
  // (weighted) mean, of weight 1 each.
  std::vector<std::array<double, 3>> rows;
  std::vector<double> y, wt;
  double mx = 0, mu = 0, total = 0;
  for (std::size_t i = 0; i < margin.size(); ++i) {
    const double wi = weight.empty() ? 1.0 : weight[i];
    if (!std::isfinite(margin[i]) || !std::isfinite(mean_z2[i]) || !(wi > 0)) continue;
    rows.push_back({1.0, MarginFeature(margin[i]), DistanceFeature(mean_z2[i])});
    y.push_back(right[i] ? 1.0 : 0.0);
    wt.push_back(wi);
    mx += wi * rows.back()[1];
    mu += wi * rows.back()[2];
    total += wi;
  }
  if (rows.empty()) throw std::invalid_argument("FitConfidenceLogistic: no finite signature");
  mx /= total;
  mu /= total;
  const double pseudo = 1.0;  // one signature each, whatever the weights
  for (const double label : {1.0, 0.0}) {
    rows.push_back({1.0, mx, mu});
    y.push_back(label);
    wt.push_back(pseudo);
  }
  // Newton's method on the log-likelihood; a tiny ridge keeps the Hessian invertible when
  // a feature does not vary. Converges in a few steps from w = 0 (the problem is convex).
  std::array<double, 3> w{0, 0, 0};
  for (int it = 0; it < 100; ++it) {
    std::array<double, 3> g{0, 0, 0};
    std::array<std::array<double, 3>, 3> h{};
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      const double p = Sigmoid(w[0] * r[0] + w[1] * r[1] + w[2] * r[2]);
      for (int a = 0; a < 3; ++a) {
        g[a] += wt[i] * (p - y[i]) * r[a];
        for (int b = 0; b < 3; ++b) h[a][b] += wt[i] * p * (1 - p) * r[a] * r[b];
      }
    }
    for (int a = 0; a < 3; ++a) h[a][a] += 1e-9 * (total + 2 * pseudo);
    // Solve h * step = g (3x3, Cramer's rule).
    const auto det3 = [](const std::array<std::array<double, 3>, 3>& m) {
      return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
             m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
             m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    };
    const double det = det3(h);
    if (!(std::abs(det) > 0)) break;
    std::array<double, 3> step{};
    for (int c = 0; c < 3; ++c) {
      auto m = h;
      for (int a = 0; a < 3; ++a) m[a][c] = g[a];
      step[c] = det3(m) / det;
    }
    double change = 0;
    for (int a = 0; a < 3; ++a) {
      w[a] -= step[a];
      change = std::max(change, std::abs(step[a]));
    }
    if (change < 1e-10) break;
  }
  return {w[0], w[1], w[2]};
}

Classification SurfaceClassifier::Classify(std::span<const double> variance_m2,
                                           std::span<const double> colour) {
  const std::size_t scales = database_.scales_m.size();
  if (variance_m2.size() != scales)
    throw std::invalid_argument(
        "SurfaceClassifier::Classify: " + std::to_string(variance_m2.size()) + " variances for " +
        std::to_string(scales) + " template scales");
  const std::size_t colours = features_.size() - scales;
  if (!colour.empty() && colour.size() != database_.colour_features.size())
    throw std::invalid_argument("SurfaceClassifier::Classify: " + std::to_string(colour.size()) +
                                " colour features, the database has " +
                                std::to_string(database_.colour_features.size()));

  // The signature's features: ln variance per scale, then the colour cue.
  for (std::size_t k = 0; k < scales; ++k) features_[k] = LogVariance(variance_m2[k]);
  for (std::size_t j = 0; j < colours; ++j)
    features_[scales + j] = colour.empty() ? kNaN : colour[j];

  // D_c over the features every template and the signature have.
  Classification out;
  int used = 0;
  for (std::size_t c = 0; c < distances_.size(); ++c) {
    double d = 0.0, z2 = 0.0, weight = 0.0;
    double sum_e = 0.0, sum_inv = 0.0;  // over the roughness scales, for the common offset
    used = 0;
    for (std::size_t k = 0; k < features_.size(); ++k) {
      if (!feature_known_[k] || !std::isfinite(features_[k])) continue;
      const double w = k < scales ? 1.0 : options_.colour_weight;
      const double e = features_[k] - mean_[c][k];
      z2 += w * e * e * inv_var_[c][k];
      weight += w;
      if (k < scales) {
        sum_e += e * inv_var_[c][k];
        sum_inv += inv_var_[c][k];
      }
      switch (options_.distance) {
        case SignatureDistance::kGaussian:
          d += w * (e * e * inv_var_[c][k] + log_var_[c][k]);
          break;
        case SignatureDistance::kZScored:
          d += w * e * e * inv_var_[c][k];
          break;
        case SignatureDistance::kEuclidean:
          d += w * e * e;
          break;
      }
      ++used;
    }
    // The common offset (Sherman-Morrison): with covariance S + t^2 1 1^T over the scales,
    // e' (S + t^2 1 1^T)^-1 e = e' S^-1 e - t^2 (1' S^-1 e)^2 / (1 + t^2 1' S^-1 1) and
    // ln det grows by ln(1 + t^2 1' S^-1 1).
    const double t2 = common_var_[c];
    if (t2 > 0 && sum_inv > 0 && options_.distance != SignatureDistance::kEuclidean) {
      const double denom = 1.0 + t2 * sum_inv;
      const double quad = t2 * sum_e * sum_e / denom;
      z2 -= quad;
      d -= quad;
      if (options_.distance == SignatureDistance::kGaussian) d += std::log(denom);
    }
    distances_[c] = d;
    mean_z2_[c] = weight > 0 ? z2 / weight : kNaN;
  }
  out.features = used;
  if (used == 0 || distances_.empty()) {
    out.distance = kNaN;
    out.margin = kNaN;
    return out;
  }

  // The nearest template, the runner-up, and the posterior exp(-D/2T) / sum exp(-D/2T),
  // evaluated relative to the best so it cannot underflow.
  std::size_t best = 0;
  for (std::size_t c = 1; c < distances_.size(); ++c)
    if (distances_[c] < distances_[best]) best = c;
  double second = std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (std::size_t c = 0; c < distances_.size(); ++c) {
    sum += std::exp(-0.5 * (distances_[c] - distances_[best]) / temperature_);
    if (c != best && distances_[c] < second) second = distances_[c];
  }
  out.surface = database_.templates[best].surface;
  out.distance = distances_[best];
  out.margin = std::isfinite(second) ? second - distances_[best] : kNaN;
  out.posterior = 1.0 / sum;
  out.confidence = out.posterior;
  out.nearest = out.surface;
  // Far from every template: unknown rather than a confident wrong class.
  out.mean_z2 = *std::min_element(mean_z2_.begin(), mean_z2_.end());
  // The calibrated confidence, where the database has the model and there is a runner-up.
  if (!logistic_.empty() && std::isfinite(out.margin))
    out.confidence = CalibratedConfidence(logistic_, out.margin, out.mean_z2);
  // The posterior discounted by how often the nearest template is right this far from it.
  else if (!reliability_q_.empty() && std::isfinite(out.mean_z2))
    out.confidence = out.posterior * ReliabilityAt(reliability_q_, reliability_right_, out.mean_z2);
  if (unknown_mean_z2_ > 0 && out.mean_z2 > unknown_mean_z2_) {
    out.unknown = true;
    out.surface = SurfaceClass::kUnknown;
  }
  return out;
}

}  // namespace roughscan::core
