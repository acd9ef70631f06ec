// The run's stripe-visibility diagnosis (issue 24, item 4): when the laser, at the most the
// exposure loop may give it, is too weak for the ambient light, the run says so once, with
// the numbers (rows found, the exposure meter's stripe contrast, the laser power, the sun,
// and the power the laser-power study gives), instead of a report of missing scales.
// StripeVisibilityObserver collects the numbers from the frame loop; the diagnosis itself
// is the pure function DiagnoseStripeVisibility; AddStripeVisibility writes it into
// report.json as `exposure` (its `warning` is null when the stripe was seen).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/measure/frame_loop.hpp"

namespace roughscan::app {

// What the run saw of the stripe (laser-on frames the pipeline searched).
struct StripeVisibilityInput {
  std::int64_t rows_searched = 0;
  std::int64_t rows_found = 0;       // rows where the pipeline found a stripe centre
  double stripe_contrast = 0.0;      // median of the frames' meter contrast (NaN: none)
  double laser_power_mw = 0.0;       // median of the frames' laser power (0: unknown)
  double configured_power_mw = 0.0;  // sensor.laser.power_mw
  double sun_w_m2 = 0.0;             // direct sun (lighting.sun.irradiance_w_m2)
  double bandpass_nm = 0.0;          // sensor.camera.bandpass_nm (0: none)
};

struct StripeVisibility {
  double rows_found_fraction = 0.0;  // NaN when no row was searched
  std::string warning;               // one line; empty when the stripe was seen
};

// The laser-power study (docs/studies.md, scenarios/sweeps/laser_power.yaml and
// laser_exposure.yaml, re-run with the stripe-aware loop at c199ac4): the smallest power for
// 95 % of rows at 1000 W/m^2, one stripe, behind a 10 nm filter (24.3 mW) and without one
// (none up to 50 mW: 91 % of rows there, so 50 is a lower bound).
inline constexpr double kStudySunW_m2 = 1000.0;
inline constexpr double kStudyFilteredPowerMw = 24.3;
inline constexpr double kStudyUnfilteredPowerMw = 50.0;

// The study's power scaled linearly to another sun (W/m^2, the scenario's irradiance): the
// background the stripe must outshine grows with the sun. At 800 W/m^2 with the filter it
// gives 19 mW; 20 mW finds the quickstart's stripe on 99.4 % of rows (30 frames, 555e23b).
double StudyPowerMw(bool filtered, double sun_w_m2);

// Below this fraction of rows found the stripe counts as not visible.
inline constexpr double kVisibleRowsFraction = 0.5;

// The diagnosis: a warning when fewer than kVisibleRowsFraction of the searched rows held a
// stripe while the laser ran at (at least 95 % of) its configured power, so that no
// setting of the loop could have made it brighter.
StripeVisibility DiagnoseStripeVisibility(const StripeVisibilityInput& in);

// Collects StripeVisibilityInput's per-frame numbers.
class StripeVisibilityObserver : public core::FrameObserver {
 public:
  void OnFrame(const core::Frame& frame, const core::FrameResult* result,
               const core::FrameTiming& timing) override;
  // The input so far, with the scenario's part (`configured_power_mw`, sun, filter) set.
  StripeVisibilityInput Input(double configured_power_mw, double sun_w_m2,
                              double bandpass_nm) const;

 private:
  std::int64_t rows_searched_ = 0, rows_found_ = 0;
  std::vector<double> contrast_, power_mw_;
};

// report["exposure"] = {rows_found_fraction, stripe_contrast, laser_power_mw, warning}; and
// the warning printed to `out` (one line) when there is one and `out` is not null.
void AddStripeVisibility(const StripeVisibilityInput& in, nlohmann::ordered_json& report,
                         std::FILE* out);

}  // namespace roughscan::app
