#include "app/run_health.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <utility>

#include "app/stripe_visibility.hpp"
#include "app/text_format.hpp"
#include "core/base/math.hpp"
#include "core/measure/exposure_control.hpp"

namespace roughscan::app {

namespace {

double Fraction(std::int64_t part, std::int64_t whole) {
  return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : std::nan("");
}

bool IsSim(const Scenario& scenario) { return scenario.backend == "sim"; }

// Direct sun on level ground, W/m^2: irradiance * sin(elevation).
double SunOnGround(const Scenario& scenario) {
  const sim::SunConfig& sun = scenario.lighting.sun;
  return sun.irradiance_w_m2 * std::sin(sun.elevation_deg * core::kDegToRad);
}

// The likely cause of a stripe that was not found, and the fix, from the scenario: in sun
// the laser power and filter docs/studies.md ("Laser power x sun x band-pass filter x
// stripes") measured; in shade the power and the search window.
std::string StripeCause(const Scenario& scenario) {
  const sim::LaserConfig& laser = scenario.sensor.laser;
  if (IsSim(scenario) && laser.power_mw == 0.0)
    return "likely cause: sensor.laser.power_mw is 0, a dark laser (laser-off frames). Fix: "
           "sensor.laser.power_mw=1 (the paper's)";
  // A window the scenario set is the first suspect: the stripe may lie outside it.
  if (scenario.processing.stripe_window != "auto")
    return "likely cause: the stripe lies outside processing.stripe_window (" +
           scenario.processing.stripe_window +
           ") or is too faint inside it. Fix: processing.stripe_window=auto (the window the "
           "head's geometry gives), or a window over the stripe (stripe_frame.png, or "
           "`roughscan render` frames, show where it is)";
  if (IsSim(scenario) && SunOnGround(scenario) > 100.0) {
    // The power the study gives behind the filter, scaled to this sun, never below what is
    // set (then the filter is what is missing).
    const double sun = scenario.lighting.sun.irradiance_w_m2;
    const bool filtered = scenario.sensor.camera.bandpass_nm > 0;
    const double study_mw = std::ceil(StudyPowerMw(true, sun));
    const double need_mw = std::max(study_mw, laser.power_mw);
    // Already filtered and at least as strong as the study needs: power and filter are not
    // what is missing, so the fix names what else loses the stripe.
    if (filtered && laser.power_mw >= study_mw)
      return Printf(
          "likely cause: not the laser's power: %g mW behind a %g nm filter is at least the "
          "%.0f mW the laser-power study (docs/studies.md) finds on 95 %% of rows in "
          "%.0f W/m^2 of sun; the exposure loop may have dimmed it, or the stripe falls "
          "outside the search window. Fix: look at report.json exposure (laser_power_mw, "
          "stripe_contrast), widen processing.max_height_m or set processing.stripe_window",
          laser.power_mw, scenario.sensor.camera.bandpass_nm, study_mw, sun);
    return Printf(
        "likely cause: a %g mW stripe is too faint against %.0f W/m^2 of sun on the ground "
        "(docs/studies.md, laser power x sun: at 1000 W/m^2 the paper's 1 mW stripe is found "
        "on no row; one stripe behind a 10 nm band-pass filter is found on 95 %% of rows at "
        "%.0f mW). Fix: sensor.laser.power_mw=%.0f%s (the study's power scaled to "
        "%.0f W/m^2), or less sun (lighting.sun.irradiance_w_m2)",
        laser.power_mw, SunOnGround(scenario), kStudyFilteredPowerMw, need_mw,
        filtered ? "" : " with sensor.camera.bandpass_nm=10", sun);
  }
  return Printf(
      "likely cause: the stripe is too faint (sensor.laser.power_mw %g; in shade about 1.1 mW "
      "is found on 95 %% of rows, docs/studies.md) or falls outside the search window. Fix: "
      "raise sensor.laser.power_mw, or widen processing.max_height_m / set "
      "processing.stripe_window",
      laser.power_mw);
}

// off_terrain: the robot started with its footprint beyond the terrain; terrain_edge and
// stream_ended: the run has fewer frames than asked for.
void AssessFrames(const Scenario& scenario, const eval::RunScores& scores, const EdgeStop& edge,
                  RunHealth& health) {
  if (edge.started_off) {
    const sim::PlatformConfig& p = scenario.platform;
    const auto& size = scenario.terrain.size_m;
    health.Add("off_terrain",
               Printf("the robot started with its front wheels or the laser stripe beyond the "
                      "%g x %g m terrain (start x = %.2f m, y = %.2f m; the head reaches %.2f m "
                      "ahead and %.2f m to the side): it measured the border extruded beyond "
                      "the edge, not the terrain. Fix: terrain.size_m of at least "
                      "[%.2f, %.2f] plus the distance driven, or platform.start_x_m / "
                      "start_y_m inside it",
                      size[0], size[1], p.start_x_m, p.start_y_m, edge.reach_ahead_m,
                      edge.reach_side_m, p.start_x_m + edge.reach_ahead_m,
                      2.0 * (std::abs(p.start_y_m) + edge.reach_side_m)));
  }
  if (edge.stopped) {
    health.Add("terrain_edge",
               Printf("the robot reached the terrain's edge at x = %.2f m, y = %.2f m after %lld "
                      "of %lld frames; the run stopped there and scores only those frames. "
                      "Fix: frames=%lld (what this terrain holds at platform.speed_m_s %g), a "
                      "longer terrain.size_m, or a lower platform.speed_m_s",
                      edge.x_m, edge.y_m, static_cast<long long>(scores.frames),
                      static_cast<long long>(scenario.frames),
                      static_cast<long long>(scores.frames), scenario.platform.speed_m_s));
  } else if (scores.frames < scenario.frames && !scenario.navigation.enabled) {
    const bool replay = scenario.backend.rfind("replay:", 0) == 0;
    health.Add(
        "stream_ended",
        Printf("the %s ended after %lld of %lld frames; the run scores only those. "
               "Fix: frames=%lld, or %s",
               replay ? "recording" : "backend", static_cast<long long>(scores.frames),
               static_cast<long long>(scenario.frames), static_cast<long long>(scores.frames),
               replay ? "record a longer sequence (roughscan record)"
                      : "check the camera connection"));
  }
}

// The frames are overexposed: most of the red plane at full scale, ground included.
bool Overexposed(const FrameHealth& frames) {
  return Fraction(frames.saturated_pixels, frames.sampled_pixels) > kMaxSaturatedFraction;
}

// few_measured and stripe_not_found.
void AssessStripe(const Scenario& scenario, const eval::RunScores& scores,
                  const FrameHealth& frames, RunHealth& health) {
  // The first frame of a chain is never measured: judge the others.
  const std::int64_t could = std::max<std::int64_t>(scores.frames - 1, 1);
  const double measured = Fraction(scores.measured_frames, could);
  // Rows: against the truth when there is one, else the rows with a height.
  const bool truth = scores.has_truth && scores.visible_rows > 0;
  const double rows =
      truth ? scores.detected_fraction : Fraction(frames.rows_found, frames.profile_rows);
  const bool stripe_bad = !(rows >= kMinRowFraction);
  if (stripe_bad) {
    const std::string what =
        std::isfinite(rows) ? Printf("the stripe was found on %.1f %% of the %s rows (%s)",
                                     100.0 * rows, truth ? "visible" : "profile",
                                     truth ? "profile.detected_fraction" : "rows with a height")
                            : std::string(
                                  "no stripe row could be sought (no frame opened a differencing "
                                  "chain with the laser on)");
    // The meter's contrast is a row's brightest point over its median: above what a stripe
    // needs while the stripe is not found, that point is the ground's (sunlit texture).
    const bool bright_ground =
        std::isfinite(frames.stripe_contrast) && frames.stripe_contrast >= core::kStripeRowContrast;
    const std::string contrast =
        std::isfinite(frames.stripe_contrast)
            ? Printf(", stripe contrast %.1f (a row needs %.0f%s)", frames.stripe_contrast,
                     core::kStripeRowContrast,
                     bright_ground ? "; where the stripe is not found that brightest point of "
                                     "a row is the ground's texture, not the laser"
                                   : "")
            : std::string();
    health.Add("stripe_not_found",
               what + contrast + "; " +
                   (Overexposed(frames)
                        ? std::string("likely cause: the frames are overexposed (overexposed)")
                        : StripeCause(scenario)));
  }
  if (frames.laser_on_frames < 2)
    health.Add("few_measured",
               Printf("the laser was on in %lld frame(s): a measurement differences two "
                      "laser-on frames. Fix: more frames, and sensor.laser.power_mw > 0",
                      static_cast<long long>(frames.laser_on_frames)));
  else if (!(measured >= kMinMeasuredFraction))
    health.Add("few_measured",
               Printf("only %lld of %lld frames gave a measurement (series.csv column "
                      "measured); %s",
                      static_cast<long long>(scores.measured_frames),
                      static_cast<long long>(scores.frames),
                      stripe_bad ? "the stripe was not found (stripe_not_found)"
                                 : "the frames without one are listed in series.csv"));
}

// motion_search: the configured speed, then what the search did.
void AssessMotion(const Scenario& scenario, const FrameHealth& frames, RunHealth& health) {
  const double speed = scenario.platform.speed_m_s, limit = scenario.processing.max_speed_m_s;
  const double failed = Fraction(frames.motion_failed, frames.chained_frames);
  if (IsSim(scenario) && !scenario.navigation.enabled && speed > limit) {
    health.Add("motion_search",
               Printf("platform.speed_m_s %g m/s is faster than the motion search follows "
                      "(processing.max_speed_m_s %g m/s): the frame difference does not cancel "
                      "the ground texture and the roughness is not the ground's. Fix: "
                      "processing.max_speed_m_s=%g, or a lower platform.speed_m_s",
                      speed, limit, speed));
  } else if (failed > kMaxMotionFailFraction && Overexposed(frames)) {
    health.Add("motion_search",
               Printf("the motion search found no shift on %lld of %lld frames: a saturated "
                      "ground shows no texture to follow (overexposed)",
                      static_cast<long long>(frames.motion_failed),
                      static_cast<long long>(frames.chained_frames)));
  } else if (failed > kMaxMotionFailFraction) {
    health.Add("motion_search",
               Printf("the motion search found no shift on %lld of %lld frames (series.csv "
                      "motion_px empty): the ground moved beyond the search range or shows "
                      "too little texture in the patch. Fix: processing.max_speed_m_s at or "
                      "above the ground speed, or processing.motion_channel",
                      static_cast<long long>(frames.motion_failed),
                      static_cast<long long>(frames.chained_frames)));
  }
}

// stripe_clipped: only where it costs rows (the study's plateau), i.e. the stripe was found
// on fewer than kClippingCostsRows of them; a clipped stripe that is found everywhere is
// not a problem.
void AssessExposure(const Scenario& scenario, const eval::RunScores& scores,
                    const FrameHealth& frames, RunHealth& health) {
  const double clipped = Fraction(frames.clipped_rows, frames.stripe_rows);
  const bool truth = scores.has_truth && scores.visible_rows > 0;
  const double rows =
      truth ? scores.detected_fraction : Fraction(frames.rows_found, frames.profile_rows);
  // overexposed: the ground itself at full scale; the stripe cannot stand above it.
  if (Overexposed(frames) && !(rows >= kClippingCostsRows)) {
    const sim::CameraConfig& camera = scenario.sensor.camera;
    health.Add("overexposed",
               Printf("%.0f %% of the frames' pixels are at full scale in red, the ground "
                      "included, and the stripe was found on %.1f %% of the rows: no stripe "
                      "stands above a saturated ground. Fix: %s",
                      100.0 * Fraction(frames.saturated_pixels, frames.sampled_pixels),
                      100.0 * rows,
                      camera.exposure_control.enabled
                          ? "the exposure loop could not darken them: lower "
                            "sensor.camera.exposure_control.min_exposure_s and min_gain"
                          : "sensor.camera.exposure_control.enabled=true (the exposure loop), "
                            "or a shorter sensor.camera.exposure_s / lower sensor.camera.gain"));
    return;
  }
  if (clipped > kMaxClippedFraction && !(rows >= kClippingCostsRows))
    health.Add("stripe_clipped",
               Printf("the stripe's peak is at full scale on %.0f %% of the rows it was found on "
                      "(exposure clipped) and the stripe was found on %.1f %% of the rows: more "
                      "laser power widens the clipped top but adds no "
                      "contrast (docs/studies.md, \"Why the filtered single stripe levels "
                      "off\"). Fix: sensor.camera.exposure_control.target=0.2, or less "
                      "sensor.laser.power_mw",
                      100.0 * clipped, 100.0 * rows));
}

}  // namespace

void RunHealth::Add(std::string code, std::string message) {
  warnings_.push_back({std::move(code), std::move(message)});
}

bool RunHealth::Has(const std::string& code) const {
  return std::any_of(warnings_.begin(), warnings_.end(),
                     [&](const RunWarning& w) { return w.code == code; });
}

Json RunHealth::ToJson() const {
  Json list = Json::array();
  for (const RunWarning& w : warnings_) list.push_back({{"code", w.code}, {"message", w.message}});
  return list;
}

void RunHealth::Print(std::FILE* out) const {
  if (!out) return;
  for (const RunWarning& w : warnings_)
    std::fprintf(out, "roughscan: warning [%s]: %s\n", w.code.c_str(), w.message.c_str());
}

// Per frame: the laser, the chain, the motion search, the profile rows, and on each row
// with a stripe column whether the red peak at that column (+-1 px) is at full scale.
void HealthMonitor::OnFrame(const core::Frame& frame, const core::FrameResult* result,
                            const core::FrameTiming& /*timing*/) {
  ++stats_.frames;
  stats_.laser_on_frames += frame.laser_on;
  // The ground at full scale (overexposed): a sample of every 4th row and column.
  if (frame.laser_on && frame.bgr.type() == CV_8UC3) {
    for (int y = 0; y < frame.bgr.rows; y += 4) {
      const cv::Vec3b* row = frame.bgr.ptr<cv::Vec3b>(y);
      for (int x = 0; x < frame.bgr.cols; x += 4) {
        ++stats_.sampled_pixels;
        stats_.saturated_pixels += row[x][2] == 255;
      }
    }
  }
  if (!result || result->first_of_chain) return;
  ++stats_.chained_frames;
  stats_.motion_failed += !std::isfinite(result->motion_px);
  const bool image = frame.laser_on && frame.bgr.type() == CV_8UC3;
  for (const core::Profile& p : result->profiles) {
    stats_.profile_rows += static_cast<std::int64_t>(p.height_m.size());
    stats_.rows_found += std::count_if(p.height_m.begin(), p.height_m.end(),
                                       [](double h) { return std::isfinite(h); });
    for (std::size_t i = 0; image && i < p.col_px.size() && i < p.row.size(); ++i) {
      if (!std::isfinite(p.col_px[i]) || p.row[i] < 0 || p.row[i] >= frame.bgr.rows) continue;
      const cv::Vec3b* row = frame.bgr.ptr<cv::Vec3b>(p.row[i]);
      const long c = std::lround(p.col_px[i]);
      std::uint8_t peak = 0;
      for (long x = std::max(0L, c - 1); x <= std::min<long>(frame.bgr.cols - 1, c + 1); ++x)
        peak = std::max(peak, row[x][2]);
      ++stats_.stripe_rows;
      stats_.clipped_rows += peak == 255;
    }
  }
}

void AssessRecording(const std::vector<std::string>& notes, RunHealth& health) {
  for (const std::string& note : notes)
    health.Add("recording_damaged",
               note + " (the recording is cut or incomplete: the replay plays what it holds). "
                      "Fix: record it again (roughscan record) for a complete one");
}

void AssessRun(const Scenario& scenario, const eval::RunScores& scores, const FrameHealth& frames,
               const EdgeStop& edge, RunHealth& health) {
  AssessFrames(scenario, scores, edge, health);
  AssessStripe(scenario, scores, frames, health);
  AssessMotion(scenario, frames, health);
  AssessExposure(scenario, scores, frames, health);
}

}  // namespace roughscan::app
