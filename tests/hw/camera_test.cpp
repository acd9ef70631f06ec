#include "hw/camera.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>

#include <opencv2/videoio.hpp>

#include "core/measure/pipeline.hpp"
#include "hw/image_io.hpp"

namespace roughscan::hw {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("roughscan_cam_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// Simulator-like frames: a textured ground moving along the columns by 3 px per frame,
// and a red laser stripe whose column wanders from row to row like a rough profile.
std::vector<cv::Mat> MakeFrames(int n, std::uint64_t seed) {
  const int w = 320, h = 240, shift_px = 3;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> grain(40, 120);
  cv::Mat ground(h, w + n * shift_px, CV_8UC3);
  for (auto it = ground.begin<cv::Vec3b>(); it != ground.end<cv::Vec3b>(); ++it) {
    const int g = grain(rng);
    *it = cv::Vec3b(static_cast<unsigned char>(g * 0.8), static_cast<unsigned char>(g),
                    static_cast<unsigned char>(g * 1.1));
  }
  std::normal_distribution<double> roughness(0.0, 1.5);
  std::vector<cv::Mat> frames;
  for (int f = 0; f < n; ++f) {
    cv::Mat frame = ground(cv::Rect(f * shift_px, 0, w, h)).clone();
    for (int r = 0; r < h; ++r) {
      const double col = 160.0 + 6.0 * std::sin(r / 11.0 + 0.4 * f) + roughness(rng);
      for (int c = static_cast<int>(col) - 4; c <= static_cast<int>(col) + 4; ++c) {
        const double add = 120.0 * std::exp(-0.5 * (c - col) * (c - col) / 1.2);
        cv::Vec3b& p = frame.at<cv::Vec3b>(r, c);
        p[2] = static_cast<unsigned char>(std::min(255.0, p[2] + add));
      }
    }
    frames.push_back(frame);
  }
  return frames;
}

std::vector<cv::Mat> ReadAll(const std::string& source, double* fps = nullptr) {
  Camera camera;
  CameraOptions o;
  o.source = source;
  camera.Open(o);
  EXPECT_TRUE(camera.control_report().empty());  // files have no controls
  std::vector<cv::Mat> out;
  core::Frame f;
  while (camera.Read(f)) {
    EXPECT_EQ(f.index, static_cast<std::int64_t>(out.size()));
    EXPECT_DOUBLE_EQ(f.time_s, static_cast<double>(f.index) / camera.fps());
    out.push_back(f.bgr.clone());
  }
  if (fps) *fps = camera.fps();
  return out;
}

TEST(CameraTest, LosslessVideoAndImageSequencesGiveTheSameFrames) {
  const fs::path dir = FreshDir("video");
  const std::vector<cv::Mat> frames = MakeFrames(12, 3);
  // FFV1 in AVI through OpenCV's FFmpeg writer: lossless, so bit-exact frames.
  const std::string video = (dir / "run.avi").string();
  {
    cv::VideoWriter writer(video, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 10.0,
                           frames[0].size());
    ASSERT_TRUE(writer.isOpened()) << "this OpenCV cannot write FFV1";
    for (const auto& f : frames) writer.write(f);
  }
  fs::create_directories(dir / "seq");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06zu.png", i);
    WriteFrameImage((dir / "seq" / name).string(), frames[i]);
  }
  double video_fps = 0;
  const auto from_video = ReadAll(video, &video_fps);
  const auto from_pattern = ReadAll((dir / "seq" / "frame_%06d.png").string());
  const auto from_directory = ReadAll((dir / "seq").string());
  EXPECT_DOUBLE_EQ(video_fps, 10.0);
  ASSERT_EQ(from_video.size(), frames.size());
  ASSERT_EQ(from_pattern.size(), frames.size());
  ASSERT_EQ(from_directory.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(cv::norm(from_video[i], frames[i], cv::NORM_INF), 0.0) << "video frame " << i;
    EXPECT_EQ(cv::norm(from_pattern[i], frames[i], cv::NORM_INF), 0.0) << "pattern frame " << i;
    EXPECT_EQ(cv::norm(from_directory[i], frames[i], cv::NORM_INF), 0.0) << "dir frame " << i;
  }
  fs::remove_all(dir);
}

// Roughness of every frame of `source` through the core pipeline (the default head).
struct PipelineRun {
  std::vector<std::vector<double>> instant_variance_m2;
  std::vector<std::vector<double>> col_px;
  int measured = 0;
};

PipelineRun RunPipeline(const std::string& source) {
  Camera camera;
  CameraOptions o;
  o.source = source;
  camera.Open(o);
  core::RoughnessPipeline pipeline(core::DefaultCalibration(), core::ProcessingConfig{});
  PipelineRun run;
  core::Frame f;
  while (camera.Read(f)) {
    const core::FrameResult& r = pipeline.Step(f);
    run.instant_variance_m2.push_back(r.instant_variance_m2);
    run.col_px.push_back(r.profiles.empty() ? std::vector<double>{} : r.profiles[0].col_px);
    run.measured += r.has_measurement ? 1 : 0;
  }
  return run;
}

// Equal element by element, NaN equal to NaN.
void ExpectSame(const std::vector<std::vector<double>>& a,
                const std::vector<std::vector<double>>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), b[i].size()) << what << " frame " << i;
    for (std::size_t k = 0; k < a[i].size(); ++k) {
      if (std::isnan(a[i][k]) && std::isnan(b[i][k])) continue;
      EXPECT_EQ(a[i][k], b[i][k]) << what << " frame " << i << " element " << k;
    }
  }
}

