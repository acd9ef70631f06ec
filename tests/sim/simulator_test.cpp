// The simulator against physics and geometry it must reproduce (issue 3, "What must
// hold"): stripe column on a flat plane from the calibration alone, occlusion ordering of
// the surface classes, stripe contrast falling with sunlight, bit-identical frames for a
// seed and for any thread count, the true profile on a known plane, a horizontal survey
// view, a band-pass filter that makes the stripe stand out in full sun.
#include "sim/simulator.hpp"

#include <cstdio>

#include <unistd.h>
#include <algorithm>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "core/base/surface_class.hpp"
#include "sim/camera_optics.hpp"

namespace roughscan::sim {
namespace {

SimConfig SmallScene(const std::string& type) {
  SimConfig c;
  c.terrain.base.type = *core::ParseChoice<TerrainSurface>(type);
  c.terrain.size_m = {0.9, 0.5};
  c.terrain.resolution_m = 0.001;
  c.platform.speed_m_s = 0.0;
  return c;
}

// A constant heightmap (32-bit float EXR) at `height_m`: a flat plane at a known height.
// The file is named by process and height: ctest runs the tests of this binary as
// parallel processes, and a shared name let one test read another's plane.
std::string FlatHeightmap(double height_m) {
  const std::string path =
      (std::filesystem::temp_directory_path() /
       ("roughscan_flat_test_" + std::to_string(::getpid()) + "_" +
        std::to_string(static_cast<long>(std::lround(height_m * 1e6))) + "um.exr"))
          .string();
  std::vector<float> px(64 * 64, static_cast<float>(height_m));
  auto out = OIIO::ImageOutput::create(path);
  EXPECT_TRUE(out);
  OIIO::ImageSpec spec(64, 64, 1, OIIO::TypeDesc::FLOAT);
  EXPECT_TRUE(out->open(path, spec));
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
  return path;
}

// Stripe column on each row from a laser-on minus laser-off pair (red channel): the
// centroid of the positive difference within 2 px of the row's maximum.
std::vector<double> MeasuredColumns(const cv::Mat& on, const cv::Mat& off) {
  std::vector<double> cols(on.rows, std::nan(""));
  for (int v = 0; v < on.rows; ++v) {
    int best = -1;
    double best_d = 0;
    for (int u = 0; u < on.cols; ++u) {
      const double d = double(on.at<cv::Vec3b>(v, u)[2]) - off.at<cv::Vec3b>(v, u)[2];
      if (d > best_d) best_d = d, best = u;
    }
    if (best < 0) continue;
    double s = 0, sw = 0;
    for (int u = std::max(0, best - 2); u <= std::min(on.cols - 1, best + 2); ++u) {
      const double d =
          std::max(0.0, double(on.at<cv::Vec3b>(v, u)[2]) - off.at<cv::Vec3b>(v, u)[2]);
      s += d * u, sw += d;
    }
    cols[v] = s / sw;
  }
  return cols;
}

// Column where row v sees the laser plane meet the robot-frame plane z = h, from the
// calibration alone: X_c = s (a + u b) on both planes gives u in closed form.
double PredictedColumn(const core::Calibration& cal, int v, double h) {
  const core::CameraIntrinsics& k = cal.camera;
  const Eigen::Vector3d a(-k.cx_px / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0), b(1.0 / k.fx_px, 0, 0);
  const Eigen::Vector3d r3 = cal.robot_from_camera.linear().row(2).transpose();
  const double tz = cal.robot_from_camera.translation().z();
  const Eigen::Vector3d& n = cal.lasers[0].normal_camera;
  const double off = cal.lasers[0].offset_m;
  return ((h - tz) * n.dot(a) - off * r3.dot(a)) / (off * r3.dot(b) - (h - tz) * n.dot(b));
}

TEST(SimulatorTest, FlatPlaneStripeAtThePredictedColumn) {
  for (double h : {0.0, 0.012}) {
    SimConfig c = SmallScene("heightmap");
    c.terrain.base.file = FlatHeightmap(h);
    c.terrain.base.cell_m = 0.02;
    c.platform.follow_terrain = false;  // robot frame on z = 0: the plane is at z = h
    c.sensor.laser.power_mw = 2.0;
    auto world = World::Build(c.terrain, 5);
    const core::Calibration cal = DefaultCalibrationFor(c.sensor);
    Simulator sim(world, c, cal, 5);
    core::Frame on, off;
    sim.Capture(on);
    sim.SetLaser(false);
    sim.Capture(off);
    const std::vector<double> cols = MeasuredColumns(on.bgr, off.bgr);
    std::vector<double> residual;
    for (int v = 0; v < on.bgr.rows; ++v) {
      ASSERT_FALSE(std::isnan(cols[v])) << v;
      residual.push_back(cols[v] - PredictedColumn(cal, v, h));
    }
    double mean = 0;
    for (double r : residual) mean += r / residual.size();
    std::vector<double> abs_res;
    for (double r : residual) abs_res.push_back(std::abs(r));
    std::nth_element(abs_res.begin(), abs_res.begin() + abs_res.size() / 2, abs_res.end());
    EXPECT_LT(std::abs(mean), 0.05) << "h = " << h;
    EXPECT_LT(abs_res[abs_res.size() / 2], 0.1) << "h = " << h;
    // The simulator's own truth agrees with the geometry too.
    const StripeTruth& truth = sim.truth().stripes[0];
    EXPECT_NEAR(truth.height_m[120], h, 1e-5);
    // 1.2 mm per pixel (paper §3.1): 12 mm of height moves the stripe about 10 px.
    if (h > 0) {
      EXPECT_NEAR(PredictedColumn(cal, 120, h) - PredictedColumn(cal, 120, 0.0), 12.0 / 1.2, 1.5);
    }
  }
}

TEST(SimulatorTest, TrueProfileOnAKnownPlane) {
  SimConfig c = SmallScene("heightmap");
  c.terrain.base.file = FlatHeightmap(0.007);
  c.terrain.base.cell_m = 0.02;
  c.platform.follow_terrain = false;
  auto world = World::Build(c.terrain, 2);
  Simulator sim(world, c, DefaultCalibrationFor(c.sensor), 2);
  core::Frame f;
  sim.Capture(f);
  std::vector<double> lateral, height;
  for (int i = -50; i <= 50; ++i) lateral.push_back(i * 0.001);
  sim.TrueProfile(0, lateral, height);
  for (std::size_t i = 0; i < lateral.size(); ++i)
    EXPECT_NEAR(height[i], 0.007, 1e-5) << lateral[i];
}

// Fraction of stripe rows whose lit point the camera cannot see, over a few frames.
double OccludedFraction(const std::string& type) {
  SimConfig c = SmallScene(type);
  c.platform.speed_m_s = 0.1;
  auto world = World::Build(c.terrain, 11);
  Simulator sim(world, c, DefaultCalibrationFor(c.sensor), 11);
  core::Frame f;
  double occluded = 0, rows = 0;
  for (int i = 0; i < 4; ++i) {
    sim.Capture(f);
    const StripeTruth& t = sim.truth().stripes[0];
    for (std::size_t v = 0; v < t.visible.size(); ++v) {
      if (std::isnan(t.height_m[v])) continue;
      rows += 1;
      occluded += (t.visible[v] && t.lit[v]) ? 0 : 1;
    }
  }
  return occluded / rows;
}

TEST(SimulatorTest, OcclusionIsLargerOnGrassThanGravelThanDirt) {
  const double grass = OccludedFraction("grass");
  const double gravel = OccludedFraction("gravel");
  const double dirt = OccludedFraction("dirt");
  EXPECT_GT(grass, gravel);
  EXPECT_GT(gravel, dirt);
  EXPECT_GT(grass, 0.2);  // blades hide much of the stripe, as the paper found
}

// Mean over rows of (laser on - laser off) / off in red at the true stripe column; the
// laser-off frame's mean levels (R, G, B) in `off_mean` when given.
double StripeContrast(double sun_w_m2, double bandpass_nm = 0.0, double power_mw = 1.0,
                      cv::Scalar* off_mean = nullptr) {
  SimConfig c = SmallScene("smooth");
  c.lighting.sun.irradiance_w_m2 = sun_w_m2;
  c.lighting.sun.elevation_deg = 50;
  c.sensor.camera.bandpass_nm = bandpass_nm;
  c.sensor.laser.power_mw = power_mw;
  auto world = World::Build(c.terrain, 4);
  Simulator sim(world, c, DefaultCalibrationFor(c.sensor), 4);
  core::Frame on, off;
  sim.Capture(on);
  const StripeTruth t = sim.truth().stripes[0];
  sim.SetLaser(false);
  sim.Capture(off);
  double sum = 0, n = 0;
  for (int v = 0; v < on.bgr.rows; ++v) {
    if (std::isnan(t.col_px[v])) continue;
    const int u = static_cast<int>(std::lround(t.col_px[v]));
    const double a = on.bgr.at<cv::Vec3b>(v, u)[2], b = off.bgr.at<cv::Vec3b>(v, u)[2];
    sum += (a - b) / std::max(b, 1.0), n += 1;
  }
  if (off_mean) {
    const cv::Scalar m = cv::mean(off.bgr);
    *off_mean = cv::Scalar(m[2], m[1], m[0]);
  }
  return sum / n;
}

// sensor.laser.power_mw = 0 is a dark laser: a "laser-on" frame is a laser-off frame, so
// the on/off difference at the true stripe column is noise around zero, far below 1 mW's.
TEST(SimulatorTest, ZeroPowerRendersLaserOffFrames) {
  const double lit = StripeContrast(0.0, 0.0, 1.0);
  const double dark = StripeContrast(0.0, 0.0, 0.0);
  EXPECT_GT(lit, 0.2);  // 1 mW in shade: a clear stripe (0.41 measured, seed 4)
  EXPECT_LT(std::abs(dark), 0.05 * lit) << "0 mW gives " << dark << ", 1 mW " << lit;
}

TEST(SimulatorTest, StripeContrastFallsAsTheSunRises) {
  double last = 1e9;
  for (double sun : {0.0, 100.0, 300.0, 1000.0}) {
    const double contrast = StripeContrast(sun);
    EXPECT_LT(contrast, last) << "sun " << sun;
    last = contrast;
    if (sun == 0.0) {
      EXPECT_GT(contrast, 0.1);  // clearly visible in shade
    }
    if (sun == 1000.0) {
      EXPECT_LT(contrast, 0.03);  // about lost in full sun (paper §5)
    }
  }
}

// A 10 nm band-pass filter at the laser line passes about 10 % of the red channel's
// sunlight and 90 % of the laser (CameraModelTest checks the rates), so at the same laser
// power the stripe stands out several times more in full sun. The camera then reads out
// red only: red is exposed to the controller's set point, while green and blue, which the
// filter leaves nearly dark, stay dark instead of being amplified by white balance.
TEST(SimulatorTest, BandPassFilterRaisesStripeContrastInFullSun) {
  for (double power_mw : {1.0, 5.0}) {
    cv::Scalar open_mean, filtered_mean;
    const double open = StripeContrast(1000.0, 0.0, power_mw, &open_mean);
    const double filtered = StripeContrast(1000.0, 10.0, power_mw, &filtered_mean);
    EXPECT_GT(filtered, 3.0 * open) << power_mw << " mW";
    EXPECT_GT(filtered, 0.05) << power_mw << " mW";
    // Red at the set point (0.45 x 255), not saturated; green and blue nearly black.
    EXPECT_NEAR(filtered_mean[0], 0.45 * 255, 15.0);
    EXPECT_LT(filtered_mean[1], 15.0);
    EXPECT_LT(filtered_mean[2], 15.0);
    // Without the filter the colour image is balanced and exposed as before.
    EXPECT_NEAR((open_mean[0] + open_mean[1] + open_mean[2]) / 3, 0.45 * 255, 15.0);
  }
}

// sensor.camera.bandpass_in_surveys (issue 18, docs/navigation.md "The filter and the survey
// camera"): with the fixed filter (true, the default) a laser-off frame in full sun is red only;
// with the flip mount (false) the filter swings out while the laser is off, so the laser-off
// frames, once the exposure loop has recovered from the ~40x swing in light, read as the same
// camera without any filter (bandpass_nm 0) does, and the laser-on frames are unchanged.
TEST(SimulatorTest, TheFlipMountSwingsTheFilterOutForLaserOffFrames) {
  const auto off_frames = [](double bandpass_nm, bool in_surveys, cv::Mat* first_on) {
    SimConfig c = SmallScene("smooth");
    c.lighting.sun.irradiance_w_m2 = 1000;
    c.lighting.sun.elevation_deg = 50;
    c.sensor.laser.power_mw = 50;
    c.sensor.camera.bandpass_nm = bandpass_nm;
    c.sensor.camera.bandpass_in_surveys = in_surveys;
    auto world = World::Build(c.terrain, 4);
    Simulator sim(world, c, DefaultCalibrationFor(c.sensor), 4);
    core::Frame f;
    for (int i = 0; i < 4; ++i) sim.Capture(f);  // laser on: the exposure loop settles
    if (first_on) *first_on = f.bgr.clone();
    sim.SetLaser(false);
    std::vector<cv::Scalar> means;  // per laser-off frame: (R, G, B)
    for (int i = 0; i < 8; ++i) {
      sim.Capture(f);
      const cv::Scalar m = cv::mean(f.bgr);
      means.push_back(cv::Scalar(m[2], m[1], m[0]));
    }
    return means;
  };
  cv::Mat on_fixed, on_flip;
  const std::vector<cv::Scalar> fixed = off_frames(10.0, true, &on_fixed);
  const std::vector<cv::Scalar> flip = off_frames(10.0, false, &on_flip);
  const std::vector<cv::Scalar> open = off_frames(0.0, true, nullptr);
  // Laser on: the filter is in front of the camera in both mounts.
  EXPECT_EQ(cv::norm(on_fixed, on_flip, cv::NORM_INF), 0.0);
  // Fixed filter: red only in every survey frame.
  for (const cv::Scalar& m : fixed) {
    EXPECT_LT(m[1], 15.0);
    EXPECT_LT(m[2], 15.0);
  }
  // Flip mount: the first laser-off frame is overexposed (the loop still has the filtered
  // exposure), the last is exposed and coloured like the unfiltered camera's.
  EXPECT_GT(flip.front()[1], 1.5 * open.back()[1]);
  const cv::Scalar& a = flip.back();
  const cv::Scalar& b = open.back();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 0.1 * b[k] + 3.0) << "channel " << k;
  EXPECT_GT(a[2], 40.0);  // blue, which the filter leaves nearly black
}

// Std (px) of the stripe's measured column about the calibration's prediction on a flat
// plane, over the rows of `frames` laser-on frames (each against a laser-off frame), for
// a lens of f-number `f_number` with or without speckle.
// Fixed exposure at f/2 (scaled by N^2 / 4): the stripe's peak about 115 DN at 5 mW.
constexpr double kSpeckleExposureS = 0.0005;
double FlatPlaneColumnNoisePx(double f_number, bool speckle, int frames) {
  SimConfig c = SmallScene("heightmap");
  c.terrain.base.file = FlatHeightmap(0.0);
  c.terrain.base.cell_m = 0.02;
  c.platform.follow_terrain = false;
  c.sensor.laser.power_mw = 5.0;
  c.sensor.camera.f_number = f_number;
  c.sensor.camera.speckle = speckle;
  // A fixed exposure, the same for both apertures' light (x N^2), that leaves the stripe's
  // peak below saturation: the optics alone, without the exposure loop's reaction to them.
  c.sensor.camera.exposure_control.enabled = false;
  c.sensor.camera.exposure_s = kSpeckleExposureS * f_number * f_number / 4.0;
  auto world = World::Build(c.terrain, 5);
  const core::Calibration cal = DefaultCalibrationFor(c.sensor);
  Simulator sim(world, c, cal, 5);
  core::Frame off, on;
  sim.SetLaser(false);
  sim.Capture(off);
  sim.SetLaser(true);
  double s2 = 0;
  int n = 0;
  for (int i = 0; i < frames; ++i) {
    sim.Capture(on);
    const std::vector<double> cols = MeasuredColumns(on.bgr, off.bgr);
    for (int v = 20; v < on.bgr.rows - 20; ++v) {
      if (std::isnan(cols[v])) continue;
      const double r = cols[v] - PredictedColumn(cal, v, 0.0);
      s2 += r * r, ++n;
    }
  }
  return std::sqrt(s2 / n);
}

// Laser speckle puts a floor under the stripe's centre: Dorsch, Haeusler and Herrmann
// (Applied Optics 33(7), 1994) give dz = C lambda / (2 pi sin u_obs sin theta), with C the
// contrast of the speckle field (1: fully developed, a rough surface under a coherent
// laser) and u_obs the observation aperture. The simulated speckle's share of the centre
// noise (its variance above that of the same scene without speckle, a fixed exposure that
// leaves the stripe unsaturated) must match that limit within a factor 2 at f/2 and f/8
// and grow as the aperture closes; docs/simulator.md has the numbers.
TEST(SimulatorTest, SpeckleNoiseOfTheCentreIsOfTheOrderOfTheSpeckleLimit) {
  SimConfig c = SmallScene("heightmap");
  const core::Calibration cal = DefaultCalibrationFor(c.sensor);
  // Height per pixel of stripe displacement at the image centre, and the geometry of the
  // limit there: the viewing ray's angle to the laser plane and the observation aperture.
  const int v = cal.camera.height_px / 2;
  const double px_per_m =
      std::abs(PredictedColumn(cal, v, 0.001) - PredictedColumn(cal, v, 0.0)) / 0.001;
  const core::CameraIntrinsics& k = cal.camera;
  const double u = PredictedColumn(cal, v, 0.0);
  const Eigen::Vector3d ray =
      Eigen::Vector3d((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0).normalized();
  const core::LaserPlane& plane = cal.lasers[0];
  const double distance_m = plane.offset_m / plane.normal_camera.dot(ray);
  const double sin_theta = std::abs(plane.normal_camera.dot(ray));
  std::vector<double> speckle_mm;
  for (double f_number : {2.0, 8.0}) {
    const double noise_px = FlatPlaneColumnNoisePx(f_number, true, 4);
    const double base_px = FlatPlaneColumnNoisePx(f_number, false, 4);
    const double speckle_m =
        std::sqrt(std::max(0.0, noise_px * noise_px - base_px * base_px)) / px_per_m;
    const double focal_m = k.fx_px * c.sensor.camera.pixel_pitch_m;
    const double sin_u = 0.5 * focal_m / f_number / distance_m;
    const double limit_m = SpeckleLimitM(1.0, 650e-9, sin_u, sin_theta);
    std::printf("f/%.0f: noise %.3f px (no speckle %.3f px), speckle %.3f mm, limit %.3f mm\n",
                f_number, noise_px, base_px, speckle_m * 1e3, limit_m * 1e3);
    EXPECT_GT(speckle_m, 0.5 * limit_m) << "f/" << f_number;
    EXPECT_LT(speckle_m, 2.0 * limit_m) << "f/" << f_number;
    speckle_mm.push_back(speckle_m * 1e3);
  }
  // The limit grows as N: 4-fold from f/2 to f/8.
  EXPECT_GT(speckle_mm[1], 2.0 * speckle_mm[0]);
}

// A rolling shutter exposes each row at its own time: the first and the last rows of a
// frame taken while driving are those of a global-shutter frame taken from where the
// robot was at that row's time (the same noise stream, a fixed exposure).
TEST(SimulatorTest, RollingShutterRowsSeeTheGroundFromWhereTheRobotWasThen) {
  const auto frame = [](double start_x_m, double readout_s) {
    SimConfig c = SmallScene("gravel");
    c.platform.speed_m_s = 0.2;
    c.platform.start_x_m = start_x_m;
    c.platform.follow_terrain = false;
    c.sensor.camera.exposure_control.enabled = false;
    c.sensor.camera.exposure_s = 0.004;
    c.sensor.camera.rolling_shutter_s = readout_s;
    auto world = World::Build(c.terrain, 3);
    Simulator sim(world, c, DefaultCalibrationFor(c.sensor), 3);
    core::Frame f;
    sim.Capture(f);
    return f.bgr.clone();
  };
  const double x0 = 0.3, readout = 0.05, speed = 0.2;
  const cv::Mat rolling = frame(x0, readout);
  // 60 bands of 4 rows in 32 groups: rows 0-3 are the first group (middle row 2), rows
  // 232-239 the last (middle row 236).
  const double dt_first = (2.0 / 240 - 0.5) * readout, dt_last = (236.0 / 240 - 0.5) * readout;
  const cv::Mat early = frame(x0 + speed * dt_first, 0.0);
  const cv::Mat late = frame(x0 + speed * dt_last, 0.0);
  const cv::Mat global = frame(x0, 0.0);
  const auto max_diff = [](const cv::Mat& a, const cv::Mat& b, int r0, int r1) {
    double m = 0;
    cv::Mat d;
    cv::absdiff(a.rowRange(r0, r1), b.rowRange(r0, r1), d);
    cv::minMaxLoc(d.reshape(1), nullptr, &m);
    return m;
  };
  EXPECT_LE(max_diff(rolling, early, 0, 4), 1.0);
  EXPECT_LE(max_diff(rolling, late, 232, 240), 1.0);
  // The global shutter sees those rows 5 mm elsewhere: the gravel differs.
  EXPECT_GT(max_diff(rolling, global, 0, 4), 20.0);
  EXPECT_GT(max_diff(rolling, global, 232, 240), 20.0);
}

std::size_t HashFrames(std::uint64_t seed) {
  SimConfig c = SmallScene("gravel");
  c.lighting.sun.irradiance_w_m2 = 600;
  c.platform.speed_m_s = 0.1;
  c.platform.jitter.vertical_std_m = 0.001;
  c.platform.vibration.amplitude_m = 0.0005;
  c.sensor.camera.motion_blur_samples = 2;
  auto world = World::Build(c.terrain, seed);
  Simulator sim(world, c, DefaultCalibrationFor(c.sensor), seed);
  std::size_t h = 0;
  core::Frame f;
  for (int i = 0; i < 3; ++i) {
    sim.Capture(f);
    const std::string bytes(reinterpret_cast<const char*>(f.bgr.data),
                            f.bgr.total() * f.bgr.elemSize());
    h = h * 1000003u ^ std::hash<std::string>{}(bytes);
  }
  return h;
}

TEST(SimulatorTest, SameSeedGivesIdenticalImages) {
  EXPECT_EQ(HashFrames(21), HashFrames(21));
  EXPECT_NE(HashFrames(21), HashFrames(22));
}

// The renderer splits the image over threads; the noise is a pure function of the pixel,
// so one thread and two give the same bytes.
TEST(SimulatorTest, ImagesDoNotDependOnTheThreadCount) {
  std::size_t one = 0, two = 0;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = HashFrames(21);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = HashFrames(21);
  }
  EXPECT_EQ(one, two);
}

TEST(SimulatorTest, HorizontalSurveyViewSeesTerrainFarAhead) {
  SimConfig c;
  c.terrain.base.type = TerrainSurface::kDirt;
  c.terrain.size_m = {10.0, 6.0};
  c.terrain.resolution_m = 0.01;
  auto world = World::Build(c.terrain, 3);
  Simulator sim(world, c, DefaultCalibrationFor(c.sensor), 3);
  sim.SetLaser(false);
  sim.SetPanTilt(0.0, 45.0 * 3.14159265358979 / 180.0);  // optical axis horizontal
  core::Frame f;
  sim.Capture(f);
  const cv::Mat& depth = sim.truth().depth_m;
  int far = 0, sky = 0;
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const float d = depth.at<float>(v, u);
      far += std::isfinite(d) && d > 2.0f;
      sky += std::isinf(d);
    }
  EXPECT_GT(far, depth.total() / 10);
  EXPECT_GT(sky, depth.total() / 10);
  EXPECT_FALSE(f.laser_on);
}

}  // namespace
}  // namespace roughscan::sim

