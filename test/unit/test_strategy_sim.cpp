// coop_sim (issue 11): partitions of the master strategies on a tiny corridor, determinism,
// the analytic times of thesis 5.4 on a corridor with uniform steps, bad arguments.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "coop_mapping/strategy_sim/sim_network.h"
#include "coop_mapping/strategy_sim/simulator.h"

namespace ss = coop_mapping::strategy_sim;

namespace {
// A straight corridor: `length` x 2 m of free space inside a 0.2 m wall, 0.05 m cells.
std::string makeCorridor(const std::string& tag, double length, double x1, double x2) {
  const std::string dir = "/tmp/coop_strategy_sim_test_" + std::to_string(::getpid()) + "_" + tag;
  std::system(("mkdir -p " + dir).c_str());
  const double res = 0.05;
  const int w = static_cast<int>(std::lround((length + 0.4) / res)),
            h = static_cast<int>(std::lround(2.4 / res));
  cv::Mat img(h, w, CV_8U, cv::Scalar(0));
  img(cv::Rect(4, 4, w - 8, h - 8)).setTo(254);
  cv::imwrite(dir + "/corridor.pgm", img);
  std::ofstream(dir + "/corridor.yaml")
      << "image: corridor.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n"
         "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  std::ofstream(dir + "/corridor.world.yaml")
      << "name: corridor_test\nmap: corridor.yaml\nwall_height: 2.5\nstarts:\n  master1: [" << x1
      << ", 1.2, 0.0]\n  master2: [" << x2 << ", 1.2, 3.14159]\nlandmarks: []\n";
  return dir + "/corridor.world.yaml";
}

ss::SimConfig corridorConfig(const std::string& world, const std::string& strategy) {
  ss::SimConfig c;
  c.world = world;
  c.master_strategy = strategy;
  c.masters = strategy == "single" ? 1 : 2;
  c.starts = "world";
  c.sensor_range = 4.0;
  c.max_step_m = 2.0;
  c.t_task = 5.0;
  c.speeds = {0.5, 0.5};
  c.subareas = 4;
  return c;
}

ss::SimResult run(const ss::SimConfig& c) {
  ss::SimResult r;
  std::string err;
  EXPECT_TRUE(ss::simulate(c, &r, &err)) << err;
  return r;
}

double share(const ss::SimResult& r, int m) {
  double n = 0, all = 0;
  for (uint8_t v : r.first_seen)
    if (v >= 1 && v <= 2) {
      all += 1;
      n += v == m + 1;
    }
  return all > 0 ? n / all : 0.0;
}
}  // namespace

// Optimal split of a corridor explored from both ends at equal speed: the middle.
TEST(StrategySim, DynamicSplitsCorridorInTheMiddle) {
  const auto r = run(corridorConfig(makeCorridor("dyn", 30.0, 1.0, 29.4), "dynamic"));
  EXPECT_GT(r.coverage, 0.95);
  EXPECT_NEAR(share(r, 0), 0.5, 0.12);
  EXPECT_LT(r.overlap_ratio, 0.35);
  ASSERT_EQ(r.owned_areas.size(), 2u);
  ASSERT_EQ(r.owned_areas[0].size(), 1u);
  const double split = r.owned_areas[0][0][2];  // master1 owns [min_x, split]
  EXPECT_NEAR(split, 15.2, 3.0);
}

// Both masters in the middle, facing out: each explores its own half (5.4.1).
TEST(StrategySim, FrontierSplitsCorridorAtTheStart) {
  auto c = corridorConfig(makeCorridor("fr", 30.0, 14.6, 15.8), "frontier");
  const auto r = run(c);
  EXPECT_GT(r.coverage, 0.95);
  EXPECT_NEAR(share(r, 0), 0.5, 0.15);
  EXPECT_LT(r.overlap_ratio, 0.4);
}

