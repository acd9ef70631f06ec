#include "app/profile_report.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "app/profile_parameters_json.hpp"
#include "core/base/math.hpp"

namespace roughscan::app {

namespace {

using core::kNaN;  // core/base/math.hpp

// Per-frame variances of one kind: the estimate (less the floor when subtracted) or the
// ground truth.
std::vector<std::vector<double>> FrameVariances(const std::vector<eval::FrameScore>& frames,
                                                bool truth, bool subtract_floor) {
  std::vector<std::vector<double>> out;
  for (const eval::FrameScore& f : frames) {
    if (!f.has_measurement) continue;
    std::vector<double> v = truth ? f.ground_variance_m2 : f.est_variance_m2;
    if (!truth && subtract_floor)
      for (std::size_t k = 0; k < v.size() && k < f.noise_floor_variance_m2.size(); ++k)
        if (std::isfinite(f.noise_floor_variance_m2[k])) v[k] -= f.noise_floor_variance_m2[k];
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace

void ProfileParameterObserver::Mean::Add(const core::ProfileParameters& p) {
  const std::array<double, 8> v = ProfileParameterValues(p);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::isfinite(v[i])) sum[i] += v[i], ++count[i];
}

Json ProfileParameterObserver::Mean::ToJson(int profiles) const {
  Json j;
  for (std::size_t i = 0; i < sum.size(); ++i)
    j[kProfileParameterKeys[i]] = count[i] > 0 ? Json(sum[i] / count[i]) : Json(nullptr);
  j["profiles"] = profiles;
  return j;
}

void ProfileParameterObserver::OnFrame(const core::Frame&, const core::FrameResult* result,
                                       const core::FrameTiming&) {
  if (!result || !result->has_measurement) return;
  // Each stripe's measured profile and, paired, the truth at its measured positions.
  for (std::size_t s = 0; s < result->profiles.size(); ++s) {
    const core::Profile& profile = result->profiles[s];
    const core::ProfileParameters measured =
        core::ComputeProfileParameters(profile.lateral_m, profile.height_m);
    if (measured.samples == 0) continue;
    if (truth_) {
      truth_->TrueProfile(static_cast<int>(s), profile.lateral_m, true_height_m_);
      for (std::size_t i = 0; i < true_height_m_.size(); ++i)
        if (!std::isfinite(profile.height_m[i])) true_height_m_[i] = kNaN;
      const core::ProfileParameters truth =
          core::ComputeProfileParameters(profile.lateral_m, true_height_m_);
      if (truth.samples == 0) continue;  // paired: both or neither
      true_.Add(truth);
    }
    measured_.Add(measured);
    ++profiles_;
  }
}

void ProfileParameterObserver::AddToReport(const Scenario& scenario, const eval::RunScores& scores,
                                           const std::vector<eval::FrameScore>& frames,
                                           Json& report) const {
  // Profile parameters: the means over the measured profiles, and over their truth.
  Json& p = report["profile_parameters"];
  p["standard"] = "ISO 4287 / ISO 25178-2 style, docs/roughness.md";
  p["profiles"] = profiles_;
  p["measured"] = measured_.ToJson(profiles_);
  p["true"] = truth_ ? true_.ToJson(profiles_) : Json(nullptr);
  // The scaling exponent of the estimate (the headline's correction) and of the ground truth.
  Json& e = report["scaling_exponent"];
  const bool subtract = scores.correction == core::NoiseCorrection::kSubtract;
  e["measured"] = Json(ScalingExponentJson(
      core::FitScalingExponent(scores.scales_m, FrameVariances(frames, false, subtract))));
  e["true"] = scores.has_truth ? Json(ScalingExponentJson(core::FitScalingExponent(
                                     scores.scales_m, FrameVariances(frames, true, false))))
                               : Json(nullptr);
  e["scenario_hurst"] = scenario.terrain.base.type == sim::TerrainSurface::kFbm
                            ? Json(scenario.terrain.base.hurst)
                            : Json(nullptr);
}

}  // namespace roughscan::app
