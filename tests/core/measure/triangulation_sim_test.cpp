// Triangulation against the simulator's truth with the head pitched (issue 15): the robot's
// pitch at exposure time tilts camera and laser together, so the stripe's triangulated
// points, taken to the world by the pose of that exposure, must lie on the surface whatever
// the pitch. A sinusoid across the stripe (constant along travel, so the laser sheet's
// thickness does not matter) is measured from frames pitched by up to a few degrees; its
// amplitude must come back within 1.5 %, and the robot-frame heights must match the
// simulator's true profile at the measured lateral positions. Also the cause of the
// webcam's gravel under-read (docs/roughness.md, "Why gravel reads low on the webcam"): a
// thick sheet on relief that varies along travel lights a band of the surface, not a line;
// its centre of gravity is the band's mean height, pulled further by the shading that
// changes across the band on a curved surface (the camera views the band obliquely, so a
// shift of the band's weight along travel reads as height), and the relief under-reads
// where a thin sheet's does not.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include "core/base/math.hpp"
#include "core/measure/stripe_extractor.hpp"
#include "core/measure/triangulation.hpp"
#include "sim/simulator.hpp"

namespace roughscan::core {
namespace {

constexpr double kCellM = 0.001;
constexpr int kNx = 900, kNy = 500;  // heightmap pixels: 0.9 x 0.5 m at 1 mm

// A 32-bit float EXR heightmap of z(x, y) on the terrain's grid (x = i cell, y = y0 + j
// cell with y0 = -(ny - 1) cell / 2, as sim/terrain.cpp places a heightmap), named by
// process and tag (ctest runs this binary's tests as parallel processes).
template <class F>
std::string Heightmap(const std::string& tag, F z) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("roughscan_trisim_" + std::to_string(::getpid()) + "_" + tag + ".exr"))
                               .string();
  std::vector<float> px(static_cast<std::size_t>(kNx) * kNy);
  const double y0 = -0.5 * (kNy - 1) * kCellM;
  for (int j = 0; j < kNy; ++j)
    for (int i = 0; i < kNx; ++i)
      px[static_cast<std::size_t>(j) * kNx + i] =
          static_cast<float>(z(i * kCellM, y0 + j * kCellM));
  auto out = OIIO::ImageOutput::create(path);
  EXPECT_TRUE(out);
  OIIO::ImageSpec spec(kNx, kNy, 1, OIIO::TypeDesc::FLOAT);
  EXPECT_TRUE(out->open(path, spec));
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
  return path;
}

// The default head over the heightmap in the dark (the image is the stripe alone, no
// laser-off frame needed), fixed exposure, the laser below saturation.
sim::SimConfig DarkScene(const std::string& heightmap, double thickness_m) {
  sim::SimConfig c;
  c.terrain.base.type = sim::TerrainSurface::kHeightmap;
  c.terrain.base.file = heightmap;
  c.terrain.base.cell_m = kCellM;
  c.terrain.size_m = {0.9, 0.5};
  c.terrain.resolution_m = kCellM;
  c.lighting.sun.irradiance_w_m2 = 0.0;
  c.lighting.sky.irradiance_w_m2 = 0.0;
  c.platform.speed_m_s = 0.1;
  c.platform.follow_terrain = false;
  c.sensor.camera.exposure_control.enabled = false;
  c.sensor.laser.thickness_m = thickness_m;
  return c;
}

// One frame's stripe: per row, the robot-frame point from the extraction's column.
struct StripePoints {
  std::vector<Eigen::Vector3d> robot;
  int saturated = 0;  // stripe pixels at full scale
};

StripePoints Measure(const cv::Mat& bgr, const Calibration& cal, Extraction extraction) {
  cv::Mat red(bgr.rows, bgr.cols, CV_32FC1);
  StripePoints out;
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      const int r = bgr.at<cv::Vec3b>(v, u)[2];
      red.at<float>(v, u) = static_cast<float>(r);
      out.saturated += r == 255;
    }
  std::vector<double> col(bgr.rows);
  std::vector<float> conf(bgr.rows);
  ExtractStripe(red, 0, {.extraction = extraction}, col, conf);
  const Triangulator tri(cal, 0, TriangulationMode::kExact);
  for (int v = 0; v < bgr.rows; ++v) {
    Eigen::Vector3d p;
    if (conf[v] > 0.5f && std::isfinite(col[v]) && tri.ExactPoint(v, col[v], p))
      out.robot.push_back(p);
  }
  return out;
}

