#include "sim/camera_optics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <opencv2/imgcodecs.hpp>  // the IMWRITE_/IMREAD_ flags (io/media.hpp calls the codec)
#include <opencv2/imgproc.hpp>

#include "io/media.hpp"
#include "sim/random_streams.hpp"

namespace roughscan::sim {

namespace {

// g(a) of camera_optics.hpp: the mean of exp(-x^2 / 2) over pairs of points of a segment
// of length a (in units of sigma), i.e. (1 / a^2) int_{-a}^{a} (a - |x|) exp(-x^2 / 2) dx.
double PairAverage(double a) {
  if (a < 1e-6) return 1.0;
  return 2.0 / (a * a) *
         (a * std::sqrt(std::numbers::pi / 2.0) * std::erf(a / std::numbers::sqrt2) -
          (1.0 - std::exp(-0.5 * a * a)));
}

// Speckle intensity per pixel, one Gamma(M, 1/M) draw per lit pixel (grains below a pixel).
void PixelSpeckle(const SpeckleModel& model, const std::vector<float>& laser_rate, int width,
                  int height, std::uint64_t key, std::vector<float>& intensity) {
  const double shape = model.grains_per_px;
  for (int v = 0; v < height; ++v) {
    std::mt19937_64 rng(Mix64(key ^ Mix64(static_cast<std::uint64_t>(v) + 1)));
    std::gamma_distribution<double> gamma(shape, 1.0 / shape);
    for (int u = 0; u < width; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * width + u;
      if (laser_rate[p] > 0) intensity[p] = static_cast<float>(gamma(rng));
    }
  }
}

// Speckle intensity from a complex Gaussian field on a 2 x 2 sub-pixel grid over the lit
// pixels' bounding box, low-passed to the grain (grains of a pixel or more).
void FieldSpeckle(const SpeckleModel& model, double pixel_pitch_m,
                  const std::vector<float>& laser_rate, int width, int height, std::uint64_t key,
                  std::vector<float>& intensity) {
  int u0 = width, u1 = -1, v0 = height, v1 = -1;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u)
      if (laser_rate[static_cast<std::size_t>(v) * width + u] > 0)
        u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  if (u1 < 0) return;
  // Filtering white noise with a Gaussian of std s gives the field correlation
  // exp(-r^2 / (4 s^2)), hence the intensity correlation exp(-r^2 / (2 s^2)): s = sigma.
  constexpr int kSub = 2;
  const double s = model.sigma_m / (pixel_pitch_m / kSub);
  const int radius = static_cast<int>(std::ceil(4.0 * s));
  const int bw = (u1 - u0 + 1) * kSub + 2 * radius, bh = (v1 - v0 + 1) * kSub + 2 * radius;
  cv::Mat re(bh, bw, CV_32F), im(bh, bw, CV_32F);
  for (int y = 0; y < bh; ++y) {
    std::mt19937_64 rng(Mix64(key ^ Mix64(static_cast<std::uint64_t>(y) + 0x51ED)));
    std::normal_distribution<float> normal;
    for (int x = 0; x < bw; ++x) re.at<float>(y, x) = normal(rng), im.at<float>(y, x) = normal(rng);
  }
  const cv::Mat kernel = cv::getGaussianKernel(2 * radius + 1, s, CV_64F);
  double k2 = 0.0;
  for (int i = 0; i < kernel.rows; ++i) k2 += kernel.at<double>(i) * kernel.at<double>(i);
  cv::sepFilter2D(re, re, CV_32F, kernel, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  cv::sepFilter2D(im, im, CV_32F, kernel, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  // Each filtered component has variance (sum k^2)^2: the intensity's mean is twice that.
  const double mean = 2.0 * k2 * k2;
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      double sum = 0.0;
      for (int j = 0; j < kSub; ++j)
        for (int i = 0; i < kSub; ++i) {
          const int y = radius + (v - v0) * kSub + j, x = radius + (u - u0) * kSub + i;
          const double a = re.at<float>(y, x), b = im.at<float>(y, x);
          sum += a * a + b * b;
        }
      intensity[static_cast<std::size_t>(v) * width + u] =
          static_cast<float>(sum / (kSub * kSub * mean));
    }
}

// A normalised 1-D kernel whose variance is sigma^2 (px): three taps [a, 1 - 2a, a] with
// 2a = sigma^2 below 0.8 px, where a sampled Gaussian's variance falls short of sigma^2;
// the sampled Gaussian above (its variance is then sigma^2 to better than 1e-5).
cv::Mat BlurKernel(double sigma) {
  if (sigma < 0.8) {
    const double a = 0.5 * sigma * sigma;
    return (cv::Mat_<double>(3, 1) << a, 1.0 - 2.0 * a, a);
  }
  return cv::getGaussianKernel(2 * static_cast<int>(std::ceil(4.0 * sigma)) + 1, sigma, CV_64F);
}

}  // namespace

SpeckleModel::SpeckleModel(double wavelength_m, double f_number, double pixel_pitch_m) {
  grain_m = 2.44 * wavelength_m * f_number;
  sigma_m = std::numbers::sqrt2 * wavelength_m * f_number / std::numbers::pi;
  const double g = PairAverage(pixel_pitch_m / sigma_m);
  grains_per_px = 1.0 / (g * g);
}

double SpeckleModel::Contrast() const { return 1.0 / std::sqrt(grains_per_px); }

double SpeckleLimitM(double contrast, double wavelength_m, double sin_u_obs, double sin_theta) {
  return contrast * wavelength_m / (2.0 * std::numbers::pi * sin_u_obs * sin_theta);
}

void ApplySpeckle(const SpeckleModel& model, double pixel_pitch_m,
                  const std::vector<float>& laser_rate, const double laser_channel[3], int width,
                  int height, std::uint64_t noise_key, std::vector<float>& rate) {
  std::vector<float> intensity(laser_rate.size(), 1.0f);
  if (model.sigma_m < 0.5 * pixel_pitch_m)
    PixelSpeckle(model, laser_rate, width, height, noise_key, intensity);
  else
    FieldSpeckle(model, pixel_pitch_m, laser_rate, width, height, noise_key, intensity);
  for (std::size_t p = 0; p < laser_rate.size(); ++p) {
    if (laser_rate[p] <= 0) continue;
    const double extra = (intensity[p] - 1.0) * laser_rate[p];
    for (int c = 0; c < 3; ++c)
      rate[3 * p + c] =
          static_cast<float>(std::max(0.0, rate[3 * p + c] + extra * laser_channel[c]));
  }
}

double DefocusLens::BlurSigmaPx(double depth_m) const {
  const double aperture = focal_m / f_number;
  const double s = std::max(focus_m, 1.001 * focal_m);
  // Circle of confusion: c = A f |d - s| / (d (s - f)); a point at infinity gives A f / (s - f).
  const double c = std::isfinite(depth_m) && depth_m > 0
                       ? aperture * focal_m * std::abs(depth_m - s) / (depth_m * (s - focal_m))
                       : aperture * focal_m / (s - focal_m);
  const double diffraction = 0.42 * wavelength_m * f_number;
  return std::sqrt(0.0625 * c * c + diffraction * diffraction) / pixel_pitch_m;
}

void ApplyDefocus(const DefocusLens& lens, const cv::Mat& depth_m, int width, int height,
                  std::vector<float>& rate) {
  // Blur levels (px). Each pixel mixes the two levels around its sigma with weights linear
  // in the variance, so the mixture has exactly the pixel's variance sigma^2.
  static constexpr std::array<double, 12> kLevels = {0.0, 0.35, 0.7, 1.0, 1.4,  2.0,
                                                     2.8, 4.0,  5.6, 8.0, 11.0, 16.0};
  const auto level_above = [](double s) {
    const std::size_t k = std::upper_bound(kLevels.begin(), kLevels.end(), s) - kLevels.begin();
    return std::min(k, kLevels.size() - 1);
  };
  std::vector<float> sigma(static_cast<std::size_t>(width) * height);
  std::array<bool, kLevels.size()> needed{};
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const double d = depth_m.empty() ? std::numeric_limits<double>::infinity()
                                       : static_cast<double>(depth_m.at<float>(v, u));
      const double s = std::min(kLevels.back(), lens.BlurSigmaPx(d));
      sigma[static_cast<std::size_t>(v) * width + u] = static_cast<float>(s);
      const std::size_t k = level_above(s);
      needed[k] = needed[k - 1] = true;
    }
  const cv::Mat sharp(height, width, CV_32FC3, rate.data());
  std::array<cv::Mat, kLevels.size()> blurred;
  blurred[0] = sharp.clone();
  for (std::size_t k = 1; k < kLevels.size(); ++k) {
    if (!needed[k]) continue;
    const cv::Mat kernel = BlurKernel(kLevels[k]);
    cv::sepFilter2D(blurred[0], blurred[k], CV_32F, kernel, kernel, cv::Point(-1, -1), 0,
                    cv::BORDER_REFLECT);
  }
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * width + u;
      const double s = sigma[p];
      const std::size_t k = level_above(s);
      const double a = kLevels[k - 1], b = kLevels[k];
      const double f = std::clamp((s * s - a * a) / (b * b - a * a), 0.0, 1.0);
      const cv::Vec3f lo = blurred[k - 1].at<cv::Vec3f>(v, u);
      const cv::Vec3f hi = f > 0 ? blurred[k].at<cv::Vec3f>(v, u) : lo;
      for (int c = 0; c < 3; ++c) rate[3 * p + c] = static_cast<float>((1 - f) * lo[c] + f * hi[c]);
    }
}

