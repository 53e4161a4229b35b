// Scenario checks for master_explorer (issue 5) on the simulated worlds, with sim time:
//   - every master in ~robots reaches state DONE (no region left) and stops,
//   - the grids (each robot's own, or their union with ~union: true) cover >= ~coverage_min of
//     the world's free area that a robot can reach (clearance >= ~clearance from walls),
//   - two masters never hold targets closer than ~min_separation at the same time,
//   - with ~kill set, that master's node is shut down after ~kill_after s (sim time) and the
//     survivors must still finish.
// The ground truth comes from the world file through the sim library (coop_sim).
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <queue>
#include <string>
#include <vector>

#include "coop_mapping/RobotStatus.h"
#include "coop_mapping/sim/world.h"

using coop_mapping::RobotStatus;

namespace {

struct RobotView {
  nav_msgs::OccupancyGrid grid;
  bool have_grid = false;
  uint8_t state = RobotStatus::STATE_IDLE;
  bool navigating = false;
  double tx = 0, ty = 0;
  bool have_target = false;
  bool alive = true;
  ros::Time done_since;
  double max_speed_after_done = 0.0;
};

class TeamTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ros::NodeHandle pnh("~");
    pnh.param("robots", robots_, std::vector<std::string>{"master1"});
    world_name_ = pnh.param<std::string>("world", "corridor_30x10");
    coverage_min_ = pnh.param("coverage_min", 0.95);
    clearance_ = pnh.param("clearance", 0.3);
    timeout_ = pnh.param("timeout", 1500.0);
    min_separation_ = pnh.param("min_separation", 0.0);
    union_ = pnh.param("union", false);
    kill_ = pnh.param<std::string>("kill", "");
    kill_after_ = pnh.param("kill_after", 60.0);
    grace_ = pnh.param("grace", 5.0);
    for (const auto& r : robots_) {
      views_[r] = RobotView{};
      subs_.push_back(nh_.subscribe<nav_msgs::OccupancyGrid>(
          "/" + r + "/grid", 1, [this, r](const nav_msgs::OccupancyGrid::ConstPtr& m) {
            views_[r].grid = *m;
            views_[r].have_grid = true;
          }));
      subs_.push_back(nh_.subscribe<RobotStatus>(
          "/" + r + "/status", 20, [this, r](const RobotStatus::ConstPtr& m) { onStatus(r, *m); }));
      subs_.push_back(nh_.subscribe<nav_msgs::Path>("/" + r + "/plan", 5,
                                                    [this, r](const nav_msgs::Path::ConstPtr& m) {
                                                      if (m->poses.empty()) return;
                                                      auto& v = views_[r];
                                                      v.tx = m->poses.back().pose.position.x;
                                                      v.ty = m->poses.back().pose.position.y;
                                                      v.have_target = true;
                                                      checkSeparation(r);
                                                    }));
    }
  }

  void onStatus(const std::string& r, const RobotStatus& s) {
    auto& v = views_[r];
    v.state = s.state;
    v.navigating = s.state == RobotStatus::STATE_NAVIGATING;
    if (!v.navigating) v.have_target = false;
    if (s.state == RobotStatus::STATE_DONE && v.done_since.isZero())
      v.done_since = ros::Time::now();
    if (s.state != RobotStatus::STATE_DONE) v.done_since = ros::Time();
  }

  // A conflict counts when two masters hold targets closer than ~min_separation for longer
  // than ~grace (sim s): the acknowledgement needs the responder's round trip to arrive, and
  // the robot with the larger name yields when it does.
  void checkPersistentConflicts() {
    const ros::Time now = ros::Time::now();
    for (auto a = views_.begin(); a != views_.end(); ++a)
      for (auto b = std::next(a); b != views_.end(); ++b) {
        const auto& va = a->second;
        const auto& vb = b->second;
        const std::string key = a->first + "|" + b->first;
        const bool both = va.alive && vb.alive && va.navigating && vb.navigating &&
                          va.have_target && vb.have_target;
        const double d = both ? std::hypot(va.tx - vb.tx, va.ty - vb.ty) : 1e9;
        if (both && d <= min_separation_) {
          if (!conflict_since_.count(key)) conflict_since_[key] = now;
          if ((now - conflict_since_[key]).toSec() > grace_)
            min_held_separation_ = std::min(min_held_separation_, d);
        } else {
          conflict_since_.erase(key);
        }
      }
  }

  void checkSeparation(const std::string& r) {
    const auto& a = views_[r];
    for (auto& kv : views_) {
      if (kv.first == r || !kv.second.alive || !kv.second.have_target || !kv.second.navigating)
        continue;
      const double d = std::hypot(a.tx - kv.second.tx, a.ty - kv.second.ty);
      min_seen_separation_ = std::min(min_seen_separation_, d);
    }
  }

  bool killNode(const std::string& node) {
    XmlRpc::XmlRpcValue args, result, payload;
    args[0] = ros::this_node::getName();
    args[1] = node;
    if (!ros::master::execute("lookupNode", args, result, payload, true)) return false;
    std::string uri = payload;
    const auto p = uri.find("://");
    const auto c = uri.find(':', p + 3);
    const auto s = uri.find('/', c);
    const std::string host = uri.substr(p + 3, c - p - 3);
    const int port = std::stoi(uri.substr(c + 1, s - c - 1));
    XmlRpc::XmlRpcClient client(host.c_str(), port, "/");
    XmlRpc::XmlRpcValue a2, r2;
    a2[0] = ros::this_node::getName();
    a2[1] = std::string("exploration_team_test: simulated master failure");
    return client.execute("shutdown", a2, r2);
  }

  // Diagnostics: the grid as PGM under $ROS_HOME (white open, black occupied, grey unknown).
  void dumpGrid(const std::string& name, const nav_msgs::OccupancyGrid& g) {
    const char* home = std::getenv("ROS_HOME");
    const std::string path =
        std::string(home ? home : "/tmp") + "/exploration_" + name + "_grid.pgm";
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return;
    std::fprintf(f, "P5\n%u %u\n255\n", g.info.width, g.info.height);
    for (int y = static_cast<int>(g.info.height) - 1; y >= 0; --y)
      for (unsigned x = 0; x < g.info.width; ++x) {
        const int v = g.data[y * g.info.width + x];
        const unsigned char c = v < 0 ? 128 : (v < 50 ? 255 : 0);
        std::fputc(c, f);
      }
    std::fclose(f);
    ROS_INFO("exploration_team_test: grid of %s written to %s", name.c_str(), path.c_str());
  }

  // Fraction of the reachable free world area that `grids` mark Open (any of them).
  double coverage(const std::vector<const nav_msgs::OccupancyGrid*>& grids) {
    std::string err;
    auto world = coop_mapping::sim::World::load(world_name_, &err);
    if (!world) {
      ADD_FAILURE() << err;
      return 0.0;
    }
    const auto anchor = world->startPose("master1");
    const auto start = world->startPose(robots_.front());
    if (!anchor || !start) {
      ADD_FAILURE() << "no start poses in " << world_name_;
      return 0.0;
    }
    // lattice of 0.2 m over the world, flood-filled from the first robot's start
    const double step = 0.2;
    const auto size = world->size();
    const auto o = world->origin();
    const int nx = static_cast<int>(size.x() / step), ny = static_cast<int>(size.y() / step);
    std::vector<uint8_t> ok(nx * ny, 0), reach(nx * ny, 0);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        ok[j * nx + i] =
            world->clearance(o.x() + (i + 0.5) * step, o.y() + (j + 0.5) * step) >= clearance_;
    const int si = static_cast<int>((start->x - o.x()) / step),
              sj = static_cast<int>((start->y - o.y()) / step);
    std::queue<std::pair<int, int>> q;
    if (si >= 0 && sj >= 0 && si < nx && sj < ny && ok[sj * nx + si]) {
      q.push({si, sj});
      reach[sj * nx + si] = 1;
    }
    while (!q.empty()) {
      auto [i, j] = q.front();
      q.pop();
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int a = i + di[k], b = j + dj[k];
        if (a < 0 || b < 0 || a >= nx || b >= ny || !ok[b * nx + a] || reach[b * nx + a]) continue;
        reach[b * nx + a] = 1;
        q.push({a, b});
      }
    }
    size_t total = 0, seen = 0;
    const double c = std::cos(anchor->theta), s = std::sin(anchor->theta);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!reach[j * nx + i]) continue;
        ++total;
        const double wx = o.x() + (i + 0.5) * step - anchor->x,
                     wy = o.y() + (j + 0.5) * step - anchor->y;
        const double mx = c * wx + s * wy, my = -s * wx + c * wy;  // world -> map
        bool open = false;
        for (const auto* g : grids) {
          const int gx =
              static_cast<int>(std::floor((mx - g->info.origin.position.x) / g->info.resolution));
          const int gy =
              static_cast<int>(std::floor((my - g->info.origin.position.y) / g->info.resolution));
          if (gx < 0 || gy < 0 || gx >= static_cast<int>(g->info.width) ||
              gy >= static_cast<int>(g->info.height))
            continue;
          const int v = g->data[gy * g->info.width + gx];
          open = open || (v >= 0 && v < 50);
        }
        seen += open;
      }
    return total ? static_cast<double>(seen) / total : 0.0;
  }

  ros::NodeHandle nh_;
  std::vector<std::string> robots_;
  std::string world_name_, kill_;
  double coverage_min_ = 0.95, clearance_ = 0.3, timeout_ = 1500.0, min_separation_ = 0.0,
         kill_after_ = 60.0;
  bool union_ = false;
  std::map<std::string, RobotView> views_;
  std::vector<ros::Subscriber> subs_;
  double min_seen_separation_ = 1e9;
  double min_held_separation_ = 1e9;
  double grace_ = 5.0;
  std::map<std::string, ros::Time> conflict_since_;
};

