// rostest: robots as separate processes that the test kills (SIGKILL) and restarts.
//  - slave1 killed while master1 sends: the messages wait at the responder; the restarted
//    slave1 gets every one of them, once, in order.
//  - master2 (the other team) killed: declared down within down_timeout (1 s) and seen so by
//    master1 through the linked responders.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <mutex>

#include "coop_mapping/ros/coordinator_client.h"

namespace p = coop_mapping::protocol;

#include "coop_test/ros_wait.h"

namespace {
std::string selfDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return ".";
  std::string s(buf, static_cast<size_t>(n));
  return s.substr(0, s.rfind('/'));
}

/// A coordinator_echo robot process.
class RobotProcess {
 public:
  RobotProcess(std::string robot, std::string team)
      : robot_(std::move(robot)), team_(std::move(team)) {}
  ~RobotProcess() { kill(); }
  void start() {
    const std::string exe = selfDir() + "/coordinator_echo";
    pid_ = fork();
    if (pid_ == 0) {
      const std::string name = "__name:=" + robot_ + "_echo", ns = "__ns:=/" + robot_,
                        r = "_robot:=" + robot_, c = "_coordinator_ns:=/" + team_;
      execl(exe.c_str(), exe.c_str(), name.c_str(), ns.c_str(), r.c_str(), c.c_str(),
            "_wait_for_subscriber:=5.0", static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  void kill() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }

 private:
  std::string robot_, team_;
  pid_t pid_ = -1;
};

template <typename Pred>
bool waitFor(Pred pred, double seconds) {
  return coop_test::waitForAsync(pred, seconds);
}

struct Received {
  explicit Received(const std::string& topic) {
    sub = ros::NodeHandle().subscribe<coop_mapping::Position>(
        topic, 10000, [this](const coop_mapping::Position::ConstPtr& m) {
          std::lock_guard<std::mutex> l(mu);
          xs.push_back(static_cast<int>(m->pose.x));
        });
  }
  size_t size() const {
    std::lock_guard<std::mutex> l(mu);
    return xs.size();
  }
  std::vector<int> get() const {
    std::lock_guard<std::mutex> l(mu);
    return xs;
  }
  ros::Subscriber sub;
  mutable std::mutex mu;
  std::vector<int> xs;
};

coop_mapping::CoordinatorClient* master1 = nullptr;

void sendRange(const std::string& to, int from, int n) {
  for (int i = from; i < from + n; ++i) {
    coop_mapping::Position pos;
    pos.pose.x = i;
    std::string err;
    ASSERT_TRUE(master1->sendPosition(to, p::PositionId::ACTUAL, pos, &err)) << err;
  }
}
}  // namespace

TEST(CoordinatorFailover, RestartedDestinationGetsItsMessages) {
  Received rx("/slave1/received_positions");
  RobotProcess slave("slave1", "team1");
  slave.start();
  ASSERT_TRUE(waitFor([] { return master1->isUp("slave1"); }, 20.0)) << "slave1 never came up";
  sendRange("slave1", 0, 50);
  ASSERT_TRUE(waitFor([&] { return rx.size() >= 50; }, 15.0)) << rx.size();

  slave.kill();
  sendRange("slave1", 50, 50);  // queued at the responder while slave1 is gone
  const ros::WallTime killed = ros::WallTime::now();
  ASSERT_TRUE(waitFor([] { return !master1->isUp("slave1"); }, 5.0));
  EXPECT_LE((ros::WallTime::now() - killed).toSec(), 2.0);
  ros::WallDuration(1.0).sleep();
  EXPECT_EQ(rx.size(), 50u);

  slave.start();
  ASSERT_TRUE(waitFor([&] { return rx.size() >= 100; }, 20.0))
      << "restarted slave1 got " << rx.size() - 50 << " of 50";
  ros::WallDuration(0.5).sleep();
  const std::vector<int> xs = rx.get();
  ASSERT_EQ(xs.size(), 100u) << "duplicates after restart";
  for (int i = 0; i < 100; ++i) EXPECT_EQ(xs[i], i) << "order broken at " << i;
  EXPECT_TRUE(master1->isUp("slave1"));
}

TEST(CoordinatorFailover, KilledMasterIsDeclaredDown) {
  Received rx("/master2/received_positions");
  RobotProcess master2("master2", "team2");
  master2.start();
  ASSERT_TRUE(waitFor([] { return master1->isUp("master2"); }, 20.0))
      << "master2 never seen up by team1";
  sendRange("master2", 1000, 5);  // master-to-master through both responders
  ASSERT_TRUE(waitFor([&] { return rx.size() >= 5; }, 15.0)) << rx.size();
  EXPECT_EQ(rx.get().front(), 1000);

  master2.kill();
  const ros::WallTime killed = ros::WallTime::now();
  ASSERT_TRUE(waitFor([] { return !master1->isUp("master2"); }, 10.0));
  const double t = (ros::WallTime::now() - killed).toSec();
  // down_timeout 1.0 s after its last answer (<= one 0.2 s VERIFY period before the kill),
  // plus one VERIFY round between the responders and the status publication.
  EXPECT_GE(t, 0.6);
  EXPECT_LE(t, 1.0 + 0.2 + 0.5) << "declared down after " << t << " s";
  // team1's coordinator says so on /diagnostics: WARN naming master2.
  diagnostic_msgs::DiagnosticStatus last;
  ros::NodeHandle nh;
  auto sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 20, [&last](const diagnostic_msgs::DiagnosticArray::ConstPtr& a) {
        for (const auto& st : a->status)
          if (st.hardware_id == "team1" && st.name.find("coordinator") != std::string::npos)
            last = st;
      });
  ASSERT_TRUE(waitFor([&] { return last.message.find("master2") != std::string::npos; }, 10.0))
      << "last team1 diagnostics: '" << last.message << "'";
  EXPECT_EQ(last.level, diagnostic_msgs::DiagnosticStatus::WARN);
  EXPECT_NE(last.message.find("down: "), std::string::npos) << last.message;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "coordinator_failover_test");
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(2);
  spinner.start();
  master1 = new coop_mapping::CoordinatorClient(nh, "master1", "/team1");
  const int rc = RUN_ALL_TESTS();
  delete master1;
  spinner.stop();
  ros::shutdown();
  return rc;
}
