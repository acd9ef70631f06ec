#include "core/survey/survey.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace roughscan::core {

void SurveyOptions::Validate() const {
  if (!(tilt_step_rad > 0) || tilt_step_rad > 1.6)
    throw std::invalid_argument("SurveyOptions.tilt_step_rad must be in (0, 1.6], got " +
                                std::to_string(tilt_step_rad));
  if (pans_rad.empty()) throw std::invalid_argument("SurveyOptions.pans_rad must not be empty");
  if (settle_frames < 0)
    throw std::invalid_argument("SurveyOptions.settle_frames must be >= 0, got " +
                                std::to_string(settle_frames));
}

std::vector<double> SurveyTilts(const Calibration& calibration, double tilt_step_rad) {
  // Depression of the optical axis at the measuring pose: asin(-axis_z). Tilting up by
  // exactly that angle makes the axis horizontal.
  const Eigen::Vector3d axis = RobotFromCameraAt(calibration, 0.0, 0.0).linear().col(2);
  const double horizontal = std::asin(std::clamp(-axis.z(), -1.0, 1.0));
  std::vector<double> tilts{0.0};
  while (tilts.back() + tilt_step_rad < horizontal - 1e-6)
    tilts.push_back(tilts.back() + tilt_step_rad);
  if (horizontal > 1e-6) tilts.push_back(horizontal);
  return tilts;
}

Survey::Survey(SensorHead& head, const SurveyOptions& options) : head_(head), options_(options) {
  options_.Validate();
  tilts_rad_ = SurveyTilts(head_.calibration(), options_.tilt_step_rad);
}

Status Survey::Run(std::vector<SurveyView>& views) {
  views.clear();
  if (Status s = head_.SetLaser(false); !s.ok) return s;
  for (double pan : options_.pans_rad) {
    for (double tilt : tilts_rad_) {
      if (Status s = head_.SetPanTilt(pan, tilt); !s.ok) return s;
      for (int k = 0; k <= options_.settle_frames; ++k) {
        if (!head_.Capture(frame_)) return Status::Error("survey: the image stream ended");
      }
      views.push_back(SurveyView{frame_.bgr.clone(), pan, tilt});
    }
  }
  if (Status s = head_.SetPanTilt(0.0, 0.0); !s.ok) return s;
  return head_.SetLaser(true);
}

}  // namespace roughscan::core