TEST(CameraTest, PipelineGivesTheSameRoughnessFromVideoAndImageSequence) {
  const fs::path dir = FreshDir("pipeline");
  const std::vector<cv::Mat> frames = MakeFrames(10, 8);
  const std::string video = (dir / "run.mkv").string();
  {
    cv::VideoWriter writer(video, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 10.0,
                           frames[0].size());
    ASSERT_TRUE(writer.isOpened());
    for (const auto& f : frames) writer.write(f);
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06zu.png", i);
    WriteFrameImage((dir / name).string(), frames[i]);
  }
  const PipelineRun from_video = RunPipeline(video);
  const PipelineRun from_images = RunPipeline(dir.string());
  EXPECT_GT(from_video.measured, 5);  // the stripe is found: the comparison means something
  EXPECT_EQ(from_video.measured, from_images.measured);
  ExpectSame(from_video.instant_variance_m2, from_images.instant_variance_m2, "variance");
  ExpectSame(from_video.col_px, from_images.col_px, "stripe column");
  fs::remove_all(dir);
}

// Each frame says how the source delivered it: an MJPEG video and JPEG files are mjpeg
// (4:2:0 chroma), a lossless video and PNG files rgb; files add nothing to the control
// report (a device reports its FOURCC there).
TEST(CameraTest, FramesCarryTheDeliveredPixelFormat) {
  EXPECT_EQ(PixelFormatOfFourcc(cv::VideoWriter::fourcc('M', 'J', 'P', 'G')),
            core::PixelFormat::kMjpeg);
  EXPECT_EQ(PixelFormatOfFourcc(cv::VideoWriter::fourcc('Y', 'U', 'Y', 'V')),
            core::PixelFormat::kYuyv);
  EXPECT_EQ(PixelFormatOfFourcc(cv::VideoWriter::fourcc('F', 'F', 'V', '1')),
            core::PixelFormat::kRgb);
  EXPECT_EQ(PixelFormatOfFile("a/b.JPG"), core::PixelFormat::kMjpeg);
  EXPECT_EQ(PixelFormatOfFile("a/b.png"), core::PixelFormat::kRgb);
  const fs::path dir = FreshDir("formats");
  const std::vector<cv::Mat> frames = MakeFrames(3, 5);
  const auto first_format = [](const std::string& source, std::string* report = nullptr) {
    Camera camera;
    CameraOptions o;
    o.source = source;
    camera.Open(o);
    core::Frame f;
    EXPECT_TRUE(camera.Read(f)) << source;
    if (report) *report = std::to_string(camera.control_report().size());
    return f.pixel_format;
  };
  for (const char c : {'M', 'F'}) {
    const bool mjpeg = c == 'M';
    const std::string video = (dir / (mjpeg ? "mjpeg.avi" : "ffv1.avi")).string();
    {
      const int fourcc = mjpeg ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                               : cv::VideoWriter::fourcc('F', 'F', 'V', '1');
      cv::VideoWriter writer(video, cv::CAP_FFMPEG, fourcc, 10.0, frames[0].size());
      ASSERT_TRUE(writer.isOpened()) << video;
      for (const auto& f : frames) writer.write(f);
    }
    std::string report;
    EXPECT_EQ(first_format(video, &report),
              mjpeg ? core::PixelFormat::kMjpeg : core::PixelFormat::kRgb);
    EXPECT_EQ(report, "0");
  }
  for (const char* ext : {"jpg", "png"}) {
    const fs::path seq = dir / ext;
    fs::create_directories(seq);
    for (std::size_t i = 0; i < frames.size(); ++i)
      WriteFrameImage((seq / ("frame_" + std::to_string(i) + "." + ext)).string(), frames[i]);
    const core::PixelFormat want =
        std::string(ext) == "jpg" ? core::PixelFormat::kMjpeg : core::PixelFormat::kRgb;
    EXPECT_EQ(first_format(seq.string()), want) << ext;
    EXPECT_EQ(first_format((seq / (std::string("frame_%d.") + ext)).string()), want) << ext;
  }
  fs::remove_all(dir);
}

TEST(CameraTest, SourcesAreClassified) {
  EXPECT_EQ(ClassifyCameraSource("0"), CameraSourceKind::kDevice);
  EXPECT_EQ(ClassifyCameraSource("/dev/video2"), CameraSourceKind::kDevice);
  EXPECT_EQ(ClassifyCameraSource("x/frame_%04d.png"), CameraSourceKind::kImagePattern);
  EXPECT_EQ(ClassifyCameraSource(fs::temp_directory_path().string()),
            CameraSourceKind::kImageDirectory);
  EXPECT_EQ(ClassifyCameraSource("run.mkv"), CameraSourceKind::kVideoFile);
}

TEST(CameraTest, AbsentSourcesFailWithTheirName) {
  Camera camera;
  CameraOptions o;
  o.source = "/dev/video97";
  try {
    camera.Open(o);
    FAIL();
  } catch (const CameraError& e) {
    EXPECT_TRUE(e.absent());
    EXPECT_EQ(std::string(e.what()), "camera /dev/video97: no such device");
  }
  o.source = "97";
  EXPECT_THROW(camera.Open(o), CameraError);
  o.source = "/nonexistent/run.avi";
  try {
    camera.Open(o);
    FAIL();
  } catch (const CameraError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/run.avi: no such video file");
  }
  const fs::path empty = FreshDir("empty");
  o.source = empty.string();
  EXPECT_THROW(camera.Open(o), CameraError);
  fs::remove_all(empty);
}

TEST(CameraTest, ACorruptVideoIsRefused) {
  const fs::path dir = FreshDir("corrupt");
  const std::string path = (dir / "junk.avi").string();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fputs("this is not a video", f);
    std::fclose(f);
  }
  Camera camera;
  CameraOptions o;
  o.source = path;
  EXPECT_THROW(camera.Open(o), CameraError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roughscan::hw
