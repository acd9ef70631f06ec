#include "core/base/calibration.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>

namespace roughscan::core {

namespace {

constexpr double kDefaultLaserHeightM = 0.50;  // laser source above the ground

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("calibration: " + what);
}

// Reads a ROS/OpenCV style matrix node {rows, cols, data} into an Eigen matrix.
Eigen::MatrixXd ReadMatrix(const cv::FileNode& node, const std::string& path,
                           const std::string& key, int rows, int cols) {
  if (node.empty()) throw std::runtime_error(path + ": calibration key '" + key + "' is missing");
  cv::FileNode data = node.isMap() ? node["data"] : node;
  if (!data.isSeq() || static_cast<int>(data.size()) != rows * cols)
    throw std::runtime_error(path + ": calibration key '" + key + "' must hold " +
                             std::to_string(rows * cols) + " numbers");
  Eigen::MatrixXd m(rows, cols);
  int i = 0;
  for (const auto& v : data) {
    if (!v.isReal() && !v.isInt())
      throw std::runtime_error(path + ": calibration key '" + key + "' has a non-number");
    m(i / cols, i % cols) = static_cast<double>(v);
    ++i;
  }
  return m;
}

Eigen::Isometry3d ReadPose(const cv::FileNode& node, const std::string& path,
                           const std::string& key) {
  Eigen::Matrix4d m = ReadMatrix(node, path, key, 4, 4);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = m.topLeftCorner<3, 3>();
  pose.translation() = m.topRightCorner<3, 1>();
  const double ortho =
      (pose.linear().transpose() * pose.linear() - Eigen::Matrix3d::Identity()).norm();
  if (ortho > 1e-6)
    throw std::runtime_error(path + ": calibration key '" + key +
                             "' is not a rigid transform (rotation not orthonormal)");
  return pose;
}

void WriteMatrix(std::ostream& os, const std::string& key, const Eigen::MatrixXd& m) {
  os << key << ":\n  rows: " << m.rows() << "\n  cols: " << m.cols() << "\n  data: [";
  for (int i = 0; i < m.size(); ++i) {
    os << (i ? ", " : "") << m(i / m.cols(), i % m.cols());
  }
  os << "]\n";
}

}  // namespace

void Calibration::Validate() const {
  Require(camera.width_px > 0 && camera.height_px > 0, "image size must be positive");
  Require(camera.fx_px > 0 && camera.fy_px > 0, "focal length must be > 0");
  Require(std::isfinite(camera.cx_px) && std::isfinite(camera.cy_px),
          "principal point must be finite");
  Require(!lasers.empty(), "at least one laser plane is needed");
  for (const auto& l : lasers) {
    Require(std::abs(l.normal_camera.norm() - 1.0) < 1e-6, "laser plane normal must be unit");
    Require(std::isfinite(l.offset_m), "laser plane offset must be finite");
  }
}

Calibration DefaultCalibration(int width_px, int height_px, double focal_px, int stripes,
                               double stripe_spacing_m, double laser_ahead_m,
                               double camera_height_m, double camera_down_rad) {
  Calibration c;
  c.camera.width_px = width_px;
  c.camera.height_px = height_px;
  c.camera.fx_px = focal_px;
  c.camera.fy_px = focal_px;
  c.camera.cx_px = 0.5 * width_px - 0.5;
  c.camera.cy_px = 0.5 * height_px - 0.5;

  // Camera h up (0.27 m), looking a (45 degrees) down and forward, rolled so image columns
  // run forward: z_c = (cos a, 0, -sin a), y_c = (0,-1,0), x_c = y_c x z_c = (sin a, 0, cos a)
  // in the robot frame (at 45 degrees x_c = (1,0,1)/sqrt2, z_c = (1,0,-1)/sqrt2).
  const double sin_a = std::sin(camera_down_rad), cos_a = std::cos(camera_down_rad);
  Eigen::Matrix3d robot_R_camera;
  robot_R_camera.col(0) = Eigen::Vector3d(sin_a, 0, cos_a);
  robot_R_camera.col(1) = Eigen::Vector3d(0, -1, 0);
  robot_R_camera.col(2) = Eigen::Vector3d(cos_a, 0, -sin_a);
  c.robot_from_camera = Eigen::Isometry3d::Identity();
  c.robot_from_camera.linear() = robot_R_camera;
  c.robot_from_camera.translation() = Eigen::Vector3d(0, 0, camera_height_m);
  c.robot_from_ptu_base = Eigen::Isometry3d::Identity();
  c.robot_from_ptu_base.translation() = c.robot_from_camera.translation();

  // Vertical laser planes x = ahead (+ k * spacing), lit from 0.5 m above the ground.
  const Eigen::Isometry3d camera_from_robot = c.robot_from_camera.inverse();
  c.lasers.clear();
  for (int k = 0; k < stripes; ++k) {
    const double x_m = laser_ahead_m + k * stripe_spacing_m;
    const Eigen::Vector3d n_robot(1, 0, 0);
    LaserPlane plane;
    plane.normal_camera = camera_from_robot.linear() * n_robot;
    plane.offset_m = x_m - n_robot.dot(c.robot_from_camera.translation());
    plane.source_camera = camera_from_robot * Eigen::Vector3d(x_m, 0, kDefaultLaserHeightM);
    plane.central_ray_camera = camera_from_robot.linear() * Eigen::Vector3d(0, 0, -1);
    c.lasers.push_back(plane);
  }
  return c;
}

