#include "app/navigation_degradation.hpp"

#include <cmath>

namespace roughscan::app {

void StripeLossReporter::OnStripeLost(const core::StripeLoss& loss) {
  // One line, once: what was lost, where, and what the robot does about it.
  loss_ = loss;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "roughscan: warning: navigation: the laser stripe is not seen (no stripe in %d "
                "drive frames, %.0f %% of rows in the last; sun too strong for the laser, or the "
                "laser off) at frame %lld, x %.2f m, y %.2f m: %s",
                loss.frames_without_stripe, 100.0 * loss.last_stripe_fraction,
                static_cast<long long>(loss.frame), loss.pose.x_m, loss.pose.y_m,
                loss.has_fallback ? "following the colour memory of measured ground at reduced "
                                    "speed"
                                  : "nothing measured to fall back on, stopping");
  warning_ = buf;
  if (loss.has_fallback)
    warning_ += " (" + std::to_string(static_cast<int>(std::lround(100 * speed_fraction_))) + " %)";
  if (out_) std::fprintf(out_, "%s\n", warning_.c_str());
}

Json StripeLossReporter::Section(const core::NavigationTally& tally) const {
  Json d;
  d["stripe_lost"] = loss_.has_value();
  d["blind_frames"] = tally.blind_frames;
  d["blind_drives"] = tally.blind_drives;
  d["blind_distance_m"] = JsonNumber(tally.blind_distance_m);
  if (!loss_) return d;
  d["warning"] = warning_;
  d["lost_at_frame"] = loss_->frame;
  d["lost_at_m"] = {JsonNumber(loss_->pose.x_m), JsonNumber(loss_->pose.y_m)};
  d["frames_without_stripe"] = loss_->frames_without_stripe;
  d["fallback"] = loss_->has_fallback ? "colour_memory" : "none";
  d["speed_fraction"] = JsonNumber(loss_->has_fallback ? speed_fraction_ : 0.0);
  return d;
}

}  // namespace roughscan::app
