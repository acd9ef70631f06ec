#include "app/profile_parameters_json.hpp"

#include <cmath>

namespace roughscan::app {

nlohmann::json NumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

std::array<double, 8> ProfileParameterValues(const core::ProfileParameters& p) {
  return {p.ra_m,      p.rq_m,
          p.rsk,       p.rku,
          p.rz_m,      p.correlation_length_m,
          p.psd_slope, (-p.psd_slope - 1.0) / 2.0};
}

nlohmann::json ScalingExponentJson(const core::ScalingExponent& e) {
  nlohmann::json j;
  j["slope"] = NumberOrNull(e.slope);
  j["ci95"] = nlohmann::json::array({NumberOrNull(e.ci_low), NumberOrNull(e.ci_high)});
  j["scales"] = e.scales;
  j["blocks"] = e.blocks;
  return j;
}

void AddProfileParametersJson(std::span<const double> x_m, std::span<const double> z_m,
                              const core::ProfileSummary& summary, nlohmann::json& doc) {
  const core::MultiscaleResult& result = summary.multiscale;
  const std::array<double, 8> v = ProfileParameterValues(core::ComputeProfileParameters(x_m, z_m));
  nlohmann::json& p = doc["profile_parameters"];
  for (std::size_t i = 0; i < v.size(); ++i) p[kProfileParameterKeys[i]] = NumberOrNull(v[i]);
  doc["scaling_exponent"] =
      ScalingExponentJson(core::FitProfileScalingExponent(result.scales_m, result.variance_m2,
                                                          summary.block_variance_m2));
}

}  // namespace roughscan::app