// Sub-areas with speeds 2:1 from the same end: the faster master explores more (5.4.2, Fig. 5.12c).
TEST(StrategySim, SubareasGivesTheFasterMasterMore) {
  auto c = corridorConfig(makeCorridor("sub", 30.0, 1.0, 2.2), "subareas");
  c.speeds = {0.6, 0.3};
  const auto r = run(c);
  EXPECT_GT(r.coverage, 0.95);
  EXPECT_GT(share(r, 0), share(r, 1));
  ASSERT_EQ(r.robots.size(), 2u);
  EXPECT_GT(r.robots[0].path_length_m, r.robots[1].path_length_m);
}

// One robot explores everything alone; the uncoordinated pair sees almost everything twice.
TEST(StrategySim, SingleAndNearestBaseline) {
  const std::string w = makeCorridor("one", 30.0, 1.0, 2.2);
  const auto single = run(corridorConfig(w, "single"));
  EXPECT_GT(single.coverage, 0.95);
  EXPECT_DOUBLE_EQ(single.overlap_ratio, 0.0);
  EXPECT_DOUBLE_EQ(share(single, 0), 1.0);
  const auto nearest = run(corridorConfig(w, "nearest"));
  EXPECT_GT(nearest.overlap_ratio, 0.7);
  // from one end of a corridor there is one frontier: the uncoordinated pair is no faster
  EXPECT_GT(nearest.exploration_time_s, 0.9 * single.exploration_time_s);
}

TEST(StrategySim, SameSeedSameJson) {
  ss::SimConfig c;
  c.world = "lab_20x20";
  c.master_strategy = "subareas";
  c.slaves = 3;
  c.event_loss = 0.2;
  c.seed = 7;
  const auto a = run(c), b = run(c);
  EXPECT_EQ(ss::toJson(a, c), ss::toJson(b, c));
  EXPECT_GT(a.exploration_time_s, 0.0);
}

// Thesis 5.4.1 case 2 on a corridor with uniform steps of L = 2 m: a robot that has to get
// within sensor range R of the far wall needs N = ceil((D - R) / L) steps and
// time = t_step * N + t_task * (N + 1), t_step = L / v.
TEST(StrategySim, AnalyticTimesMatchOnUniformCorridor) {
  const double R = 4.0, L = 2.0, t_task = 5.0;
  {
    auto c = corridorConfig(makeCorridor("an1", 40.0, 1.0, 2.2), "single");
    c.speeds = {0.5};
    const auto r = run(c);
    const double D = 40.2 - 1.0;
    const int N = static_cast<int>(std::ceil((D - R) / L));
    const double analytic = (L / 0.5) * N + t_task * (N + 1);
    EXPECT_NEAR(r.robots[0].steps, N, 2);
    EXPECT_NEAR(r.exploration_time_s, analytic, 0.12 * analytic);
  }
  {
    // two masters from the middle, speeds 0.5 and 0.25: max{t_A N_A + ..., t_B N_B + ...}
    auto c = corridorConfig(makeCorridor("an2", 40.0, 19.6, 20.8), "frontier");
    c.speeds = {0.5, 0.25};
    const auto r = run(c);
    const int NA = static_cast<int>(std::ceil((19.6 - 0.2 - R) / L));
    const int NB = static_cast<int>(std::ceil((40.2 - 20.8 - R) / L));
    const double analytic =
        std::max((L / 0.5) * NA + t_task * (NA + 1), (L / 0.25) * NB + t_task * (NB + 1));
    EXPECT_NEAR(r.exploration_time_s, analytic, 0.15 * analytic);
  }
}