Calibration LoadCalibration(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ))
      throw std::runtime_error(path + ": cannot open calibration file");
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": not a readable calibration YAML (" + e.msg + ")");
  }
  Calibration c;
  const cv::FileNode root = fs.root();
  const auto need_int = [&](const char* key) {
    cv::FileNode n = root[key];
    if (n.empty() || !n.isInt())
      throw std::runtime_error(path + ": calibration key '" + std::string(key) +
                               "' is missing or not an integer");
    return static_cast<int>(n);
  };
  c.camera.width_px = need_int("image_width");
  c.camera.height_px = need_int("image_height");
  const Eigen::MatrixXd k = ReadMatrix(root["camera_matrix"], path, "camera_matrix", 3, 3);
  c.camera.fx_px = k(0, 0);
  c.camera.fy_px = k(1, 1);
  c.camera.cx_px = k(0, 2);
  c.camera.cy_px = k(1, 2);
  if (!root["distortion_coefficients"].empty()) {
    const cv::FileNode d = root["distortion_coefficients"];
    const int n = d.isMap() ? static_cast<int>(d["data"].size()) : static_cast<int>(d.size());
    const Eigen::MatrixXd dm = ReadMatrix(d, path, "distortion_coefficients", 1, n);
    c.camera.distortion.assign(dm.data(), dm.data() + dm.size());
  }
  c.robot_from_camera = ReadPose(root["robot_from_camera"], path, "robot_from_camera");
  c.robot_from_ptu_base = root["robot_from_ptu_base"].empty()
                              ? c.robot_from_camera
                              : ReadPose(root["robot_from_ptu_base"], path, "robot_from_ptu_base");
  if (root["robot_from_ptu_base"].empty()) c.robot_from_ptu_base.linear().setIdentity();
  const cv::FileNode lasers = root["lasers"];
  if (lasers.empty() || !lasers.isSeq() || lasers.size() == 0)
    throw std::runtime_error(path + ": calibration key 'lasers' must be a non-empty list");
  c.lasers.clear();
  int i = 0;
  for (const auto& node : lasers) {
    const std::string key = "lasers[" + std::to_string(i++) + "]";
    LaserPlane l;
    l.normal_camera = ReadMatrix(node["normal_camera"], path, key + ".normal_camera", 3, 1);
    l.normal_camera.normalize();
    const cv::FileNode off = node["offset_m"];
    if (off.empty() || !(off.isReal() || off.isInt()))
      throw std::runtime_error(path + ": calibration key '" + key + ".offset_m' is missing");
    l.offset_m = static_cast<double>(off);
    if (!node["source_camera"].empty())
      l.source_camera = ReadMatrix(node["source_camera"], path, key + ".source_camera", 3, 1);
    if (!node["central_ray_camera"].empty())
      l.central_ray_camera =
          ReadMatrix(node["central_ray_camera"], path, key + ".central_ray_camera", 3, 1)
              .normalized();
    c.lasers.push_back(l);
  }
  try {
    c.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return c;
}

void SaveCalibration(const std::string& path, const Calibration& c) {
  // Plain YAML in the layout of a ROS camera_info file (image_width, camera_matrix with
  // rows/cols/data, ...) plus roughscan's extra keys; OpenCV FileStorage reads it too.
  std::ostringstream os;
  os << std::setprecision(17);
  os << "%YAML:1.0\n---\n";
  os << "image_width: " << c.camera.width_px << "\n";
  os << "image_height: " << c.camera.height_px << "\n";
  os << "camera_name: roughscan\n";
  Eigen::Matrix3d k;
  k << c.camera.fx_px, 0, c.camera.cx_px, 0, c.camera.fy_px, c.camera.cy_px, 0, 0, 1;
  WriteMatrix(os, "camera_matrix", k);
  os << "distortion_model: plumb_bob\n";
  Eigen::MatrixXd d(1, static_cast<int>(c.camera.distortion.size()));
  for (std::size_t i = 0; i < c.camera.distortion.size(); ++i)
    d(0, static_cast<int>(i)) = c.camera.distortion[i];
  WriteMatrix(os, "distortion_coefficients", d);
  WriteMatrix(os, "rectification_matrix", Eigen::Matrix3d::Identity());
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(3, 4);
  p.leftCols<3>() = k;
  WriteMatrix(os, "projection_matrix", p);
  WriteMatrix(os, "robot_from_camera", c.robot_from_camera.matrix());
  WriteMatrix(os, "robot_from_ptu_base", c.robot_from_ptu_base.matrix());
  os << "lasers:\n";
  for (const auto& l : c.lasers) {
    os << "  - { normal_camera: [" << l.normal_camera.x() << ", " << l.normal_camera.y() << ", "
       << l.normal_camera.z() << "], offset_m: " << l.offset_m << ", source_camera: ["
       << l.source_camera.x() << ", " << l.source_camera.y() << ", " << l.source_camera.z()
       << "], central_ray_camera: [" << l.central_ray_camera.x() << ", " << l.central_ray_camera.y()
       << ", " << l.central_ray_camera.z() << "] }\n";
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write calibration file");
    out << os.str();
    if (!out.flush()) throw std::runtime_error(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error(path + ": cannot move calibration file into place");
}

Eigen::Isometry3d RobotFromCameraAt(const Calibration& c, double pan_rad, double tilt_rad) {
  const Eigen::Isometry3d ptu_from_camera = c.robot_from_ptu_base.inverse() * c.robot_from_camera;
  Eigen::Isometry3d rot = Eigen::Isometry3d::Identity();
  rot.linear() = (Eigen::AngleAxisd(pan_rad, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(-tilt_rad, Eigen::Vector3d::UnitY()))
                     .toRotationMatrix();
  return c.robot_from_ptu_base * rot * ptu_from_camera;
}

}  // namespace roughscan::core
