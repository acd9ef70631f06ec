#include "core/measure/occlusion_correction.hpp"

#include <cmath>
#include <limits>

namespace roughscan::core {

double MissingRows::Fraction() const {
  return rows > 0 ? static_cast<double>(missing) / static_cast<double>(rows)
                  : std::numeric_limits<double>::quiet_NaN();
}

void CountMissingRows(const FrameResult& result, MissingRows& count) {
  if (!result.has_measurement || result.first_of_chain) return;
  for (const Profile& profile : result.profiles)
    for (const double h : profile.height_m) {
      ++count.rows;
      count.missing += !std::isfinite(h);
    }
}

double OcclusionFactor(double missing_fraction, double gain) {
  if (gain == 0.0 || !std::isfinite(missing_fraction)) return 1.0;
  return 1.0 + gain * missing_fraction;
}

}  // namespace roughscan::core