TEST(StrategySim, BadArgumentsGiveClearErrors) {
  ss::SimConfig c;
  c.master_strategy = "spiral";
  EXPECT_NE(ss::validateConfig(c).find("unknown master strategy 'spiral'"), std::string::npos);
  c.master_strategy = "frontier";
  c.slave_strategy = "auction";
  EXPECT_NE(ss::validateConfig(c).find("unknown slave strategy"), std::string::npos);
  c.slave_strategy = "centralized";
  c.masters = 3;
  EXPECT_NE(ss::validateConfig(c).find("impossible team"), std::string::npos);
  c.masters = 2;
  c.slaves = 21;
  EXPECT_NE(ss::validateConfig(c).find("impossible team"), std::string::npos);
  c.slaves = 2;
  c.master_strategy = "single";
  EXPECT_NE(ss::validateConfig(c).find("single"), std::string::npos);
  c.master_strategy = "dynamic";
  c.speeds = {0.2, -1.0};
  EXPECT_NE(ss::validateConfig(c).find("speeds"), std::string::npos);
  c.speeds.clear();
  c.handover = "greedy";
  EXPECT_NE(ss::validateConfig(c).find("bad --handover"), std::string::npos);
  c.handover = "prospect";
  EXPECT_EQ(ss::validateConfig(c), "");
  c.world = "/nonexistent/world.yaml";
  ss::SimResult r;
  std::string err;
  EXPECT_FALSE(ss::simulate(c, &r, &err));
  EXPECT_NE(err.find("bad world"), std::string::npos);
}

