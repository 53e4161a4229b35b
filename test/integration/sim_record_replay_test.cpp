// rostest (issue 3): record then replay reproduces the same scan ranges.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <map>

extern char** environ;

#include "coop_test/ros_wait.h"

namespace {
using coop_test::waitFor;

pid_t spawnLaunch(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  return pid;
}

bool stopAndWait(pid_t pid, double wall_seconds) {
  kill(pid, SIGINT);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::WallTime::now() < end) {
    int status;
    if (waitpid(pid, &status, WNOHANG) == pid) return true;
    ros::WallDuration(0.05).sleep();
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return false;
}

bool exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}
}  // namespace

TEST(SimRecordReplay, ReplayReproducesScans) {
  ros::NodeHandle nh;
  std::map<uint64_t, std::vector<float>> live, replayed;
  auto a = nh.subscribe<sensor_msgs::LaserScan>("master1/scan", 100000,
                                                [&](const sensor_msgs::LaserScan::ConstPtr& m) {
                                                  live[m->header.stamp.toNSec()] = m->ranges;
                                                });
  ASSERT_TRUE(waitFor([&] { return live.size() >= 2; }, 60.0));
  char tmpl[] = "/tmp/coop_sim_bagXXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string bag = std::string(tmpl) + "/session.bag";

  // Record with record.launch for 3 s of simulated time after the bag opened.
  const pid_t rec =
      spawnLaunch({"roslaunch", "coop_mapping", "record.launch", "bag:=" + bag, "images:=false"});
  ASSERT_GT(rec, 0);
  ASSERT_TRUE(waitFor([&] { return exists(bag + ".active"); }, 60.0));
  const ros::Time t0 = ros::Time::now();
  ASSERT_TRUE(waitFor([&] { return (ros::Time::now() - t0).toSec() > 3.0; }, 60.0));
  ASSERT_TRUE(stopAndWait(rec, 30.0));
  ASSERT_TRUE(exists(bag)) << bag;

  // The bag holds the scans exactly as they were published.
  std::map<uint64_t, std::vector<float>> recorded;
  {
    rosbag::Bag b(bag, rosbag::bagmode::Read);
    rosbag::View view(b, rosbag::TopicQuery(std::vector<std::string>{"/master1/scan"}));
    for (const auto& m : view) {
      const auto s = m.instantiate<sensor_msgs::LaserScan>();
      if (s) recorded[s->header.stamp.toNSec()] = s->ranges;
    }
    rosbag::View tf(b, rosbag::TopicQuery(std::vector<std::string>{"/tf"}));
    EXPECT_GT(tf.size(), 0u);
    rosbag::View gt(b, rosbag::TopicQuery(std::vector<std::string>{"/master1/ground_truth/pose"}));
    EXPECT_GT(gt.size(), 0u);
  }
  ASSERT_GE(recorded.size(), 20u);  // 10 Hz for >= 3 s
  for (const auto& kv : recorded) {
    ros::spinOnce();
    ASSERT_EQ(live.count(kv.first), 1u);
    EXPECT_EQ(live[kv.first], kv.second);
  }

  // Replay with replay.launch under a prefix; the launch ends when the bag is played.
  auto r = nh.subscribe<sensor_msgs::LaserScan>("/replay/master1/scan", 100000,
                                                [&](const sensor_msgs::LaserScan::ConstPtr& m) {
                                                  replayed[m->header.stamp.toNSec()] = m->ranges;
                                                });
  const pid_t play = spawnLaunch({"roslaunch", "coop_mapping", "replay.launch", "bag:=" + bag,
                                  "prefix:=/replay", "rate:=4.0", "delay:=1.0"});
  ASSERT_GT(play, 0);
  EXPECT_TRUE(waitFor([&] { return replayed.size() >= recorded.size(); }, 90.0));
  stopAndWait(play, 20.0);
  ASSERT_EQ(replayed.size(), recorded.size());
  for (const auto& kv : recorded) {
    ASSERT_EQ(replayed.count(kv.first), 1u);
    EXPECT_EQ(replayed[kv.first], kv.second);
  }
  std::remove(bag.c_str());
  rmdir(tmpl);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_record_replay");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
