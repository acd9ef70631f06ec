// Two report sections of issue 20, from report.json alone (no simulator), shared by the
// terminal summary and report.html:
//   ProfileParametersSection  the Hurst estimate (scaling exponent) with its 95 % interval,
//                             measured vs true vs the scenario's H, and the profile
//                             parameters measured vs true (app/profile_report.hpp);
//   StripeFrameHtml           the camera frame with the detected stripe
//                             (app/stripe_frame.hpp) as a captioned <figure>.
#pragma once

#include <filesystem>
#include <string>

#include "app/report.hpp"
#include "app/run_summary.hpp"

namespace roughscan::app {

// The camera frame's file, next to report.html.
inline constexpr const char* kStripeFrameFile = "stripe_frame.png";

// Empty title when the report has no profile_parameters.
SummarySection ProfileParametersSection(const Json& report);

// "" when the report has no stripe_frame or out_dir has no stripe_frame.png.
std::string StripeFrameHtml(const std::filesystem::path& out_dir, const Json& report);

}  // namespace roughscan::app
