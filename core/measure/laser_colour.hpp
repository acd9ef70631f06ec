// Where a red laser's stripe is in a row of a colour frame: its colour, not its brightness.
//
// The laser adds red only (650 nm; the measurement's stripe_signal red-green rests on the
// same fact). Under a low sun, faces of mulch chips turned to it are lit at up to 3 times
// the flat ground's irradiance and clip, next to long black shadows: on such a row the
// brightest pixel is a chip, not the stripe, and a brightness test (peak some robust
// spreads above the row's median) takes the chips for the stripe on every row. The
// exposure loop's stripe rule (core/measure/exposure_control.hpp) then darkens for them
// and dims the laser to its floor, and the real stripe is lost (issue 22: low-sun mulch
// measured 31.5 mm std at 100 mm against a true 2.8 mm, the stripe found on 3.7 % of rows).
// Two tests tell the stripe from such texture (measured on the simulator's frames of mulch
// at 600 W/m^2, 20 deg elevation, 50 mW, seed 800001; numbers in docs/templates.md):
//  - location by colour: red minus the brightest other channel peaks on the stripe on 92 %
//    of the rows at full laser power, brightness on 35 %;
//  - the peak must be laser-red (LaserRed): a sunlit chip is brown, R / max(G, B) <= 1.42,
//    so that even its reddest pixel, at a low laser power where no stripe shows, is no
//    stripe row; the stripe's pixels are at R / G 1.4-15 (median 2.4) in the sun and 3.6-9
//    in the shade. A row whose stripe falls on a sunlit chip (clipped with or without the
//    laser) is then no stripe row either: dimming the laser cannot bring it below full
//    scale, so the loop should not act on it.
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

namespace roughscan::core {

// Whether a frame metered over `metered_rgb` (R, G, B) can tell the laser by its colour:
// red and at least one other channel carry an image (behind a band-pass filter at the
// laser, green and blue are dark and left out: brightness is then the laser's signal).
bool LaserColourMetered(const std::array<bool, 3>& metered_rgb);

// The laser-red test: the laser's colour signal of the pixel (below) is at least this
// fraction of its red, i.e. R >= max(G, B) / (1 - kLaserRedFraction) = 5/3 max(G, B).
inline constexpr double kLaserRedFraction = 0.4;
bool LaserRed(const cv::Vec3b& bgr_pixel, const std::array<bool, 3>& metered_rgb);

// The laser's colour signal of one row of an 8-bit BGR frame, per pixel (DN):
//   c = max(0, R - max over the other metered channels of G, B).
// `signal` is resized to `cols`. Requires LaserColourMetered(metered_rgb).
void LaserColourRow(const cv::Vec3b* row, int cols, const std::array<bool, 3>& metered_rgb,
                    std::vector<double>& signal);

}  // namespace roughscan::core