// Least-squares z = a sin(w s) + b cos(w s) + c over (s, z) pairs: the amplitude hypot(a, b)
// and the RMS residual.
struct SineFit {
  double amplitude = kNaN, rms = kNaN;
};
SineFit FitSine(const std::vector<double>& s, const std::vector<double>& z, double w) {
  Eigen::MatrixXd a(s.size(), 3);
  Eigen::VectorXd b(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    a.row(i) << std::sin(w * s[i]), std::cos(w * s[i]), 1.0;
    b(i) = z[i];
  }
  const Eigen::Vector3d x = a.colPivHouseholderQr().solve(b);
  SineFit f;
  f.amplitude = std::hypot(x(0), x(1));
  f.rms = std::sqrt((a * x - b).squaredNorm() / s.size());
  return f;
}

TEST(TriangulationSimTest, PitchedHeadMeasuresASinusoidAcrossTheStripe) {
  constexpr double kAmplitudeM = 0.006, kWavelengthM = 0.05;
  const double w = 2 * kPi / kWavelengthM;
  sim::SimConfig c = DarkScene(
      Heightmap("sine", [&](double, double y) { return kAmplitudeM * std::sin(w * y); }), 0.001);
  c.platform.jitter.pitch_std_deg = 3.0;  // the head's pitch at each exposure
  c.platform.jitter.roll_std_deg = 1.0;
  c.platform.jitter.vertical_std_m = 0.005;
  constexpr std::uint64_t kSeed = 7;
  const auto world = sim::World::Build(c.terrain, kSeed);
  const Calibration cal = sim::DefaultCalibrationFor(c.sensor);
  sim::Simulator simulator(world, c, cal, kSeed);
  double largest_pitch = 0.0;
  Frame frame;
  for (int f = 0; f < 6; ++f) {
    ASSERT_TRUE(simulator.Capture(frame));
    const sim::GroundTruth& truth = simulator.truth();
    const Eigen::Matrix3d r = truth.world_from_robot.linear();
    const double pitch = std::asin(-r(2, 0));
    largest_pitch = std::max(largest_pitch, std::abs(pitch));
    const StripePoints m = Measure(frame.bgr, cal, Extraction::kGaussian);
    ASSERT_EQ(m.saturated, 0) << "frame " << f << ": the stripe must not clip for this test";
    ASSERT_GT(m.robot.size(), 150u) << "frame " << f;
    // In the world, by the pose of this exposure: the surface, z = A sin(w y).
    std::vector<double> y, z, lateral, height;
    for (const Eigen::Vector3d& p : m.robot) {
      const Eigen::Vector3d q = truth.world_from_robot * p;
      y.push_back(q.y());
      z.push_back(q.z());
      lateral.push_back(p.y());
      height.push_back(p.z());
    }
    const SineFit fit = FitSine(y, z, w);
    EXPECT_NEAR(fit.amplitude / kAmplitudeM, 1.0, 0.015)
        << "frame " << f << ", pitch " << pitch / kDegToRad << " deg";
    EXPECT_LT(fit.rms, 0.03 * kAmplitudeM) << "frame " << f;
    // In the robot frame: the simulator's true profile at the measured lateral positions.
    std::vector<double> true_height;
    simulator.TrueProfile(0, lateral, true_height);
    double sum_sq = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < height.size(); ++i)
      if (std::isfinite(true_height[i])) sum_sq += std::pow(height[i] - true_height[i], 2), ++n;
    ASSERT_GT(n, 150) << "frame " << f;
    EXPECT_LT(std::sqrt(sum_sq / n), 0.03 * kAmplitudeM) << "frame " << f;
  }
  // The frames were pitched (else the test would not test the pitch).
  EXPECT_GT(largest_pitch, 2.0 * kDegToRad);
}

