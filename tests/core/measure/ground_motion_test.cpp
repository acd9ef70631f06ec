// Flat-ground geometry: projection round trips, and the homography moves ground points the
// way the translation says.
#include "core/measure/ground_motion.hpp"

#include <gtest/gtest.h>

namespace roughscan::core {
namespace {

TEST(GroundMotionTest, BackProjectAndProjectRoundTrip) {
  const GroundMotion g(DefaultCalibration());
  for (double u : {10.0, 159.5, 300.0})
    for (double v : {5.0, 119.5, 230.0}) {
      Eigen::Vector3d p;
      ASSERT_TRUE(g.BackProject(u, v, p));
      EXPECT_NEAR(p.z(), 0.0, 1e-12);
      Eigen::Vector2d px;
      ASSERT_TRUE(g.Project(p, px));
      EXPECT_NEAR(px.x(), u, 1e-9);
      EXPECT_NEAR(px.y(), v, 1e-9);
    }
  // The principal point sees the ground 0.27 m ahead (45 degrees down from 0.27 m).
  Eigen::Vector3d p;
  ASSERT_TRUE(g.BackProject(159.5, 119.5, p));
  EXPECT_NEAR(p.x(), 0.27, 1e-12);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
}

TEST(GroundMotionTest, HomographyAndShiftsAgreeWithTheTranslation) {
  const GroundMotion g(DefaultCalibration());
  const Eigen::Vector3d t(-0.02, 0.004, 0.0);  // forward 20 mm, drifting right 4 mm
  const Eigen::Matrix3d h = g.PrevFromCur(t);
  for (double u : {40.0, 160.0, 280.0})
    for (double v : {20.0, 200.0}) {
      // The ground point seen at (u, v) now was at ground - t before.
      Eigen::Vector3d now;
      ASSERT_TRUE(g.BackProject(u, v, now));
      Eigen::Vector2d before;
      ASSERT_TRUE(g.Project(now - t, before));
      const Eigen::Vector3d q = h * Eigen::Vector3d(u, v, 1.0);
      EXPECT_NEAR(q.x() / q.z(), before.x(), 1e-9);
      EXPECT_NEAR(q.y() / q.z(), before.y(), 1e-9);
      // ImageShift from the previous pixel lands on the current one.
      const Eigen::Vector2d s = g.ImageShift(before, t);
      EXPECT_NEAR(before.x() + s.x(), u, 1e-9);
      EXPECT_NEAR(before.y() + s.y(), v, 1e-9);
      // GroundShift inverts it.
      Eigen::Vector3d t_back;
      ASSERT_TRUE(g.GroundShift(Eigen::Vector2d(u, v), before - Eigen::Vector2d(u, v), t_back));
      EXPECT_NEAR((t_back - t).norm(), 0.0, 1e-12);
    }
  // Forward travel moves the ground towards lower columns (image columns run forward).
  EXPECT_LT(g.PixelsPerMetreForward(Eigen::Vector2d(159.5, 119.5)).x(), -800);
}

}  // namespace
}  // namespace roughscan::core