namespace roughscan::sim {
namespace {

// Three frames of every surface class on a small terrain (the sanitizer subset's render of
// each class, issue 19): each frame an image of the camera's size that is not all black,
// and the stripe's true heights, where lit, finite and within 0.1 m of the ground.
TEST(SimulatorTest, ThreeFramesOfEachClassRender) {
  for (const auto& entry : core::kSurfaceClassNames) {
    if (entry.value == core::SurfaceClass::kUnknown) continue;
    const std::string name(entry.name);
    SCOPED_TRACE(name);
    SimConfig c = SmallScene(name);
    c.terrain.size_m = {0.7, 0.4};
    c.terrain.resolution_m = 0.002;
    auto world = World::Build(c.terrain, 4);
    Simulator sim(world, c, DefaultCalibrationFor(c.sensor), 4);
    for (int f = 0; f < 3; ++f) {
      core::Frame frame;
      ASSERT_TRUE(sim.Capture(frame));
      ASSERT_EQ(frame.bgr.cols, c.sensor.camera.width_px);
      ASSERT_EQ(frame.bgr.rows, c.sensor.camera.height_px);
      EXPECT_GT(cv::mean(frame.bgr)[2], 1.0);
      int lit = 0;
      for (double h : sim.truth().stripes[0].height_m)
        if (!std::isnan(h)) {
          ++lit;
          EXPECT_LT(std::abs(h), 0.1);
        }
      EXPECT_GT(lit, 0);
    }
  }
}

}  // namespace
}  // namespace roughscan::sim
