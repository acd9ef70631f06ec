#include "app/verb_stripe.hpp"

#include <glob.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>  // the IMREAD_ flags (io/media.hpp holds the codecs)
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>  // the CAP_ constants (io/media.hpp holds the capture)

#include "app/verbs.hpp"
#include "core/base/median.hpp"
#include "core/measure/stripe_extractor.hpp"
#include "core/measure/stripe_window.hpp"
#include "io/media.hpp"
#include "io/png_check.hpp"

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;

// The red plane of one input in 8-bit grey levels (CV_32FC1), with what it was read from.
struct RedImage {
  cv::Mat red;
  int channels = 0;  // of the file as stored (1 for a raw mosaic)
  int bits = 8;      // 8 or 16
};

// OpenCV's conversion code for a sensor's Bayer layout (the colours of the top-left 2x2
// block, row by row). OpenCV names a pattern by the second row's second and third pixels,
// so RGGB is its BayerBG (tests/app/stripe_verb_test.cpp checks each on a known mosaic).
std::optional<int> BayerCode(const std::string& pattern) {
  if (pattern == "RGGB") return cv::COLOR_BayerBG2BGR;
  if (pattern == "BGGR") return cv::COLOR_BayerRG2BGR;
  if (pattern == "GRBG") return cv::COLOR_BayerGB2BGR;
  if (pattern == "GBRG") return cv::COLOR_BayerGR2BGR;
  return std::nullopt;
}

// The red plane of a decoded image `img` named `name`: demosaiced first with `bayer`, a grey
// image is its own red, 16-bit values scaled to 8-bit grey levels.
RedImage RedOf(const cv::Mat& img, const std::string& name, const std::string& bayer) {
  RedImage out;
  out.channels = img.channels();
  if (img.depth() != CV_8U && img.depth() != CV_16U)
    throw InputError(name + ": unsupported pixel type (only 8- and 16-bit images are read)");
  out.bits = img.depth() == CV_16U ? 16 : 8;
  cv::Mat bgr = img;
  if (!bayer.empty()) {
    if (img.channels() != 1)
      throw InputError(name + ": --bayer " + bayer + " needs a single-channel raw image, got " +
                       std::to_string(img.channels()) + " channels");
    cv::cvtColor(img, bgr, *BayerCode(bayer));
  }
  cv::Mat red;
  if (bgr.channels() == 1)
    red = bgr;
  else
    cv::extractChannel(bgr, red, 2);  // BGR or BGRA
  red.convertTo(out.red, CV_32FC1, out.bits == 16 ? 1.0 / 257.0 : 1.0);
  return out;
}

// Reads one image file; throws InputError naming the file.
RedImage ReadRed(const std::string& path, const std::string& bayer) {
  if (!fs::exists(path)) throw InputError(path + ": image file not found");
  if (fs::is_directory(path)) throw InputError(path + ": is a folder, not an image file");
  // A corrupt PNG is refused before OpenCV's decoder, whose libpng prints its own lines.
  if (const std::string error = io::PngDecodeError(path); !error.empty())
    throw InputError(path + ": cannot decode image (a corrupt or truncated PNG: " + error + ")");
  cv::Mat img;
  try {
    img = io::media().imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode image (" + e.msg + ")");
  }
  if (img.empty()) throw InputError(path + ": cannot decode image (corrupt or unsupported format)");
  return RedOf(img, path, bayer);
}

// The laser-off image must match the laser-on one in size, channels and depth.
void CheckBackground(const RedImage& on, const std::string& on_name, const RedImage& off,
                     const std::string& off_name) {
  const auto size = [](const cv::Mat& m) {
    return std::to_string(m.cols) + "x" + std::to_string(m.rows);
  };
  if (off.red.size() != on.red.size())
    throw InputError(off_name + ": background is " + size(off.red) + " but " + on_name + " is " +
                     size(on.red));
  if (off.channels != on.channels)
    throw InputError(off_name + ": background has " + std::to_string(off.channels) +
                     " channel(s) but " + on_name + " has " + std::to_string(on.channels));
  if (off.bits != on.bits)
    throw InputError(off_name + ": background is " + std::to_string(off.bits) + "-bit but " +
                     on_name + " is " + std::to_string(on.bits) + "-bit");
}

// The difference the extractor reads, inside `window`: the positive part of image -
// background (the paper's differencing with a laser-off frame), or, without a background,
// the image minus each row's ambient level (its median inside the window), so sub-pixel
// fits see the stripe without the pedestal.
cv::Mat Difference(const cv::Mat& red, const cv::Mat* background, const cv::Rect& window) {
  cv::Mat diff(window.size(), CV_32FC1);
  std::vector<float> sorted(window.width);
  for (int r = 0; r < window.height; ++r) {
    const float* src = red.ptr<float>(window.y + r) + window.x;
    float* dst = diff.ptr<float>(r);
    if (background) {
      const float* bg = background->ptr<float>(window.y + r) + window.x;
      for (int c = 0; c < window.width; ++c) dst[c] = std::max(0.0f, src[c] - bg[c]);
      continue;
    }
    sorted.assign(src, src + window.width);
    const float level = core::UpperMedianInPlace(sorted.data(), sorted.size());
    for (int c = 0; c < window.width; ++c) dst[c] = std::max(0.0f, src[c] - level);
  }
  return diff;
}

