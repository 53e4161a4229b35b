// coop_sim's robots model (issue 17): the masters' MasterExplorationLoop and the slaves'
// SlaveTaskExecutor, time-stepped on the simulated kinematics with the ROS run's parameters,
// explore lab_20x20, deterministically; bad model names and config directories are one clear
// error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "coop_mapping/strategy_sim/robot_config.h"
#include "coop_mapping/strategy_sim/simulator.h"

namespace ss = coop_mapping::strategy_sim;

namespace {

ss::SimConfig labConfig(int slaves) {
  ss::SimConfig c;
  c.model = "robots";
  c.world = "lab_20x20";
  c.master_strategy = "frontier";
  c.masters = 2;
  c.slaves = slaves;
  c.starts = "world";
  c.max_time_s = 1500.0;
  return c;
}

ss::SimResult run(const ss::SimConfig& c) {
  ss::SimResult r;
  std::string err;
  EXPECT_TRUE(ss::simulate(c, &r, &err)) << err;
  return r;
}

}  // namespace

// Two masters explore the lab to the end (both DONE well before the cut-off), cover its
// reachable free space (measured 0.9999; the bound leaves room for a parameter change in
// master_explorer.yaml, not for a master that stops early) and each chose a first target
// after its 360 deg sweep (2 pi / 0.8 rad/s = 7.9 s).
TEST(StrategySimRobots, TwoMastersExploreTheLab) {
  const auto r = run(labConfig(0));
  EXPECT_EQ(r.model, "robots");
  EXPECT_GT(r.coverage, 0.97);
  EXPECT_GT(r.exploration_time_s, 30.0);
  EXPECT_LT(r.exploration_time_s, 1000.0);
  ASSERT_EQ(r.robots.size(), 2u);
  for (const auto& m : r.robots) {
    EXPECT_EQ(m.role, "master");
    EXPECT_TRUE(m.has_first_target) << m.name;
    EXPECT_GT(m.first_target_s, 7.0) << m.name;
    EXPECT_LT(m.first_target_s, 15.0) << m.name;
    EXPECT_GT(m.steps, 2) << m.name;
    EXPECT_GT(m.path_length_m, 5.0) << m.name;
    EXPECT_GT(m.task_time_s, 7.0) << m.name;  // at least the first sweep
    EXPECT_GE(m.path.size(), 2u);
  }
  EXPECT_FALSE(r.tasks.empty());  // a scan place at the sweeps task_spacing apart
}

// The same configuration twice: the same JSON to the last digit.
TEST(StrategySimRobots, Deterministic) {
  const auto c = labConfig(0);
  EXPECT_EQ(ss::toJson(run(c), c), ss::toJson(run(c), c));
}

// With a slave per master the task lists go out while the masters explore; every task is
// scanned by a slave before the run ends.
TEST(StrategySimRobots, SlavesScanEveryTask) {
  const auto r = run(labConfig(2));
  ASSERT_EQ(r.robots.size(), 4u);
  ASSERT_FALSE(r.tasks.empty());
  int done = 0;
  for (const auto& rr : r.robots)
    if (rr.role == "slave") done += rr.tasks_done;
  EXPECT_EQ(done, static_cast<int>(r.tasks.size()));
  for (const auto& t : r.tasks) EXPECT_GE(t.slave, 2) << "task " << t.id << " not scanned";
  EXPECT_GE(r.total_time_s, r.exploration_time_s);
  EXPECT_GT(r.coverage, 0.97);
}

// The JSON names the model and each master's first target (world and map frame).
TEST(StrategySimRobots, JsonHasFirstTargets) {
  const auto c = labConfig(0);
  const auto j = nlohmann::json::parse(ss::toJson(run(c), c));
  EXPECT_EQ(j["model"], "robots");
  for (const auto& r : j["robots"]) {
    ASSERT_TRUE(r.contains("first_target")) << r["name"];
    EXPECT_TRUE(r["first_target"].contains("map_x"));
    EXPECT_TRUE(r["first_target"].contains("x"));
  }
}

TEST(StrategySimRobots, BadModelAndConfigAreOneClearError) {
  auto c = labConfig(0);
  c.model = "robot";
  EXPECT_EQ(ss::validateConfig(c), "unknown --model 'robot' (steps | robots)");
  ss::SimResult r;
  std::string err;
  EXPECT_FALSE(ss::simulate(c, &r, &err));
  EXPECT_EQ(err, "unknown --model 'robot' (steps | robots)");
  c.model = "robots";
  c.robot_config_dir = "/nonexistent/config";
  err.clear();
  EXPECT_FALSE(ss::simulate(c, &r, &err));
  EXPECT_NE(err.find("/nonexistent/config/master_explorer.yaml"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos);
  // a misspelt value in a parameter file names the file and the key
  const std::string dir = "/tmp/coop_sim_robots_cfg_" + std::to_string(::getpid());
  ASSERT_EQ(std::system(
                ("mkdir -p " + dir + " && cp -r " + ss::defaultRobotConfigDir() + "/. " + dir + "/")
                    .c_str()),
            0);
  ASSERT_EQ(
      std::system(("sed -i 's/^max_linear: .*/max_linear: fast/' " + dir + "/master_explorer.yaml")
                      .c_str()),
      0);
  c.robot_config_dir = dir;
  EXPECT_FALSE(ss::simulate(c, &r, &err));
  EXPECT_NE(err.find("master_explorer.yaml: bad value of 'max_linear'"), std::string::npos) << err;
  std::system(("rm -rf " + dir).c_str());
}

TEST(StrategySimRobots, CliRejectsBadModel) {
  const std::string err = "/tmp/coop_sim_robots_cli_" + std::to_string(::getpid()) + ".err";
  const int rc =
      std::system((std::string(COOP_SIM_BIN) + " --model nope >/dev/null 2>" + err).c_str());
  EXPECT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 1);
  std::ifstream f(err);
  std::string line, rest;
  std::getline(f, line);
  std::getline(f, rest);
  EXPECT_EQ(line, "coop_sim: unknown --model 'nope' (steps | robots)");
  EXPECT_TRUE(rest.empty());
  std::remove(err.c_str());
}
