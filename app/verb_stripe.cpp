#include "app/verb_stripe.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "app/verbs.hpp"
#include "core/base/median.hpp"
#include "core/measure/frame_difference.hpp"
#include "core/measure/stripe_extractor.hpp"
#include "core/measure/stripe_window.hpp"

namespace roughscan::app {

namespace {

// The red plane of a colour (or grey) image file; throws InputError naming the file.
cv::Mat ReadRed(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": image file not found");
  cv::Mat bgr;
  try {
    bgr = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode image (" + e.msg + ")");
  }
  if (bgr.empty()) throw InputError(path + ": cannot decode image (corrupt or unsupported format)");
  cv::Mat red(bgr.size(), CV_8UC1);
  core::ExtractChannel(bgr, 2, cv::Rect({0, 0}, bgr.size()), red);
  return red;
}

}  // namespace

int RunStripe(const StripeOptions& o, std::ostream& out) {
  core::StripeExtractorOptions extractor;
  extractor.extraction = o.extraction;
  const cv::Mat red = ReadRed(o.image_path);
  cv::Rect window({0, 0}, red.size());
  if (!o.window.empty()) {
    try {
      window = core::ParseStripeWindow(o.window, red.size());
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--window: ") + e.what());
    }
  }
  // The positive part of image - background (the paper's differencing with a laser-off
  // frame), or the red channel itself, in the difference's 8.8 fixed point.
  cv::Mat diff;
  if (!o.background_path.empty()) {
    const cv::Mat background = ReadRed(o.background_path);
    if (background.size() != red.size())
      throw InputError(o.background_path + ": background is " + std::to_string(background.cols) +
                       "x" + std::to_string(background.rows) + " but " + o.image_path + " is " +
                       std::to_string(red.cols) + "x" + std::to_string(red.rows));
    core::RedDifference(red, background, window, Eigen::Matrix3d::Identity(), diff);
  } else {
    // No laser-off image: the ambient level of each row (its median inside the window) is
    // the background, so sub-pixel fits see the stripe without the pedestal.
    diff.create(window.size(), CV_16UC1);
    std::vector<std::uint8_t> sorted(window.width);
    for (int r = 0; r < window.height; ++r) {
      const std::uint8_t* src = red.ptr<std::uint8_t>(window.y + r) + window.x;
      sorted.assign(src, src + window.width);
      const int level = core::UpperMedianInPlace(sorted.data(), sorted.size());
      std::uint16_t* dst = diff.ptr<std::uint16_t>(r);
      for (int c = 0; c < window.width; ++c)
        dst[c] = static_cast<std::uint16_t>(std::max(0, src[c] - level) << 8);
    }
  }
  std::vector<double> col(window.height);
  std::vector<float> confidence(window.height);
  core::ExtractStripe(diff, window.x, extractor, col, confidence);
  out << "row,col_px,confidence\n";
  char line[96];
  for (int r = 0; r < window.height; ++r) {
    if (std::isfinite(col[r]))
      std::snprintf(line, sizeof line, "%d,%.3f,%.4f\n", window.y + r, col[r], confidence[r]);
    else
      std::snprintf(line, sizeof line, "%d,,%.4f\n", window.y + r, confidence[r]);
    out << line;
  }
  return 0;
}

void AddStripeVerb(CLI::App& root, VerbAction& action) {
  auto* verb = root.add_subcommand(
      "stripe", "Laser stripe column per image row of a photograph, as CSV row,col_px,confidence");
  auto options = std::make_shared<StripeOptions>();
  verb->add_option("IMAGE", options->image_path, "image with the laser on (any OpenCV format)")
      ->required();
  verb->add_option("--background", options->background_path,
                   "the same view with the laser off; its red channel is subtracted");
  verb->add_option("--window", options->window, "search rectangle x,y,w,h in pixels");
  auto extraction_text = std::make_shared<std::string>(core::ChoiceName(options->extraction));
  verb->add_option("--extraction", *extraction_text, "stripe position per row")
      ->check(CLI::IsMember(core::ChoiceSpellings<core::Extraction>()));
  verb->callback([options, extraction_text, &action] {
    action = [options, extraction_text] {
      try {
        options->extraction =
            core::ParseChoiceOrThrow<core::Extraction>(*extraction_text, "extraction");
      } catch (const std::invalid_argument& e) {
        throw InputError(std::string("--extraction: ") + e.what());
      }
      return RunStripe(*options, std::cout);
    };
  });
}

}  // namespace roughscan::app
