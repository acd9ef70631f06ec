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
