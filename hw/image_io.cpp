#include "hw/image_io.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <vector>

#include "io/png_check.hpp"

namespace roughscan::hw {

namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  std::string tail = s.substr(s.size() - suffix.size());
  std::transform(tail.begin(), tail.end(), tail.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return tail == suffix;
}

// Opens `path` for writing with `spec` plus the reproducible date; throws naming the file.
std::unique_ptr<OIIO::ImageOutput> OpenOutput(const std::string& path, OIIO::ImageSpec spec) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out)
    throw std::runtime_error(path + ": no image writer for this file name (" + OIIO::geterror() +
                             ")");
  spec.attribute("DateTime", ReproducibleDateTime());
  if (!out->open(path, spec))
    throw std::runtime_error(path + ": cannot write image (" + out->geterror() + ")");
  return out;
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
  OIIO::TypeDesc type;
  switch (pixels.depth()) {
    case CV_8U:
      type = OIIO::TypeDesc::UINT8;
      break;
    case CV_16U:
      type = OIIO::TypeDesc::UINT16;
      break;
    case CV_32F:
      type = OIIO::TypeDesc::FLOAT;
      break;
    default:
      throw std::runtime_error(path + ": image to write must be 8-bit, 16-bit or float");
  }
  if (pixels.empty() || pixels.channels() > 4)
    throw std::runtime_error(path + ": image to write must be non-empty with 1-4 channels");
  const cv::Mat packed = pixels.isContinuous() ? pixels : pixels.clone();
  auto out = OpenOutput(path, OIIO::ImageSpec(packed.cols, packed.rows, packed.channels(), type));
  if (!out->write_image(type, packed.data) || !out->close())
    throw std::runtime_error(path + ": writing image failed (" + out->geterror() + ")");
}

void WriteFrameImage(const std::string& path, const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::runtime_error(path + ": frame to write must be a non-empty 8-bit BGR image");
  const bool linear = EndsWith(path, ".exr");
  OIIO::ImageSpec spec(bgr.cols, bgr.rows, 3,
                       linear ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
  spec.channelnames = {"R", "G", "B"};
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
    ok = out->write_image(OIIO::TypeDesc::FLOAT, rgb.data());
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
    ok = out->write_image(OIIO::TypeDesc::UINT8, rgb.data());
  }
  if (!ok || !out->close())
    throw std::runtime_error(path + ": writing image failed (" + out->geterror() + ")");
}

cv::Mat ReadFrameImage(const std::string& path) {
  // A PNG is first decoded silently (io/png_check.hpp), so a truncated or corrupt one is
  // refused with our one line and no libpng line before it.
  if (const std::string error = io::PngDecodeError(path); !error.empty())
    throw std::runtime_error(path + ": corrupt image (" + error + ")");
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot read image (" + OIIO::geterror() + ")");
  const OIIO::ImageSpec& spec = in->spec();
  const int w = spec.width, h = spec.height, nc = spec.nchannels;
  if (w <= 0 || h <= 0 || nc <= 0) throw std::runtime_error(path + ": image has no pixels");
  std::vector<float> pixels(static_cast<std::size_t>(w) * h * nc);
  // Integer files arrive normalised to 0..1 as floats; float files (EXR) hold value / 255.
  if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, pixels.data()))
    throw std::runtime_error(path + ": corrupt image (" + in->geterror() + ")");
  in->close();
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
