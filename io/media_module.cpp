// libroughscan_media.so: io/media.hpp's interfaces on OpenImageIO, OpenCV's imgcodecs and
// videoio, and the contrib ximgproc. The only roughscan code linked against them; loaded
// by io::media() with dlopen on first use.
#include <OpenImageIO/imageio.h>

#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include "io/media.hpp"

namespace roughscan::io {

namespace {

OIIO::TypeDesc ToOiio(PixelType type) {
  switch (type) {
    case PixelType::kUint8:
      return OIIO::TypeDesc::UINT8;
    case PixelType::kUint16:
      return OIIO::TypeDesc::UINT16;
    case PixelType::kUint32:
      return OIIO::TypeDesc::UINT32;
    case PixelType::kHalf:
      return OIIO::TypeDesc::HALF;
    case PixelType::kFloat:
      return OIIO::TypeDesc::FLOAT;
    case PixelType::kOther:
      break;
  }
  return OIIO::TypeDesc::UNKNOWN;
}

PixelType FromOiio(OIIO::TypeDesc type) {
  if (type == OIIO::TypeDesc::UINT8) return PixelType::kUint8;
  if (type == OIIO::TypeDesc::UINT16) return PixelType::kUint16;
  if (type == OIIO::TypeDesc::UINT32) return PixelType::kUint32;
  if (type == OIIO::TypeDesc::HALF) return PixelType::kHalf;
  if (type == OIIO::TypeDesc::FLOAT) return PixelType::kFloat;
  return PixelType::kOther;
}

class OiioInput final : public ImageInput {
 public:
  explicit OiioInput(std::unique_ptr<OIIO::ImageInput> in) : in_(std::move(in)) {}
  int width() const override { return in_->spec().width; }
  int height() const override { return in_->spec().height; }
  int channels() const override { return in_->spec().nchannels; }
  PixelType stored() const override { return FromOiio(in_->spec().format); }
  bool ReadFloat(int n, float* pixels) override {
    const bool ok = in_->read_image(0, 0, 0, n, OIIO::TypeDesc::FLOAT, pixels) && !in_->has_error();
    if (!ok) error_ = in_->geterror();
    in_->close();
    return ok;
  }
  std::string error() override { return error_.empty() ? in_->geterror() : error_; }

 private:
  std::unique_ptr<OIIO::ImageInput> in_;
  std::string error_;
};

class OiioOutput final : public ImageOutput {
 public:
  explicit OiioOutput(std::unique_ptr<OIIO::ImageOutput> out) : out_(std::move(out)) {}
  bool Write(PixelType type, const void* pixels) override {
    return out_->write_image(ToOiio(type), pixels);
  }
  bool Close() override { return out_->close(); }
  std::string error() override { return out_->geterror(); }

 private:
  std::unique_ptr<OIIO::ImageOutput> out_;
};

class CvVideo final : public VideoCapture {
 public:
  bool open(const std::string& source, int api) override { return capture_.open(source, api); }
  bool open(int index, int api) override { return capture_.open(index, api); }
  bool isOpened() const override { return capture_.isOpened(); }
  bool read(cv::Mat& image) override { return capture_.read(image); }
  double get(int property) const override { return capture_.get(property); }
  bool set(int property, double value) override { return capture_.set(property, value); }

 private:
  cv::VideoCapture capture_;
};

class CvGraph final : public GraphSegmentation {
 public:
  CvGraph(double sigma, float k, int min_size)
      : graph_(cv::ximgproc::segmentation::createGraphSegmentation(sigma, k, min_size)) {}
  void processImage(const cv::Mat& src, cv::Mat& dst) override { graph_->processImage(src, dst); }

 private:
  cv::Ptr<cv::ximgproc::segmentation::GraphSegmentation> graph_;
};

class Module final : public Media {
 public:
  std::unique_ptr<ImageInput> OpenImage(const std::string& path, std::string& error) override {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
      error = OIIO::geterror();
      return nullptr;
    }
    return std::make_unique<OiioInput>(std::move(in));
  }
  std::unique_ptr<ImageOutput> CreateImage(const std::string& path, const ImageSpec& spec,
                                           std::string& error) override {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
      error = "no image writer for this file name (" + OIIO::geterror() + ")";
      return nullptr;
    }
    OIIO::ImageSpec s(spec.width, spec.height, spec.channels, ToOiio(spec.type));
    if (!spec.channel_names.empty()) s.channelnames = spec.channel_names;
    if (!spec.date_time.empty()) s.attribute("DateTime", spec.date_time);
    if (!out->open(path, s)) {
      error = "cannot write image (" + out->geterror() + ")";
      return nullptr;
    }
    return std::make_unique<OiioOutput>(std::move(out));
  }
  bool imwrite(const std::string& path, const cv::Mat& image,
               const std::vector<int>& params) override {
    return cv::imwrite(path, image, params);
  }
  bool imencode(const std::string& ext, const cv::Mat& image, std::vector<unsigned char>& buffer,
                const std::vector<int>& params) override {
    return cv::imencode(ext, image, buffer, params);
  }
  cv::Mat imdecode(const std::vector<unsigned char>& buffer, int flags) override {
    return cv::imdecode(buffer, flags);
  }
  cv::Mat imread(const std::string& path, int flags) override { return cv::imread(path, flags); }
  std::unique_ptr<VideoCapture> NewVideoCapture() override { return std::make_unique<CvVideo>(); }
  std::unique_ptr<GraphSegmentation> NewGraphSegmentation(double sigma, float k,
                                                          int min_size) override {
    return std::make_unique<CvGraph>(sigma, k, min_size);
  }
};

}  // namespace

}  // namespace roughscan::io

// The module's one entry point (io/media.cpp looks it up by name).
extern "C" __attribute__((visibility("default"))) roughscan::io::Media* roughscan_media_module() {
  static roughscan::io::Module module;
  return &module;
}