// The CLI: exit code 1 and one line on stderr.
TEST(StrategySim, CliRejectsBadArguments) {
  const std::string bin = COOP_SIM_BIN;
  const std::string err = "/tmp/coop_strategy_sim_cli_" + std::to_string(::getpid()) + ".err";
  auto status = [&](const std::string& args) {
    const int rc = std::system((bin + " " + args + " >/dev/null 2>" + err).c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  auto text = [&] {
    std::ifstream f(err);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(status("--master-strategy zigzag"), 1);
  EXPECT_NE(text().find("unknown master strategy"), std::string::npos);
  EXPECT_EQ(status("--masters 2 --master-strategy single"), 1);
  EXPECT_NE(text().find("impossible team"), std::string::npos);
  EXPECT_EQ(status("--world no_such_world"), 1);
  EXPECT_NE(text().find("bad world"), std::string::npos);
  EXPECT_EQ(status("--speeds 0.2,abc"), 1);
  EXPECT_NE(text().find("--speeds"), std::string::npos);
  EXPECT_EQ(status("--world lab_20x20 --master-strategy dynamic --slaves 2"), 0);
  std::remove(err.c_str());
}

// The masters talk through the protocol core (responders + endpoints of 5.2.2): every
// message sent is delivered; with 20 % packet loss the protocol retransmits, nothing fails and
// the exploration still covers the corridor.
TEST(StrategySim, MessagesTravelThroughTheProtocolCore) {
  const std::string w = makeCorridor("proto", 30.0, 14.6, 15.8);
  auto c = corridorConfig(w, "subareas");
  const auto clean = run(c);
  EXPECT_GT(clean.messages_sent, 20u);
  EXPECT_EQ(clean.messages_delivered, clean.messages_sent);
  EXPECT_EQ(clean.messages_failed, 0u);
  EXPECT_EQ(clean.packets_lost, 0u);
  EXPECT_GT(clean.events_sent, 0);
  // handshake of 5.2.2 over two linked responders: several 20 ms hops per message
  EXPECT_GT(clean.message_latency_mean_s, 0.04);
  EXPECT_LT(clean.message_latency_mean_s, 1.0);
  c.event_loss = 0.2;
  const auto lossy = run(c);
  EXPECT_GT(lossy.packets_lost, lossy.packets / 10);
  EXPECT_EQ(lossy.messages_failed, 0u);
  EXPECT_EQ(lossy.messages_delivered, lossy.messages_sent);
  EXPECT_GT(lossy.message_latency_mean_s, clean.message_latency_mean_s);
  EXPECT_GT(lossy.coverage, 0.95);
  // nearest-frontier masters (explore_lite-style pair, issue 18) share one merged map through
  // the edge maps but coordinate no targets: no acknowledgement, no strategy event
  const auto nearest = run(corridorConfig(w, "nearest"));
  EXPECT_GT(nearest.messages_sent, 0u);
  EXPECT_EQ(nearest.events_sent, 0);
}

TEST(StrategySim, PayloadCodecsRoundTripAndRejectGarbage) {
  namespace ex = coop_mapping::exploration;
  ss::Acknowledgement a;
  a.has_target = true;
  a.target = ex::Point2D{3.5, -2.25};
  a.events.push_back(
      ex::StrategyEvent{ex::StrategyEventType::SUBAREA_RESERVED, "x", ex::Point2D{1, 2}, 3, 7.5});
  a.events.push_back(
      ex::StrategyEvent{ex::StrategyEventType::FEATURE_EXTRACTED, "x", ex::Point2D{4, 5}, -1, 8.0});
  auto bytes = ss::encodeAcknowledgement(a);
  auto d = ss::decodeAcknowledgement(bytes, "master2");
  ASSERT_TRUE(d.has_value());
  EXPECT_TRUE(d->has_target);
  EXPECT_DOUBLE_EQ(d->target.y, -2.25);
  ASSERT_EQ(d->events.size(), 2u);
  EXPECT_EQ(d->events[0].subarea, 3);
  EXPECT_EQ(d->events[1].subarea, -1);
  EXPECT_EQ(d->events[1].robot, "master2");
  bytes.pop_back();
  EXPECT_FALSE(ss::decodeAcknowledgement(bytes, "m").has_value());
  EXPECT_FALSE(ss::decodeAcknowledgement({}, "m").has_value());
  ex::EdgeMapData e;
  e.scan_pose = ex::Pose2D{1.0, 2.0, 0.5};
  e.obstacles = {{1.1, 2.2}, {3.3, 4.4}};
  e.free_ends = {{9.0, 2.0}};
  auto eb = ss::encodeEdgeMap(e);
  auto ed = ss::decodeEdgeMap(eb);
  ASSERT_TRUE(ed.has_value());
  EXPECT_EQ(ed->obstacles.size(), 2u);
  EXPECT_DOUBLE_EQ(ed->obstacles[1].x,
                   3.3);  // exact: float32 ends shifted rays into the next column
  eb.resize(eb.size() - 3);
  EXPECT_FALSE(ss::decodeEdgeMap(eb).has_value());
  EXPECT_FALSE(ss::decodePose(std::vector<uint8_t>(5, 0)).has_value());
}

// Sub-area layout of the exploration library: 1 row = the thesis' strips; automatic rows make
// cells close to square (60 x 20 m, n = 6 -> 10 x 10 m cells in 2 rows); strip-wise identical
// indices for rows = 1.
TEST(StrategySim, SubareaRowsLayout) {
  namespace ex = coop_mapping::exploration;
  ex::StrategyParams sp;
  sp.name = "subareas";
  sp.area = ex::Area{0.0, 0.0, 60.0, 20.0};
  sp.subareas = 6;
  ex::SubareasStrategy strips(sp);
  strips.reset({}, "master1");
  // a peer's event lays the sub-areas out (as decide() does)
  strips.onEvent(ex::StrategyEvent{ex::StrategyEventType::SUBAREA_RESERVED, "master2", {}, 0, 0.0});
  EXPECT_EQ(strips.rows(), 1);
  EXPECT_EQ(strips.subareaCount(), 6);
  EXPECT_EQ(strips.subareaOf(ex::Point2D{15.0, 19.0}), 1);
  EXPECT_EQ(strips.subareaOf(ex::Point2D{15.0, 1.0}), 1);
  sp.subarea_rows = 0;
  ex::SubareasStrategy cells(sp);
  cells.reset({}, "master1");
  cells.onEvent(ex::StrategyEvent{ex::StrategyEventType::SUBAREA_RESERVED, "master2", {}, 0, 0.0});
  EXPECT_EQ(cells.rows(), 2);
  // the two sides of a ring-shaped building fall into different sub-areas
  const int top = cells.subareaOf(ex::Point2D{15.0, 19.0}),
            bottom = cells.subareaOf(ex::Point2D{15.0, 1.0});
  EXPECT_NE(top, bottom);
  EXPECT_EQ(bottom, 1);
  EXPECT_EQ(top, 7);
  // every cell maps back to itself
  ASSERT_EQ(cells.subareaCount(), 12);
  for (int i = 0; i < 12; ++i) {
    const ex::Area a = cells.subarea(i);
    EXPECT_NEAR(a.max_x - a.min_x, 10.0, 1e-9);
    EXPECT_NEAR(a.max_y - a.min_y, 10.0, 1e-9);
    EXPECT_EQ(cells.subareaOf(a.center()), i);
  }
}

// On the ring-shaped computer centre the automatic rows keep each sub-area on one corridor:
// the sub-areas pair explores with little overlap, clearly faster than with strips.
TEST(StrategySim, SubareaRowsHelpOnTheRing) {
  ss::SimConfig c;
  c.world = "computer_center_60x20";
  c.master_strategy = "subareas";
  c.localizability = false;
  c.subarea_rows = 1;
  const auto strips = run(c);
  c.subarea_rows = 0;
  const auto cells = run(c);
  EXPECT_GT(cells.coverage, 0.98);
  EXPECT_LT(cells.overlap_ratio, 0.35);
  EXPECT_LT(cells.exploration_time_s, 0.5 * strips.exploration_time_s);
}

// Slave phase (5.5) through the allocation negotiator: every task is scanned exactly once,
// every slave's time adds up (driving + scanning + idle = makespan), and the 4.3.3 idle
// handover of the distributed strategy beats the centralized lists that stand (Alg. 5.2) on
// the computer centre, where the equal-count split leaves the slave sent round the ring with
// the longest walk. Bounds from the model: makespan >= scans / slaves, <= one slave's time.
TEST(StrategySim, SlavePhaseThroughTheNegotiator) {
  ss::SimConfig c;
  c.world = "computer_center_60x20";
  c.masters = 1;
  c.master_strategy = "single";
  c.localizability = false;
  c.slaves = 1;
  c.slave_strategy = "distributed";
  const auto one = run(c);
  ASSERT_GT(one.tasks.size(), 20u);
  c.slaves = 3;
  const auto dist = run(c);
  c.slave_strategy = "centralized";
  const auto cent = run(c);
  c.slave_strategy = "distributed";
  c.event_loss = 0.3;  // lost negotiation messages are re-sent: same work, little delay
  const auto lossy = run(c);
  c.event_loss = 0.0;
  c.handover = "prospect";  // the thesis' 4.3.3 idle handover only
  const auto prospect = run(c);
  c.handover = "none";  // the Alg. 5.3 prediction stands
  const auto none = run(c);
  c.handover = "balanced";
  for (const auto* r : {&one, &dist, &cent, &lossy, &prospect, &none}) {
    int done = 0;
    for (const auto& rr : r->robots) {
      if (rr.role != "slave") continue;
      done += rr.tasks_done;
      EXPECT_NEAR(rr.navigation_time_s + rr.task_time_s + rr.idle_time_s, r->slave_time_s, 1e-6)
          << rr.name;
      EXPECT_NEAR(rr.navigation_time_s * rr.speed, rr.path_length_m, 1e-6);
    }
    EXPECT_EQ(done, static_cast<int>(r->tasks.size()));
    for (const auto& t : r->tasks) EXPECT_GE(t.slave, 0);
    EXPECT_GE(r->slave_time_s, r->tasks.size() * c.scan_time / (r == &one ? 1 : 3) - 1e-6);
    EXPECT_LE(r->slave_time_s, one.slave_time_s + 1e-6);
  }
  EXPECT_LT(dist.slave_time_s, 0.95 * cent.slave_time_s);
  EXPECT_LT(dist.slave_time_s, 0.42 * one.slave_time_s);  // 0.395 measured (issue: <= 0.4)
  EXPECT_LT(lossy.slave_time_s, 1.05 * dist.slave_time_s);
  // Our balanced handover (early rebalancing + travel-aware idle handover) beats the thesis'
  // 4.3.3 idle handover here, which beats the standing Alg. 5.3 prediction.
  EXPECT_LE(dist.slave_time_s, prospect.slave_time_s + 1e-6);
  EXPECT_LT(prospect.slave_time_s, none.slave_time_s);
}
