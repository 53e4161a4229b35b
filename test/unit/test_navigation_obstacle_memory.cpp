// ObstacleMemory (obstacle_memory.h): returns seen ahead are still there once the robot drove
// past them (in its new frame), they expire, far ones are not kept, bad input is ignored.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coop_mapping/navigation/obstacle_memory.h"

using coop_mapping::exploration::Point2D;
using coop_mapping::exploration::Pose2D;
using coop_mapping::navigation::ObstacleMemory;

TEST(ObstacleMemory, AReturnSeenAheadIsBesideTheRobotAfterItDroveOn) {
  ObstacleMemory m(3.0, 1.2);
  // a jamb 0.5 m ahead and 0.45 m to the left, seen from (0, 0) heading +x
  m.add(Pose2D{0.0, 0.0, 0.0}, {{0.5, 0.45}, {5.0, 0.0}}, 10.0);
  // 0.5 m further on and turned 90 deg left: world (0.5, 0.45) is 0.45 m straight ahead
  const auto now = m.around(Pose2D{0.5, 0.0, M_PI / 2}, 11.0);
  ASSERT_EQ(now.size(), 1u);  // the far return (5 m) was not kept
  EXPECT_NEAR(now[0].x, 0.45, 1e-9);
  EXPECT_NEAR(now[0].y, 0.0, 1e-9);
  // heading on without turning: the jamb is beside the body (robot frame y = 0.45)
  const auto beside = m.around(Pose2D{0.5, 0.0, 0.0}, 11.5);
  ASSERT_EQ(beside.size(), 1u);
  EXPECT_NEAR(beside[0].x, 0.0, 1e-9);
  EXPECT_NEAR(beside[0].y, 0.45, 1e-9);
}

TEST(ObstacleMemory, ReturnsExpireAndBadInputIsIgnored) {
  ObstacleMemory m(3.0, 1.2);
  m.add(Pose2D{0.0, 0.0, 0.0}, {{0.5, 0.0}}, 10.0);
  EXPECT_EQ(m.around(Pose2D{0.0, 0.0, 0.0}, 12.9).size(), 1u);
  EXPECT_TRUE(m.around(Pose2D{0.0, 0.0, 0.0}, 13.1).empty());
  EXPECT_EQ(m.scans(), 0u);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.add(Pose2D{nan, 0.0, 0.0}, {{0.5, 0.0}}, 14.0);
  m.add(Pose2D{0.0, 0.0, 0.0}, {{nan, 0.0}}, 14.0);  // the point is dropped, the scan kept
  EXPECT_TRUE(m.around(Pose2D{0.0, 0.0, 0.0}, 14.0).empty());
  EXPECT_TRUE(m.around(Pose2D{0.0, nan, 0.0}, 14.0).empty());
  // the clock going back (a bag loop) forgets what was kept
  m.add(Pose2D{0.0, 0.0, 0.0}, {{0.5, 0.0}}, 20.0);
  m.add(Pose2D{0.0, 0.0, 0.0}, {{0.6, 0.0}}, 5.0);
  const auto pts = m.around(Pose2D{0.0, 0.0, 0.0}, 5.0);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_NEAR(pts[0].x, 0.6, 1e-9);
}
