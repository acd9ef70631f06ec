#include "app/stripe_visibility.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "app/text_format.hpp"
#include "core/base/math.hpp"
#include "core/measure/exposure_control.hpp"

namespace roughscan::app {

namespace {

using core::kNaN;  // core/base/math.hpp

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

double StudyPowerMw(bool filtered, double sun_w_m2) {
  const double study_mw = filtered ? kStudyFilteredPowerMw : kStudyUnfilteredPowerMw;
  return study_mw * std::max(sun_w_m2, 0.0) / kStudySunW_m2;
}

StripeVisibility DiagnoseStripeVisibility(const StripeVisibilityInput& in) {
  StripeVisibility v;
  if (in.rows_searched <= 0) {
    v.rows_found_fraction = kNaN;
    return v;
  }
  v.rows_found_fraction =
      static_cast<double>(in.rows_found) / static_cast<double>(in.rows_searched);
  // Visible, or the loop had dimmed the laser (so more power was there to give).
  const double power_mw = in.laser_power_mw > 0 ? in.laser_power_mw : in.configured_power_mw;
  if (v.rows_found_fraction >= kVisibleRowsFraction || power_mw < 0.95 * in.configured_power_mw)
    return v;
  // The study's power at 1000 W/m^2 for this optics; the sun's share scales with the sun.
  const bool filtered = in.bandpass_nm > 0;
  const double study_mw = filtered ? kStudyFilteredPowerMw : kStudyUnfilteredPowerMw;
  std::string line = "stripe not visible: found on " +
                     Printf("%.0f", 100.0 * v.rows_found_fraction) + " % of rows";
  if (std::isfinite(in.stripe_contrast))
    line += ", stripe contrast " + Printf("%.1f", in.stripe_contrast) + " (a row needs " +
            Printf("%.0f", core::kStripeRowContrast) + ")";
  line += ", laser " + Printf("%.3g", power_mw) + " mW at full power";
  if (in.sun_w_m2 > 0) {
    line += ", sun " + Printf("%.0f", in.sun_w_m2) + " W/m2" +
            (filtered ? ", " + Printf("%.0f", in.bandpass_nm) + " nm filter" : ", no filter");
    line += "; the laser-power study (docs/studies.md) gives " + Printf("%.0f", study_mw) +
            " mW at 1000 W/m2";
    if (in.sun_w_m2 < kStudySunW_m2)
      line += " (~" + Printf("%.0f", StudyPowerMw(filtered, in.sun_w_m2)) +
              " mW scaled to this sun)";
  }
  v.warning = line;
  return v;
}

void StripeVisibilityObserver::OnFrame(const core::Frame& frame, const core::FrameResult* result,
                                       const core::FrameTiming& /*timing*/) {
  // Laser-on frames the pipeline searched (not the first of a differencing chain).
  if (!frame.laser_on || result == nullptr || result->first_of_chain) return;
  if (std::isfinite(frame.stripe_contrast)) contrast_.push_back(frame.stripe_contrast);
  if (frame.laser_power_mw > 0) power_mw_.push_back(frame.laser_power_mw);
  if (result->profiles.empty()) {
    rows_searched_ += frame.bgr.rows;
    return;
  }
  for (const core::Profile& p : result->profiles) {
    rows_searched_ += static_cast<std::int64_t>(p.col_px.size());
    rows_found_ +=
        std::count_if(p.col_px.begin(), p.col_px.end(), [](double c) { return std::isfinite(c); });
  }
}

StripeVisibilityInput StripeVisibilityObserver::Input(double configured_power_mw, double sun_w_m2,
                                                      double bandpass_nm) const {
  StripeVisibilityInput in;
  in.rows_searched = rows_searched_;
  in.rows_found = rows_found_;
  in.stripe_contrast = Median(contrast_);
  in.laser_power_mw = power_mw_.empty() ? 0.0 : Median(power_mw_);
  in.configured_power_mw = configured_power_mw;
  in.sun_w_m2 = sun_w_m2;
  in.bandpass_nm = bandpass_nm;
  return in;
}

void AddStripeVisibility(const StripeVisibilityInput& in, nlohmann::ordered_json& report,
                         std::FILE* out) {
  const StripeVisibility v = DiagnoseStripeVisibility(in);
  const auto number = [](double x) {
    return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
  };
  report["exposure"] = {
      {"rows_found_fraction", number(v.rows_found_fraction)},
      {"stripe_contrast", number(in.stripe_contrast)},
      {"laser_power_mw", number(in.laser_power_mw > 0 ? in.laser_power_mw : kNaN)},
      {"warning",
       v.warning.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v.warning)},
  };
  if (out && !v.warning.empty()) std::fprintf(out, "warning: %s\n", v.warning.c_str());
}

}  // namespace roughscan::app
