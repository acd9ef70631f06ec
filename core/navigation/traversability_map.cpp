#include "core/navigation/traversability_map.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

namespace roughscan::core {

Eigen::Vector2d WorldFromRobot(const Pose2& pose, const Eigen::Vector2d& p) {
  const double c = std::cos(pose.heading_rad), s = std::sin(pose.heading_rad);
  return {pose.x_m + c * p.x() - s * p.y(), pose.y_m + s * p.x() + c * p.y()};
}

Eigen::Vector2d RobotFromWorld(const Pose2& pose, const Eigen::Vector2d& w) {
  const double c = std::cos(pose.heading_rad), s = std::sin(pose.heading_rad);
  const double dx = w.x() - pose.x_m, dy = w.y() - pose.y_m;
  return {c * dx + s * dy, -s * dx + c * dy};
}

TraversabilityMap::TraversabilityMap(double x_min_m, double y_min_m, double x_max_m, double y_max_m,
                                     const TraversabilityMapOptions& options)
    : options_(options), x0_(x_min_m), y0_(y_min_m) {
  if (!(options_.resolution_m > 0))
    throw std::invalid_argument("TraversabilityMap: resolution_m must be > 0, got " +
                                std::to_string(options_.resolution_m));
  if (!(x_max_m > x_min_m && y_max_m > y_min_m))
    throw std::invalid_argument("TraversabilityMap: empty extent");
  nx_ = static_cast<int>(std::ceil((x_max_m - x_min_m) / options_.resolution_m));
  ny_ = static_cast<int>(std::ceil((y_max_m - y_min_m) / options_.resolution_m));
  const std::size_t n = static_cast<std::size_t>(nx_) * ny_;
  traversability_.assign(n, std::numeric_limits<float>::quiet_NaN());
  colour_.assign(n, cv::Vec3f(0, 0, 0));
  state_.assign(n, 0);
}

bool TraversabilityMap::Cell(const Eigen::Vector2d& w, int& ix, int& iy) const {
  ix = static_cast<int>(std::floor((w.x() - x0_) / options_.resolution_m));
  iy = static_cast<int>(std::floor((w.y() - y0_) / options_.resolution_m));
  return ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_;
}

Eigen::Vector2d TraversabilityMap::CellCentre(int ix, int iy) const {
  return {x0_ + (ix + 0.5) * options_.resolution_m, y0_ + (iy + 0.5) * options_.resolution_m};
}

double TraversabilityMap::TraversabilityAt(const Eigen::Vector2d& w) const {
  int ix, iy;
  if (!Cell(w, ix, iy)) return std::numeric_limits<double>::quiet_NaN();
  return traversability_[Index(ix, iy)];
}

bool TraversabilityMap::ColourAt(const Eigen::Vector2d& w, cv::Vec3d& bgr) const {
  int ix, iy;
  if (!Cell(w, ix, iy) || state_[Index(ix, iy)] != 1) return false;
  bgr = colour_[Index(ix, iy)];
  return true;
}

int TraversabilityMap::IntegrateSurvey(const Mosaic& mosaic, const Segmentation& segmentation,
                                       const std::vector<RegionBelief>& beliefs,
                                       const Pose2& pose) {
  // Cells in the square around the robot within range; each centre is projected into the
  // mosaic (flat earth: the point on z = 0) and takes the belief of the region there.
  const double range = options_.range_m;
  int ix0, iy0, ix1, iy1;
  Cell({pose.x_m - range, pose.y_m - range}, ix0, iy0);
  Cell({pose.x_m + range, pose.y_m + range}, ix1, iy1);
  ix0 = std::max(ix0, 0);
  iy0 = std::max(iy0, 0);
  ix1 = std::min(ix1, nx_ - 1);
  iy1 = std::min(iy1, ny_ - 1);
  int written = 0;
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      const Eigen::Vector2d w = CellCentre(ix, iy);
      const Eigen::Vector2d r = RobotFromWorld(pose, w);
      if (r.norm() > range || r.x() <= 0) continue;
      cv::Point2d px;
      if (!mosaic.PixelOf(Eigen::Vector3d(r.x(), r.y(), 0.0), px)) continue;
      const int u = static_cast<int>(std::lround(px.x)), v = static_cast<int>(std::lround(px.y));
      if (u < 0 || v < 0 || u >= mosaic.valid.cols || v >= mosaic.valid.rows) continue;
      if (!mosaic.valid.at<std::uint8_t>(v, u)) continue;
      const std::size_t i = Index(ix, iy);
      if (state_[i] == 2) continue;  // measured under the laser: keep
      const int region = segmentation.labels.at<std::int32_t>(v, u);
      traversability_[i] = static_cast<float>(beliefs[region].traversability);
      colour_[i] = segmentation.regions[region].mean_bgr;
      state_[i] = 1;
      ++written;
    }
  }
  return written;
}

void TraversabilityMap::ObserveMeasured(const Eigen::Vector2d& w, double heading_rad,
                                        double half_width_m, double traversability) {
  // Cells along the stripe: w + s * (-sin h, cos h), |s| <= half width.
  const double step = 0.5 * options_.resolution_m;
  for (double s = -half_width_m; s <= half_width_m + 1e-9; s += step) {
    const Eigen::Vector2d p =
        w + s * Eigen::Vector2d(-std::sin(heading_rad), std::cos(heading_rad));
    int ix, iy;
    if (!Cell(p, ix, iy)) continue;
    const std::size_t i = Index(ix, iy);
    traversability_[i] = static_cast<float>(traversability);
    state_[i] = 2;
  }
}

cv::Mat TraversabilityMap::ToImage() const {
  cv::Mat img(ny_, nx_, CV_8UC1);
  for (int iy = 0; iy < ny_; ++iy) {
    std::uint8_t* row = img.ptr<std::uint8_t>(ny_ - 1 - iy);
    for (int ix = 0; ix < nx_; ++ix) {
      const float t = traversability_[Index(ix, iy)];
      // occupancy = 1 - t; pixel = 255 * (1 - occupancy) = 255 t; unknown 205.
      row[ix] = std::isnan(t)
                    ? 205
                    : static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(t, 0.0f, 1.0f)));
    }
  }
  return img;
}

void TraversabilityMap::SaveRosMap(const std::string& stem) const {
  const std::string pgm = stem + ".pgm";
  const cv::Mat img = ToImage();
  {
    std::ofstream os(pgm, std::ios::binary);
    if (!os) throw std::runtime_error(pgm + ": cannot write the map image");
    os << "P5\n# roughscan traversability map, resolution " << options_.resolution_m << " m/cell\n"
       << nx_ << " " << ny_ << "\n255\n";
    for (int y = 0; y < ny_; ++y) os.write(img.ptr<const char>(y), nx_);
    if (!os) throw std::runtime_error(pgm + ": write failed");
  }
  const std::string yaml = stem + ".yaml";
  std::ofstream ys(yaml);
  if (!ys) throw std::runtime_error(yaml + ": cannot write the map description");
  const std::string image_name = pgm.substr(pgm.find_last_of('/') + 1);
  ys << "image: " << image_name << "\n"
     << "resolution: " << options_.resolution_m << "\n"
     << "origin: [" << x0_ << ", " << y0_ << ", 0.0]\n"
     << "negate: 0\n"
     << "occupied_thresh: " << options_.occupied_threshold << "\n"
     << "free_thresh: " << options_.free_threshold << "\n"
     << "mode: trinary\n";
  if (!ys) throw std::runtime_error(yaml + ": write failed");
}

}  // namespace roughscan::core
