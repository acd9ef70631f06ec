// `roughscan stripe [IMAGE] [--frames FILES] [--background IMAGE] [--bayer PATTERN]
//   [--window X,Y,W,H] [--extraction KIND] [--out DIR]` (docs/design.md §7,
// docs/user_guide.md): the laser stripe's column on every row of photographs, or of their
// red-channel difference with one laser-off image, as CSV `row,col_px,confidence`; a row
// without a stripe has an empty col_px. The stripe is expected to cross the rows (as in the
// paper's head); the window defaults to the whole image.
//
// What is read: 8- and 16-bit PNG/TIFF, JPEG and anything else OpenCV's imgcodecs reads
// (grey images are their own red channel; 16-bit values are scaled by 1/257 to 8-bit grey
// levels, so confidences and thresholds mean the same at both depths); with --bayer
// RGGB|BGGR|GRBG|GBRG a single-channel raw mosaic, demosaiced by OpenCV first; with
// --frames a glob ("shots/*.png"), a printf pattern ("shot_%04d.tif", numbered from 0 or
// 1 up to the first gap) or a video file (OpenCV's videoio).
//
// Output: one image and no --out: the CSV on stdout. Several images (--frames) and no
// --out: one CSV on stdout with a leading `file` column naming the image (a video frame is
// `VIDEO:INDEX`, from 0). With --out DIR: one CSV per image, DIR/<image stem>.csv (a video
// frame DIR/<video stem>_<index, 6 digits>.csv), without the file column.
//
// Default extraction: `cog`, the centre that holds on real cameras' wide lines, saturated or
// not (docs/roughness.md); scenarios keep their own `processing.extraction`.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "core/measure/stripe_extractor.hpp"

namespace roughscan::app {

struct StripeOptions {
  std::string image_path;       // one image (or empty with `frames`)
  std::string frames;           // glob, printf pattern or video file; empty: image_path
  std::string background_path;  // empty: no differencing
  std::string bayer;            // empty, RGGB, BGGR, GRBG or GBRG
  std::string window;           // empty: the whole image; else "x,y,w,h"
  core::Extraction extraction = core::Extraction::kCog;
  std::string out_dir;  // empty: CSV on stdout
};

// The stripe on every row of the verb's window in an image already decoded (the Python
// module): `image` 8- or 16-bit, grey or BGR(A) like cv::imread's, `background` null or a
// laser-off image of the same size, channels and depth; `window` empty or "x,y,w,h". The
// verb's checks and messages (`name`, `background_name` name the images), InputError.
struct StripeRows {
  int first_row = 0;              // image row of col_px[0]
  std::vector<double> col_px;     // per window row, NaN when none
  std::vector<float> confidence;  // 0..1 per window row
};
StripeRows MeasureStripe(const cv::Mat& image, const std::string& name, const cv::Mat* background,
                         const std::string& background_name, const std::string& window,
                         core::Extraction extraction);

// Runs the verb, writing the CSV(s) to `out` (or to out_dir); throws InputError (one line
// naming the file or option and what is wrong) for a missing, corrupt or mismatched image, a
// Bayer pattern on a colour image, a window outside the image or a stripe wider than the
// window; returns 0.
int RunStripe(const StripeOptions& options, std::ostream& out);

}  // namespace roughscan::app
