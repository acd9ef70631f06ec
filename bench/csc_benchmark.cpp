// Survey segmentation budgets (issue 6): CSC on a 320 x 1200 mosaic <= 20 ms median, and one
// survey step end to end (mosaic -> SNN -> CSC -> labels -> map -> navigator; rendering
// excluded) <= 50 ms. The graph-based baseline (OpenCV ximgproc) runs on the same image.
// Run: build/bench/csc_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include "core/base/math.hpp"
#include "core/navigation/navigator.hpp"
#include "core/navigation/region_labeller.hpp"
#include "core/navigation/traversability_map.hpp"
#include "core/survey/csc_segmenter.hpp"
#include "core/survey/mosaic.hpp"
#include "core/survey/snn_filter.hpp"
#include "core/survey/survey.hpp"

namespace roughscan {
namespace {

constexpr double kDeg = core::kDegToRad;

// Ground colour of an outdoor scene on the plane z = 0: a winding dirt path 1 m wide in a
// textured lawn with grey gravel patches (seeded per-point hash noise as texture).
cv::Vec3b GroundColour(double x, double y) {
  const std::uint64_t h =
      std::hash<long long>{}(static_cast<long long>(std::floor(x * 200)) * 1000003 +
                             static_cast<long long>(std::floor(y * 200)));
  const double n = ((h % 1000) / 1000.0 - 0.5) * 30.0;
  const double centre = 0.8 * std::sin(x * 2 * CV_PI / 8.0);
  cv::Vec3d c(40, 130, 60);                                              // lawn
  if (std::abs(y - centre) < 0.5) c = cv::Vec3d(75, 115, 150);           // dirt
  if (std::hypot(x - 2.5, y + 1.2) < 0.6) c = cv::Vec3d(130, 130, 125);  // gravel
  return cv::Vec3b(cv::saturate_cast<std::uint8_t>(c[0] + n),
                   cv::saturate_cast<std::uint8_t>(c[1] + n),
                   cv::saturate_cast<std::uint8_t>(c[2] + n));
}

cv::Mat RenderView(const core::Calibration& c, double pan, double tilt) {
  const Eigen::Isometry3d robot_from_camera = core::RobotFromCameraAt(c, pan, tilt);
  cv::Mat img(c.camera.height_px, c.camera.width_px, CV_8UC3, cv::Scalar(230, 200, 170));
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const Eigen::Vector3d d =
          robot_from_camera.linear() * Eigen::Vector3d((u - c.camera.cx_px) / c.camera.fx_px,
                                                       (v - c.camera.cy_px) / c.camera.fy_px, 1.0);
      if (d.z() >= -1e-3) continue;
      const Eigen::Vector3d p =
          robot_from_camera.translation() - robot_from_camera.translation().z() / d.z() * d;
      img.at<cv::Vec3b>(v, u) = GroundColour(p.x(), p.y());
    }
  return img;
}

// A 320 x 1200 mosaic-like image: the ground seen ahead, stretched to the benchmark size.
cv::Mat MosaicImage() {
  cv::Mat img(1200, 320, CV_8UC3);
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u)
      img.at<cv::Vec3b>(v, u) = GroundColour((1200 - v) * 0.004, (160 - u) * 0.006);
  cv::Mat smooth;
  core::SnnFilter(img, smooth, {});
  return smooth;
}

void BM_Csc320x1200(benchmark::State& state) {
  const cv::Mat image = MosaicImage();
  core::CscOptions options;  // min_region_px 60, as the navigation runs it
  core::CscSegmenter csc(options);
  core::Segmentation seg;
  for (auto _ : state) {
    csc.Segment(image, seg);
    benchmark::DoNotOptimize(seg.labels.data);
  }
  state.counters["regions"] = static_cast<double>(seg.regions.size());
}
BENCHMARK(BM_Csc320x1200)->Unit(benchmark::kMillisecond);

void BM_GraphBaseline320x1200(benchmark::State& state) {
  const cv::Mat image = MosaicImage();
  auto graph = cv::ximgproc::segmentation::createGraphSegmentation(0.5, 400.0, 60);
  cv::Mat labels;
  for (auto _ : state) {
    graph->processImage(image, labels);
    benchmark::DoNotOptimize(labels.data);
  }
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  state.counters["regions"] = max_label + 1;
}
BENCHMARK(BM_GraphBaseline320x1200)->Unit(benchmark::kMillisecond);

void BM_Snn320x1200(benchmark::State& state) {
  cv::Mat img(1200, 320, CV_8UC3);
  cv::randu(img, 0, 255);
  cv::Mat out;
  const int radius = static_cast<int>(state.range(0));
  for (auto _ : state) {
    core::SnnFilter(img, out, {.radius_px = radius});
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_Snn320x1200)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_SurveyStep(benchmark::State& state) {
  const core::Calibration c = core::DefaultCalibration();
  std::vector<core::SurveyView> views;
  for (double t : core::SurveyTilts(c, 15 * kDeg)) views.push_back({RenderView(c, 0, t), 0, t});
  core::MosaicBuilder builder(c);
  core::Mosaic mosaic;
  cv::Mat smooth;
  core::CscOptions csc_options;  // min_region_px 60, as the navigation runs it
  core::CscSegmenter csc(csc_options);
  core::Segmentation seg;
  core::RegionLabeller labeller({});
  core::TraversabilityMap map(-2, -5, 12, 5, {});
  core::Navigator navigator({});
  const core::Pose2 pose{0, 0, 0};
  for (auto _ : state) {
    builder.Build(views, mosaic);
    core::SnnFilter(mosaic.bgr, smooth, {});
    csc.Segment(smooth, seg);
    cv::Point2d a, b;
    mosaic.PixelOf({0.15, 0.1, 0}, a);
    mosaic.PixelOf({0.35, -0.1, 0}, b);
    const auto beliefs =
        labeller.Label(seg, cv::Rect(cv::Point(a), cv::Point(b)), 0.002, core::SurfaceClass::kDirt);
    map.IntegrateSurvey(mosaic, seg, beliefs, pose);
    const core::NavigationDecision d = navigator.Decide(map, pose);
    benchmark::DoNotOptimize(d.heading_change_rad);
  }
  state.counters["mosaic_px"] = static_cast<double>(mosaic.bgr.total());
}
BENCHMARK(BM_SurveyStep)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roughscan
