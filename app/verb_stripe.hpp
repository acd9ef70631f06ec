// `roughscan stripe IMAGE [--background IMAGE] [--window X,Y,W,H] [--extraction KIND]`
// (docs/design.md §7): the laser stripe's column on every row of one photograph (any size, any
// format OpenCV reads), or of its red-channel difference with a laser-off image, as CSV
// `row,col_px,confidence` on stdout; a row without a stripe has an empty col_px. The stripe
// is expected to cross the rows (as in the paper's head); the window defaults to the whole
// image.
#pragma once

#include <iosfwd>
#include <string>

#include "core/measure/stripe_extractor.hpp"

namespace roughscan::app {

struct StripeOptions {
  std::string image_path;
  std::string background_path;  // empty: no differencing
  std::string window;           // empty: the whole image; else "x,y,w,h"
  core::Extraction extraction = core::StripeExtractorOptions{}.extraction;
};

// Runs the verb, writing the CSV to `out`; throws InputError (one line naming the file or
// option) for a missing, corrupt or mismatched image or a bad window; returns 0.
int RunStripe(const StripeOptions& options, std::ostream& out);

}  // namespace roughscan::app
