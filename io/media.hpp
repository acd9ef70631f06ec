// Image files, codecs and video through a module loaded on first use (docs/design.md,
// "Image and video libraries"). OpenImageIO, OpenCV's imgcodecs and videoio and the
// contrib ximgproc bring about 240 shared libraries with them (GDAL, FFmpeg, GStreamer,
// ...); loading them costs a process about 0.35 s of CPU before main(). Linked into every
// roughscan binary they made each `roughscan` start, each test case's process and each
// sweep run pay it, though most read no image. So they are linked only into
// `libroughscan_media.so` (io/media_module.cpp), which media() opens with dlopen the first
// time a caller needs one of them; a verb that reads and writes no such file never loads it.
//
// The interfaces below are the calls roughscan makes, with the libraries' own names and
// flags (cv::IMREAD_*, cv::IMWRITE_*, cv::CAP_*: plain constants of the OpenCV headers,
// which callers may include without linking the libraries).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace roughscan::io {

// How an image file stores its pixels.
enum class PixelType { kUint8, kUint16, kUint32, kHalf, kFloat, kOther };

// An image file open for reading (OpenImageIO's ImageInput).
class ImageInput {
 public:
  virtual ~ImageInput() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  virtual int channels() const = 0;
  virtual PixelType stored() const = 0;
  // Reads channels 0..n-1 of every pixel as float, interleaved, row by row (integer
  // formats normalised to 0..1 as OpenImageIO does). False on a read error, including a
  // truncated file that read "successfully" with the reader recording an error.
  virtual bool ReadFloat(int n, float* pixels) = 0;
  virtual std::string error() = 0;
};

// What an image file to write holds.
struct ImageSpec {
  int width = 0;
  int height = 0;
  int channels = 0;
  PixelType type = PixelType::kUint8;  // as stored: kUint8, kUint16, kHalf or kFloat
  std::vector<std::string> channel_names = {};  // empty: the format's defaults
  std::string date_time = {};                   // the file's DateTime attribute ("" for none)
};

// An image file open for writing (OpenImageIO's ImageOutput).
class ImageOutput {
 public:
  virtual ~ImageOutput() = default;
  // width x height x channels values of `type` (kUint8, kUint16 or kFloat), interleaved.
  virtual bool Write(PixelType type, const void* pixels) = 0;
  virtual bool Close() = 0;
  virtual std::string error() = 0;
};

// cv::VideoCapture's calls that roughscan makes.
class VideoCapture {
 public:
  virtual ~VideoCapture() = default;
  virtual bool open(const std::string& source, int api) = 0;
  virtual bool open(int index, int api) = 0;
  virtual bool isOpened() const = 0;
  virtual bool read(cv::Mat& image) = 0;
  virtual double get(int property) const = 0;
  virtual bool set(int property, double value) = 0;
};

// cv::ximgproc::segmentation::GraphSegmentation (Felzenszwalb-Huttenlocher).
class GraphSegmentation {
 public:
  virtual ~GraphSegmentation() = default;
  virtual void processImage(const cv::Mat& src, cv::Mat& dst) = 0;
};

// What the module provides.
class Media {
 public:
  virtual ~Media() = default;
  // nullptr with `error` set when the file cannot be opened (missing, unknown format).
  virtual std::unique_ptr<ImageInput> OpenImage(const std::string& path, std::string& error) = 0;
  // nullptr with `error` set when no writer knows the file name or the file cannot be opened.
  virtual std::unique_ptr<ImageOutput> CreateImage(const std::string& path,
                                                   const ImageSpec& spec,
                                                   std::string& error) = 0;
  virtual bool imwrite(const std::string& path, const cv::Mat& image,
                       const std::vector<int>& params) = 0;
  virtual bool imencode(const std::string& ext, const cv::Mat& image,
                        std::vector<unsigned char>& buffer, const std::vector<int>& params) = 0;
  virtual cv::Mat imdecode(const std::vector<unsigned char>& buffer, int flags) = 0;
  virtual cv::Mat imread(const std::string& path, int flags) = 0;
  virtual std::unique_ptr<VideoCapture> NewVideoCapture() = 0;
  virtual std::unique_ptr<GraphSegmentation> NewGraphSegmentation(double sigma, float k,
                                                                  int min_size) = 0;
};

// The module, loaded on the first call. Looked for, in order: the file the environment's
// ROUGHSCAN_MEDIA_MODULE names; lib/roughscan/libroughscan_media.so beside the running
// executable's bin/ (an installed tree moved elsewhere); the build tree's module; the
// install prefix's. Throws std::runtime_error with one line (every place tried and
// dlopen's reason) when none loads.
Media& media();

// Whether this process has loaded the module (tests: a verb that touches no image file
// must not).
bool MediaLoaded();

}  // namespace roughscan::io
