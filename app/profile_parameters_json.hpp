// The profile parameters and the scaling exponent (core/measure/profile_parameters.hpp) as
// JSON: the keys report.json's `profile_parameters` and `roughscan analyze` share
// (docs/roughness.md, "Profile parameters and the scaling exponent"). Core only.
#pragma once

#include <array>
#include <span>

#include <nlohmann/json.hpp>

#include "core/measure/multiscale_variance.hpp"
#include "core/measure/noise_floor.hpp"
#include "core/measure/profile_parameters.hpp"

namespace roughscan::app {

// A JSON number, or null for NaN and infinities.
nlohmann::json NumberOrNull(double v);

// The keys of one parameter set, in report order.
inline constexpr std::array<const char*, 8> kProfileParameterKeys = {
    "ra_m", "rq_m", "rsk", "rku", "rz_m", "correlation_length_m", "psd_slope", "psd_hurst"};

// The values in kProfileParameterKeys order; psd_hurst = (-psd_slope - 1) / 2.
std::array<double, 8> ProfileParameterValues(const core::ProfileParameters& p);

// {slope, ci95: [low, high], scales, blocks}; null for what is NaN.
nlohmann::json ScalingExponentJson(const core::ScalingExponent& e);

// What `analyze` adds to one profile's object: `profile_parameters` (the keys above) and
// `scaling_exponent` of its summary: the whole profile's slope, its interval from the
// summary's consecutive blocks (core::FitProfileScalingExponent; ci95 null when fewer than
// two blocks hold a slope).
void AddProfileParametersJson(std::span<const double> x_m, std::span<const double> z_m,
                              const core::ProfileSummary& summary, nlohmann::json& doc);

}  // namespace roughscan::app