void ApplyBlooming(double blooming, double full_well_e, int width, int height, int channels,
                   std::vector<float>& charge_e) {
  if (blooming <= 0) return;
  std::vector<float> next;
  for (int pass = 0; pass < 64; ++pass) {
    next = charge_e;
    double largest = 0.0;
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u)
        for (int c = 0; c < channels; ++c) {
          const std::size_t i = (static_cast<std::size_t>(v) * width + u) * channels + c;
          const double excess = charge_e[i] - full_well_e;
          if (excess <= 0) continue;
          largest = std::max(largest, excess);
          next[i] -= static_cast<float>(excess);
          // A quarter of the spilled part to each neighbour; off the sensor it is lost.
          const float share = static_cast<float>(0.25 * blooming * excess);
          if (u > 0) next[i - channels] += share;
          if (u + 1 < width) next[i + channels] += share;
          if (v > 0) next[i - static_cast<std::size_t>(width) * channels] += share;
          if (v + 1 < height) next[i + static_cast<std::size_t>(width) * channels] += share;
        }
    charge_e.swap(next);
    if (largest <= 1e-3) break;
  }
}

void ApplyPixelFormat(PixelFormat format, int jpeg_quality, cv::Mat& bgr) {
  if (format == PixelFormat::kRgb) return;
  if (format == PixelFormat::kMjpeg) {
    std::vector<std::uint8_t> jpeg;
    io::media().imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
    bgr = io::media().imdecode(jpeg, cv::IMREAD_COLOR);
    return;
  }
  // YUYV: one Cr and one Cb per horizontal pair of pixels (rounded mean of the two).
  cv::Mat ycrcb;
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  for (int v = 0; v < ycrcb.rows; ++v) {
    auto* row = ycrcb.ptr<cv::Vec3b>(v);
    for (int u = 0; u + 1 < ycrcb.cols; u += 2)
      for (int c = 1; c < 3; ++c) {
        const auto mean = static_cast<std::uint8_t>((row[u][c] + row[u + 1][c] + 1) / 2);
        row[u][c] = row[u + 1][c] = mean;
      }
  }
  cv::cvtColor(ycrcb, bgr, cv::COLOR_YCrCb2BGR);
}

}  // namespace roughscan::sim
