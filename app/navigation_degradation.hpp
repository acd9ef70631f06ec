// The app's side of graceful degradation (docs/navigation.md, "Graceful degradation"):
// core::NavigationBehaviour tells its observers once when it loses the stripe; this one
// prints the warning line and builds the navigation.degradation section of report.json.
// Kept apart from the terminal summary and the report's other sections so that the lead
// can route the warning elsewhere (a report-wide warnings list) in one place.
#pragma once

#include <cstdio>
#include <optional>
#include <string>

#include "app/report.hpp"
#include "core/navigation/navigation_behaviour.hpp"

namespace roughscan::app {

class StripeLossReporter : public core::NavigationObserver {
 public:
  // `out` (may be null) receives the one warning line; `speed_fraction` is the reduced
  // speed the robot drives at while the stripe is lost.
  StripeLossReporter(std::FILE* out, double speed_fraction)
      : out_(out), speed_fraction_(speed_fraction) {}

  void OnStripeLost(const core::StripeLoss& loss) override;

  // The warning line (empty until the stripe is lost).
  const std::string& warning() const { return warning_; }
  // navigation.degradation: whether the stripe was lost, when and where, what the robot
  // fell back on, and the behaviour's counts of blind frames, drives and distance.
  Json Section(const core::NavigationTally& tally) const;

 private:
  std::FILE* out_;
  double speed_fraction_;
  std::optional<core::StripeLoss> loss_;
  std::string warning_;
};

}  // namespace roughscan::app