TEST_F(TeamTest, MastersExploreTheWorldAndStop) {
  ros::Time::waitForValid();
  const ros::Time t0 = ros::Time::now();
  bool killed = kill_.empty();
  bool all_done = false;
  ros::WallTime last_log = ros::WallTime::now();
  while (ros::ok() && (ros::Time::now() - t0).toSec() < timeout_) {
    ros::spinOnce();
    ros::WallDuration(0.02).sleep();
    if (!killed && (ros::Time::now() - t0).toSec() >= kill_after_) {
      ASSERT_TRUE(killNode("/" + kill_ + "/master_explorer")) << "could not shut down " << kill_;
      views_[kill_].alive = false;
      views_[kill_].have_target = false;
      killed = true;
      ROS_INFO("exploration_team_test: killed %s at t = %.1f s", kill_.c_str(),
               (ros::Time::now() - t0).toSec());
    }
    checkPersistentConflicts();
    all_done = killed;
    for (const auto& kv : views_)
      if (kv.second.alive)
        all_done = all_done && !kv.second.done_since.isZero() &&
                   (ros::Time::now() - kv.second.done_since).toSec() > 3.0;
    if (all_done) break;
    if ((ros::WallTime::now() - last_log).toSec() > 10.0) {
      last_log = ros::WallTime::now();
      std::string st;
      for (const auto& kv : views_) st += kv.first + "=" + std::to_string(kv.second.state) + " ";
      ROS_INFO("exploration_team_test: t = %.0f s, states %s", (ros::Time::now() - t0).toSec(),
               st.c_str());
    }
  }
  // let the latched grids of the final state arrive
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(1.5);
  while (ros::WallTime::now() < until) {
    ros::spinOnce();
    ros::WallDuration(0.02).sleep();
  }
  EXPECT_TRUE(all_done) << "not every live master reached DONE within " << timeout_
                        << " s sim time";
  std::vector<const nav_msgs::OccupancyGrid*> all;
  for (const auto& kv : views_) {
    if (!kv.second.alive) continue;
    ASSERT_TRUE(kv.second.have_grid) << kv.first;
    all.push_back(&kv.second.grid);
    if (!union_) {
      const double cov = coverage({&kv.second.grid});
      ROS_INFO("exploration_team_test: %s covers %.3f of the free area", kv.first.c_str(), cov);
      EXPECT_GE(cov, coverage_min_) << kv.first;
      if (cov < coverage_min_) dumpGrid(kv.first, kv.second.grid);
    }
  }
  if (union_) {
    const double cov = coverage(all);
    ROS_INFO("exploration_team_test: the team covers %.3f of the free area", cov);
    EXPECT_GE(cov, coverage_min_);
  }
  if (min_separation_ > 0.0) {
    ROS_INFO(
        "exploration_team_test: closest simultaneous targets %.2f m (at a new plan), closest held "
        "> %.1f s: %.2f m",
        min_seen_separation_, grace_, min_held_separation_);
    EXPECT_GT(min_held_separation_, min_separation_) << "two masters held neighbouring targets";
  }
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "exploration_team_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
