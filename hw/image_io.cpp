#include "hw/image_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include "io/media.hpp"
#include "io/exr_check.hpp"
#include "io/png_check.hpp"

namespace roughscan::hw {

namespace {

namespace fs = std::filesystem;

bool EndsWith(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  std::string tail = s.substr(s.size() - suffix.size());
  std::transform(tail.begin(), tail.end(), tail.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return tail == suffix;
}

// Where an image is written before it is renamed to `path`: beside it, with the same
// extension (OpenImageIO picks the format by it).
std::string TemporaryOf(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / ("." + p.stem().string() + ".partial" + p.extension().string()))
      .string();
}

// Opens TemporaryOf(path) for writing with `spec` plus the reproducible date; throws naming
// the file.
std::unique_ptr<io::ImageOutput> OpenOutput(const std::string& path, io::ImageSpec spec) {
  spec.date_time = ReproducibleDateTime();
  std::string error;
  auto out = io::media().CreateImage(TemporaryOf(path), spec, error);
  if (!out) throw std::runtime_error(path + ": " + error);
  return out;
}

// Closes `out` and renames its file into place, so that no cut file is ever left under a
// final name. A PNG is decoded first: OpenImageIO's PNG writer does not see a failed write
// (a full disk or a file-size limit left a cut file and no error; EXR and TIFF report it).
// Throws naming `path`, with the temporary file removed.
void Finish(const std::string& path, io::ImageOutput& out, bool written) {
  const std::string tmp = TemporaryOf(path);
  std::string error;
  if (!written || !out.Close()) {
    error = out.error();
  } else if (EndsWith(path, ".png")) {
    if (const std::string cut = io::PngDecodeError(tmp); !cut.empty())
      error = "the file was cut short: disk full or a file-size limit? (" + cut + ")";
  }
  if (error.empty() && std::rename(tmp.c_str(), path.c_str()) != 0) error = std::strerror(errno);
  if (!error.empty()) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": writing image failed (" + error + ")");
  }
}

}  // namespace

std::string ReproducibleDateTime() {
  std::time_t t = 0;
  if (const char* env = std::getenv("SOURCE_DATE_EPOCH")) {
    char* end = nullptr;
    const long long v = std::strtoll(env, &end, 10);
    if (end != env && *end == '\0' && v >= 0) t = static_cast<std::time_t>(v);
  }
  std::tm utc{};
  gmtime_r(&t, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y:%m:%d %H:%M:%S", &utc);
  return text;
}

void WriteImage(const std::string& path, const cv::Mat& pixels) {
  io::PixelType type;
  switch (pixels.depth()) {
    case CV_8U:
      type = io::PixelType::kUint8;
      break;
    case CV_16U:
      type = io::PixelType::kUint16;
      break;
    case CV_32F:
      type = io::PixelType::kFloat;
      break;
    default:
      throw std::runtime_error(path + ": image to write must be 8-bit, 16-bit or float");
  }
  if (pixels.empty() || pixels.channels() > 4)
    throw std::runtime_error(path + ": image to write must be non-empty with 1-4 channels");
  const cv::Mat packed = pixels.isContinuous() ? pixels : pixels.clone();
  io::ImageSpec spec;
  spec.width = packed.cols;
  spec.height = packed.rows;
  spec.channels = packed.channels();
  spec.type = type;
  auto out = OpenOutput(path, spec);
  Finish(path, *out, out->Write(type, packed.data));
}

void WriteFrameImage(const std::string& path, const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::runtime_error(path + ": frame to write must be a non-empty 8-bit BGR image");
  const bool linear = EndsWith(path, ".exr");
  io::ImageSpec spec;
  spec.width = bgr.cols;
  spec.height = bgr.rows;
  spec.channels = 3;
  spec.type = linear ? io::PixelType::kHalf : io::PixelType::kUint8;
  spec.channel_names = {"R", "G", "B"};
  auto out = OpenOutput(path, spec);
  // BGR -> RGB (and to value / 255 for linear files).
  bool ok;
  if (linear) {
    std::vector<float> rgb(static_cast<std::size_t>(bgr.total()) * 3);
    for (int r = 0; r < bgr.rows; ++r) {
      const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
      for (int c = 0; c < bgr.cols; ++c) {
        float* px = &rgb[(static_cast<std::size_t>(r) * bgr.cols + c) * 3];
        px[0] = row[c][2] / 255.0f;
        px[1] = row[c][1] / 255.0f;
        px[2] = row[c][0] / 255.0f;
      }
    }
    ok = out->Write(io::PixelType::kFloat, rgb.data());
  } else {
    std::vector<unsigned char> rgb(static_cast<std::size_t>(bgr.total()) * 3);
    for (int r = 0; r < bgr.rows; ++r) {
      const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
      for (int c = 0; c < bgr.cols; ++c) {
        unsigned char* px = &rgb[(static_cast<std::size_t>(r) * bgr.cols + c) * 3];
        px[0] = row[c][2];
        px[1] = row[c][1];
        px[2] = row[c][0];
      }
    }
    ok = out->Write(io::PixelType::kUint8, rgb.data());
  }
  Finish(path, *out, ok);
}

cv::Mat ReadFrameImage(const std::string& path) {
  // A PNG is first decoded silently (io/png_check.hpp), so a truncated or corrupt one is
  // refused with our one line and no libpng line before it.
  if (const std::string error = io::PngDecodeError(path); !error.empty())
    throw std::runtime_error(path + ": corrupt image (" + error + ")");
  // So is an OpenEXR header (io/exr_check.hpp), before OpenEXR allocates what it claims.
  if (const std::string error = io::ExrHeaderError(path); !error.empty())
    throw std::runtime_error(path + ": corrupt image (" + error + ")");
  std::string error;
  auto in = io::media().OpenImage(path, error);
  if (!in) throw std::runtime_error(path + ": cannot read image (" + error + ")");
  const int w = in->width(), h = in->height(), nc = in->channels();
  if (w <= 0 || h <= 0 || nc <= 0) throw std::runtime_error(path + ": image has no pixels");
  std::vector<float> pixels(static_cast<std::size_t>(w) * h * nc);
  // Integer files arrive normalised to 0..1 as floats; float files (EXR) hold value / 255.
  if (!in->ReadFloat(nc, pixels.data()))
    throw std::runtime_error(path + ": corrupt image (" + in->error() + ")");
  cv::Mat bgr(h, w, CV_8UC3);
  const auto to8 = [](float v) {
    return static_cast<unsigned char>(std::clamp(std::lround(v * 255.0f), 0L, 255L));
  };
  for (int r = 0; r < h; ++r) {
    cv::Vec3b* row = bgr.ptr<cv::Vec3b>(r);
    for (int c = 0; c < w; ++c) {
      const float* px = &pixels[(static_cast<std::size_t>(r) * w + c) * nc];
      const float red = px[0];
      const float green = nc >= 3 ? px[1] : px[0];
      const float blue = nc >= 3 ? px[2] : px[0];
      row[c] = cv::Vec3b(to8(blue), to8(green), to8(red));
    }
  }
  return bgr;
}

}  // namespace roughscan::hw
