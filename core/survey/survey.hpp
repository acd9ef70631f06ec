// The survey of paper §4.1: after measuring, the camera tilts up in 15-degree steps from
// the measuring pose (looking at the patch just measured) until it looks horizontally,
// with the laser off, and takes one image per step. Pans may be added (each tilt is taken
// at every pan of the list) to widen the view; the paper used pan 0 only.
#pragma once

#include <numbers>
#include <vector>

#include "core/base/math.hpp"
#include "core/base/sensor_head.hpp"
#include "core/survey/mosaic.hpp"

namespace roughscan::core {

// The paper's tilt step (§4.1), degrees: the one place it is written (the scenario key
// navigation.survey.tilt_step_deg defaults to it).
inline constexpr double kPaperTiltStepDeg = 15.0;

struct SurveyOptions {
  double tilt_step_rad = kPaperTiltStepDeg * kPi / 180.0;  // @pre > 0
  std::vector<double> pans_rad{0.0};
  int settle_frames = 1;  // frames discarded after each move (auto exposure, vibration)
  void Validate() const;  // throws std::invalid_argument
};

// Tilt angles of the survey: 0, step, 2 step, ... up to the tilt at which the camera's
// optical axis is horizontal (that angle included, as the last step).
std::vector<double> SurveyTilts(const Calibration& calibration, double tilt_step_rad);

class Survey {
 public:
  Survey(SensorHead& head, const SurveyOptions& options);
  // Takes the survey images into `views` (laser off during the survey, back on and at the
  // measuring pose afterwards). Returns a failed Status when the head reports one or the
  // stream ends.
  Status Run(std::vector<SurveyView>& views);

 private:
  SensorHead& head_;
  SurveyOptions options_;
  std::vector<double> tilts_rad_;
  Frame frame_;
};

}  // namespace roughscan::core
