// ROS message <-> exploration library conversions (bad input rejected with a reason).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coop_mapping/ros/exploration_conversions.h"

using namespace coop_mapping;
using namespace coop_mapping::exploration_ros;
namespace ex = coop_mapping::exploration;

TEST(ExplorationConversions, LaserScanLimitsTheUsedRangeAndRejectsBadScans) {
  sensor_msgs::LaserScan m;
  m.angle_min = -M_PI / 2;
  m.angle_increment = M_PI / 2;
  m.range_min = 0.1;
  m.range_max = 80.0;
  m.ranges = {3.0f, 12.0f, 80.0f};
  std::string err;
  auto s = fromLaserScan(m, 8.0, &err);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->range_max, 8.0);
  EXPECT_FLOAT_EQ(s->ranges[0], 3.0f);
  EXPECT_TRUE(std::isinf(s->ranges[1]));  // beyond the used range: free up to 8 m, no hit
  EXPECT_TRUE(std::isinf(s->ranges[2]));  // no return
  m.angle_increment = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(fromLaserScan(m, 8.0, &err));
  EXPECT_NE(err.find("angle"), std::string::npos);
  m.angle_increment = 0.1f;
  m.ranges.clear();
  EXPECT_FALSE(fromLaserScan(m, 8.0, &err));
}

TEST(ExplorationConversions, GridRoundTripKeepsClasses) {
  ex::GridParams p;
  p.width = 4;
  p.height = 3;
  p.resolution = 0.2;
  p.origin_x = -1.0;
  p.origin_y = 2.0;
  ex::OccupancyGrid g(p);
  g.setLogOdds(0, 0, -1.0f);
  g.setLogOdds(3, 2, 2.0f);
  nav_msgs::OccupancyGrid m;
  toGridMsg(g, &m);
  EXPECT_EQ(m.info.width, 4u);
  EXPECT_EQ(m.data[1], -1);
  std::string err;
  auto back = fromGridMsg(m, &err);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->classify(0, 0), ex::CellClass::OPEN);
  EXPECT_EQ(back->classify(3, 2), ex::CellClass::OCCUPIED);
  EXPECT_EQ(back->classify(1, 1), ex::CellClass::UNKNOWN);
  EXPECT_DOUBLE_EQ(back->params().origin_y, 2.0);
  m.data.pop_back();
  EXPECT_FALSE(fromGridMsg(m, &err));
}

TEST(ExplorationConversions, EdgeMapRoundTripAndNonFiniteRejected) {
  ex::EdgeMapData d;
  d.scan_pose = ex::Pose2D{1.0, 2.0, 0.5};
  d.obstacles = {{3.0, 2.0}, {1.0, 5.0}};
  d.free_ends = {{-7.0, 2.0}};
  const EdgeMap m = toEdgeMapMsg(d);
  std::string err;
  auto back = fromEdgeMapMsg(m, &err);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->obstacles.size(), 2u);
  EXPECT_EQ(back->free_ends.size(), 1u);
  EXPECT_DOUBLE_EQ(back->scan_pose.theta, 0.5);
  EdgeMap bad = m;
  bad.obstacles[1].x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(fromEdgeMapMsg(bad, &err));
  EXPECT_NE(err.find("non-finite"), std::string::npos);
}

TEST(ExplorationConversions, StrategyEventsTravelInTheirOwnMessage) {
  ex::StrategyEvent e{ex::StrategyEventType::SUBAREA_RESERVED, "master2", {4.0, 5.0}, 2, 12.5};
  const StrategyEvent m = toEventMsg(e);
  EXPECT_EQ(m.type, StrategyEvent::SUBAREA_RESERVED);
  auto back = fromEventMsg(m);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->type, ex::StrategyEventType::SUBAREA_RESERVED);
  EXPECT_EQ(back->subarea, 2);
  EXPECT_EQ(back->robot, "master2");
  EXPECT_DOUBLE_EQ(back->position.y, 5.0);
  EXPECT_NEAR(back->time, 12.5, 1e-6);
  ex::StrategyEvent none{ex::StrategyEventType::FEATURE_EXTRACTED, "master1", {1.0, 1.0}, -1, 3.0};
  EXPECT_EQ(fromEventMsg(toEventMsg(none))->subarea, -1);
  // bad input: an unknown type, a NaN position, a sub-area < -1
  std::string err;
  StrategyEvent bad = m;
  bad.type = 9;
  EXPECT_FALSE(fromEventMsg(bad, &err));
  EXPECT_EQ(err, "unknown strategy event type 9");
  bad = m;
  bad.position.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(fromEventMsg(bad, &err));
  EXPECT_EQ(err, "strategy event with a non-finite position");
  bad = m;
  bad.subarea = -2;
  EXPECT_FALSE(fromEventMsg(bad, &err));
}

