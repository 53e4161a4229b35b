// The one naming rule (common/robot_names.h): robot name from a namespace, frame prefix.
#include <gtest/gtest.h>

#include "coop_mapping/common/robot_names.h"

using coop_mapping::prefixedFrame;
using coop_mapping::robotNameFromNamespace;

TEST(RobotNames, LastComponentOfTheNamespace) {
  EXPECT_EQ(robotNameFromNamespace("/master1"), "master1");
  EXPECT_EQ(robotNameFromNamespace("master1"), "master1");
  EXPECT_EQ(robotNameFromNamespace("master1/"), "master1");
  EXPECT_EQ(robotNameFromNamespace("/team1/master1"), "master1");
  EXPECT_EQ(robotNameFromNamespace("/team1/master1/"), "master1");
  EXPECT_EQ(robotNameFromNamespace("/replay/slave1"), "slave1");
  EXPECT_EQ(robotNameFromNamespace("//slave2//"), "slave2");
}

TEST(RobotNames, GlobalNamespaceHasNoRobot) {
  EXPECT_EQ(robotNameFromNamespace("/"), "");
  EXPECT_EQ(robotNameFromNamespace(""), "");
  EXPECT_EQ(robotNameFromNamespace("///"), "");
}

TEST(RobotNames, FramePrefix) {
  EXPECT_EQ(prefixedFrame("master1", "base_link"), "master1/base_link");
  EXPECT_EQ(prefixedFrame(robotNameFromNamespace("/team1/master1"), "laser"), "master1/laser");
  EXPECT_EQ(prefixedFrame("", "map"), "map");
}