// The stripe on every row of the red plane `red` (named `name`), differenced with
// `background` (or each row's median); throws InputError naming it for a bad window or a
// stripe wider than the window (its half-maximum run spans the window on most rows).
void MeasureRed(const cv::Mat& red, const std::string& name, const cv::Mat* background,
                const std::string& window_text, const core::StripeExtractorOptions& extractor,
                std::vector<double>& col, std::vector<float>& confidence, cv::Rect& window) {
  window = cv::Rect({0, 0}, red.size());
  if (!window_text.empty()) {
    try {
      window = core::ParseStripeWindow(window_text, red.size());
    } catch (const std::invalid_argument& e) {
      throw InputError(name + ": --window: " + e.what());
    }
  }
  const cv::Mat diff = Difference(red, background, window);
  col.assign(window.height, 0.0);
  confidence.assign(window.height, 0.0f);
  std::vector<float> width(window.height);
  core::ExtractStripe(diff, window.x, extractor, col, confidence, width);
  int found = 0, spanning = 0;
  for (int r = 0; r < window.height; ++r) {
    if (!(width[r] > 0)) continue;
    ++found;
    spanning += width[r] >= window.width - 2;
  }
  if (found > 0 && 2 * spanning > found)
    throw InputError(name + ": the stripe is wider than the " + std::to_string(window.width) +
                     " px window on " + std::to_string(spanning) + " of " +
                     std::to_string(window.height) + " rows (its half-maximum run spans it); " +
                     "give a wider --window");
}

// One input image: a name for messages and the CSV, the stem for --out, and the image.
struct Input {
  std::string name;
  std::string stem;
  cv::Mat image;  // decoded (video frames); empty: read `name` from disk
};

// The input files of --frames: a glob, a printf pattern or one file (a video is opened by
// the caller). Throws InputError when nothing matches.
std::vector<std::string> FrameFiles(const std::string& pattern) {
  std::vector<std::string> files;
  if (pattern.find_first_of("*?[") != std::string::npos) {
    glob_t g{};
    if (::glob(pattern.c_str(), 0, nullptr, &g) == 0)
      for (std::size_t i = 0; i < g.gl_pathc; ++i) files.emplace_back(g.gl_pathv[i]);
    ::globfree(&g);
  } else if (pattern.find('%') != std::string::npos) {
    // Numbered from 0 or 1, up to the first gap.
    char name[4096];
    for (int i = 0;; ++i) {
      std::snprintf(name, sizeof name, pattern.c_str(), i);
      if (fs::exists(name))
        files.emplace_back(name);
      else if (i > 0 || !files.empty())
        break;
    }
  } else if (fs::exists(pattern)) {
    files.push_back(pattern);
  }
  if (files.empty()) throw InputError(pattern + ": --frames matches no file");
  return files;
}

bool IsVideo(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  for (const char* v : {".avi", ".mp4", ".mkv", ".mov", ".webm", ".mjpeg", ".mjpg", ".m4v"})
    if (ext == v) return true;
  return false;
}

// Every frame of a video file as an Input named VIDEO:INDEX.
std::vector<Input> VideoFrames(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path + ": video file not found");
  const std::unique_ptr<io::VideoCapture> capture = io::media().NewVideoCapture();
  io::VideoCapture& video = *capture;
  if (!video.open(path, cv::CAP_ANY) || !video.isOpened()) throw InputError(path + ": cannot open video (unsupported or corrupt)");
  std::vector<Input> frames;
  const std::string stem = fs::path(path).stem().string();
  char index[16];
  for (cv::Mat frame; video.read(frame);) {
    std::snprintf(index, sizeof index, "%06zu", frames.size());
    frames.push_back(
        {path + ":" + std::to_string(frames.size()), stem + "_" + index, frame.clone()});
  }
  if (frames.empty()) throw InputError(path + ": video has no frames");
  return frames;
}

// Writes the CSV of one image's rows (with a leading file column when `file` is non-null).
void WriteRows(std::ostream& out, const std::string* file, int first_row,
               const std::vector<double>& col, const std::vector<float>& confidence) {
  char line[96];
  for (std::size_t r = 0; r < col.size(); ++r) {
    if (file) out << *file << ',';
    const int row = first_row + static_cast<int>(r);
    if (std::isfinite(col[r]))
      std::snprintf(line, sizeof line, "%d,%.3f,%.4f\n", row, col[r], confidence[r]);
    else
      std::snprintf(line, sizeof line, "%d,,%.4f\n", row, confidence[r]);
    out << line;
  }
}