TEST(ExplorationConversions, FeatureMapSkipsNonFiniteLandmarks) {
  FeatureMap fm;
  fm.landmarks.resize(2);
  fm.landmarks[0].position.x = 1.0;
  fm.landmarks[0].position.y = 2.0;
  fm.landmarks[1].position.x = std::numeric_limits<double>::infinity();
  const auto l = toLandmarks(fm);
  ASSERT_EQ(l.size(), 1u);
  EXPECT_DOUBLE_EQ(l[0].y, 2.0);
}

TEST(ExplorationConversions, AcknowledgementsAndScanTasksRoundTrip) {
  ex::Acknowledgement a;
  a.stamp = 42.5;
  a.target = ex::Point2D{3.0, -1.0};
  a.events = {ex::StrategyEvent{ex::StrategyEventType::SUBAREA_FINISHED, "master1", {1, 2}, 1, 40}};
  const Position p = toAcknowledgementMsg(a, "map");
  EXPECT_EQ(p.header.frame_id, "map");
  EXPECT_TRUE(p.tasks.empty());  // events are no tasks
  ASSERT_EQ(p.events.size(), 1u);
  EXPECT_FALSE(p.release);  // holds a target
  ex::Acknowledgement back = fromAcknowledgementMsg(p);
  EXPECT_NEAR(back.stamp, 42.5, 1e-6);
  EXPECT_DOUBLE_EQ(back.target.x, 3.0);
  EXPECT_FALSE(back.release);
  ASSERT_EQ(back.events.size(), 1u);
  EXPECT_EQ(back.events[0].type, ex::StrategyEventType::SUBAREA_FINISHED);
  a.release = true;
  a.events.clear();
  Position r = toAcknowledgementMsg(a, "map");
  EXPECT_TRUE(r.release);
  EXPECT_TRUE(fromAcknowledgementMsg(r).release);
  EXPECT_TRUE(fromAcknowledgementMsg(r).events.empty());
  // a malformed event is dropped with its reason, the rest of the acknowledgement stays
  r.events.push_back(toEventMsg(a.events.empty() ? ex::StrategyEvent{} : a.events[0]));
  r.events.back().type = 200;
  std::vector<std::string> dropped;
  const ex::Acknowledgement partial = fromAcknowledgementMsg(r, &dropped);
  EXPECT_TRUE(partial.release);
  EXPECT_TRUE(partial.events.empty());
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_EQ(dropped[0], "unknown strategy event type 200");

  ex::ScanTask t;
  t.id = 7;
  t.place = ex::Pose2D{1.5, 2.5, 0.3};
  t.group = 4;
  t.detection_time = 12.25;
  t.master = "master2";
  t.assigned_slave = "slave3";
  t.state = ex::ScanTask::FAILED;
  const ex::ScanTask u = fromTaskMsg(toTaskMsg(t));
  EXPECT_EQ(u.id, 7u);
  EXPECT_DOUBLE_EQ(u.place.theta, 0.3);
  EXPECT_EQ(u.group, 4u);
  EXPECT_NEAR(u.detection_time, 12.25, 1e-6);
  EXPECT_EQ(u.master, "master2");
  EXPECT_EQ(u.assigned_slave, "slave3");
  EXPECT_EQ(u.state, Task::STATE_FAILED);  // the same codes
}