// Mean over the rows of one frame's measured heights and of the true heights at the same
// lateral positions (robot frame).
struct FrameHeights {
  double measured = kNaN, truth = kNaN;
};
FrameHeights MeanHeights(const sim::Simulator& simulator, const StripePoints& m) {
  std::vector<double> lateral, true_height;
  for (const Eigen::Vector3d& p : m.robot) lateral.push_back(p.y());
  simulator.TrueProfile(0, lateral, true_height);
  double sm = 0, st = 0;
  int n = 0;
  for (std::size_t i = 0; i < lateral.size(); ++i)
    if (std::isfinite(true_height[i])) sm += m.robot[i].z(), st += true_height[i], ++n;
  FrameHeights h;
  if (n > 100) h.measured = sm / n, h.truth = st / n;
  return h;
}

// Relief along travel alone, z = A sin(w x) (every row of a frame sees the same height, which
// changes as the robot moves), measured through a sheet of FWHM `thickness_m`: the slope of
// the frames' measured mean height on the true height under the sheet's centre plane.
double HeightGainAlongTravel(double thickness_m, Extraction extraction, double wavelength_m) {
  constexpr double kAmplitudeM = 0.0012;
  const double w = 2 * kPi / wavelength_m;
  sim::SimConfig c =
      DarkScene(Heightmap("travel" + std::to_string(std::lround(thickness_m * 1e6)),
                          [&](double x, double) { return kAmplitudeM * std::sin(w * x); }),
                thickness_m);
  c.platform.speed_m_s = 0.037;     // 3.7 mm a frame: about a quarter wavelength of 15 mm
  c.sensor.camera.focal_px = 1350;  // 0.4 mm per pixel: a 0.5 mm sheet spans a pixel or two
  // The same peak irradiance for every thickness (the power spread over the sheet's width),
  // below saturation.
  c.sensor.laser.power_mw *= thickness_m / 0.002;
  constexpr std::uint64_t kSeed = 3;
  const auto world = sim::World::Build(c.terrain, kSeed);
  const Calibration cal = sim::DefaultCalibrationFor(c.sensor);
  sim::Simulator simulator(world, c, cal, kSeed);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  Frame frame;
  for (int f = 0; f < 9; ++f) {
    EXPECT_TRUE(simulator.Capture(frame));
    const StripePoints m = Measure(frame.bgr, cal, extraction);
    EXPECT_EQ(m.saturated, 0) << "frame " << f;
    const FrameHeights h = MeanHeights(simulator, m);
    if (!std::isfinite(h.measured)) continue;
    sx += h.truth, sy += h.measured, sxx += h.truth * h.truth, sxy += h.truth * h.measured, ++n;
  }
  EXPECT_GE(n, 8);
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

TEST(TriangulationSimTest, ThickSheetCentreOfGravityLosesReliefAlongTravel) {
  // Relief of 15 mm wavelength along travel (gravel's stones are of that size), seen through
  // the webcam's 2 mm sheet and through a 0.5 mm one.
  constexpr double kWavelengthM = 0.015;
  const double thin = HeightGainAlongTravel(0.0005, Extraction::kCog, kWavelengthM);
  const double thick = HeightGainAlongTravel(0.002, Extraction::kCog, kWavelengthM);
  const double thick_peak = HeightGainAlongTravel(0.002, Extraction::kGaussian, kWavelengthM);
  // Measured at this commit: 0.966, 0.843 and 0.961. The thin sheet's heights are the
  // truth's; the thick sheet's centre of gravity loses a sixth of the relief, where the
  // 3-point peak on the same frames does not: the loss is the centre, not the geometry.
  EXPECT_NEAR(thin, 1.0, 0.05);
  EXPECT_LT(thick, 0.9);
  EXPECT_GT(thick_peak, 0.93);
}

// The same 2 mm frames through `apex` (core/measure/stripe_extractor.hpp): the midpoints of
// the line's level sets, extrapolated to zero width, are where the sheet's centre plane
// meets the surface, so the thick sheet's relief comes back as the thin sheet's does, where
// the centre of gravity of the same frames loses a sixth.
TEST(TriangulationSimTest, ThickSheetApexKeepsReliefAlongTravel) {
  constexpr double kWavelengthM = 0.015;
  const double apex = HeightGainAlongTravel(0.002, Extraction::kApex, kWavelengthM);
  const double cog = HeightGainAlongTravel(0.002, Extraction::kCog, kWavelengthM);
  // Measured: apex 0.962, cog 0.843 (the 3-point peak 0.961, above).
  EXPECT_NEAR(apex, 1.0, 0.05);
  EXPECT_GT(apex - cog, 0.08);
}

}  // namespace
}  // namespace roughscan::core