// The stripe on every row of one input (read from its file unless decoded already).
void MeasureOne(const StripeOptions& o, const core::StripeExtractorOptions& extractor,
                const Input& in, const RedImage* background, std::vector<double>& col,
                std::vector<float>& confidence, cv::Rect& window) {
  const RedImage on =
      in.image.empty() ? ReadRed(in.name, o.bayer) : RedOf(in.image, in.name, o.bayer);
  if (background) CheckBackground(on, in.name, *background, o.background_path);
  MeasureRed(on.red, in.name, background ? &background->red : nullptr, o.window, extractor, col,
             confidence, window);
}

}  // namespace

StripeRows MeasureStripe(const cv::Mat& image, const std::string& name, const cv::Mat* background,
                         const std::string& background_name, const std::string& window,
                         core::Extraction extraction) {
  core::StripeExtractorOptions extractor;
  extractor.extraction = extraction;
  const RedImage on = RedOf(image, name, "");
  std::optional<RedImage> off;
  if (background) {
    off = RedOf(*background, background_name, "");
    CheckBackground(on, name, *off, background_name);
  }
  StripeRows rows;
  cv::Rect rect;
  MeasureRed(on.red, name, off ? &off->red : nullptr, window, extractor, rows.col_px,
             rows.confidence, rect);
  rows.first_row = rect.y;
  return rows;
}

int RunStripe(const StripeOptions& o, std::ostream& out) {
  core::StripeExtractorOptions extractor;
  extractor.extraction = o.extraction;
  if (!o.bayer.empty() && !BayerCode(o.bayer))
    throw InputError("--bayer: pattern must be RGGB, BGGR, GRBG or GBRG, got '" + o.bayer + "'");
  if (o.image_path.empty() == o.frames.empty())
    throw InputError("stripe: give either IMAGE or --frames, not both or neither");
  // The inputs: one image, the files of a pattern, or the frames of a video.
  std::vector<Input> inputs;
  if (!o.frames.empty() && IsVideo(o.frames)) {
    inputs = VideoFrames(o.frames);
  } else {
    for (const auto& f :
         o.frames.empty() ? std::vector<std::string>{o.image_path} : FrameFiles(o.frames))
      inputs.push_back({f, fs::path(f).stem().string(), {}});
  }
  std::optional<RedImage> background;
  if (!o.background_path.empty()) background = ReadRed(o.background_path, o.bayer);
  if (!o.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(o.out_dir, ec);
    if (ec) throw InputError(o.out_dir + ": cannot create output folder (" + ec.message() + ")");
  }
  // Several images on stdout share one CSV with a file column.
  // The header goes out with the first measured image, so bad input leaves stdout empty.
  const bool file_column = o.out_dir.empty() && !o.frames.empty();
  bool header_written = false;
  std::vector<double> col;
  std::vector<float> confidence;
  for (const Input& in : inputs) {
    cv::Rect window;
    MeasureOne(o, extractor, in, background ? &*background : nullptr, col, confidence, window);
    if (o.out_dir.empty()) {
      if (!header_written) out << (file_column ? "file," : "") << "row,col_px,confidence\n";
      header_written = true;
      WriteRows(out, file_column ? &in.name : nullptr, window.y, col, confidence);
      continue;
    }
    const fs::path path = fs::path(o.out_dir) / (in.stem + ".csv");
    std::ofstream file(path);
    file << "row,col_px,confidence\n";
    WriteRows(file, nullptr, window.y, col, confidence);
    if (!file) throw InputError(path.string() + ": cannot write");
  }
  return 0;
}

void AddStripeVerb(CLI::App& root, VerbAction& action) {
  auto* verb = root.add_subcommand(
      "stripe", "Laser stripe column per image row of photographs, as CSV row,col_px,confidence");
  auto options = std::make_shared<StripeOptions>();
  verb->add_option("IMAGE", options->image_path,
                   "image with the laser on (8/16-bit PNG, TIFF, JPEG, any OpenCV format)");
  verb->add_option("--frames", options->frames,
                   "several images: a glob ('shots/*.png'), a printf pattern ('shot_%04d.tif') "
                   "or a video file; CSV with a file column, or one per image with --out");
  verb->add_option("--background", options->background_path,
                   "the same view with the laser off; its red channel is subtracted");
  verb->add_option("--bayer", options->bayer,
                   "the images are single-channel raw mosaics of this layout; demosaic first")
      ->check(CLI::IsMember({"RGGB", "BGGR", "GRBG", "GBRG"}));
  verb->add_option("--window", options->window, "search rectangle x,y,w,h in pixels");
  auto extraction_text = std::make_shared<std::string>(core::ChoiceName(options->extraction));
  verb->add_option("--extraction", *extraction_text,
                   "stripe position per row (default cog: real cameras' wide lines)")
      ->check(CLI::IsMember(core::ChoiceSpellings<core::Extraction>()));
  verb->add_option("--out", options->out_dir, "write one CSV per image into this folder");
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
