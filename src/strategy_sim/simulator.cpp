// Cooperative-strategy simulator (thesis 5.4, 5.5, 7.1): see simulator.h.
#include "coop_mapping/strategy_sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "coop_mapping/allocation/allocation.h"
#include "coop_mapping/strategy_sim/sim_models.h"

namespace coop_mapping {
namespace strategy_sim {

namespace ex = coop_mapping::exploration;
namespace al = coop_mapping::allocation;

namespace {

const char* kMasterStrategies[] = {"single",  "frontier", "subareas",
                                   "dynamic", "nearest",  "utility"};

bool knownMasterStrategy(const std::string& s) {
  for (const char* k : kMasterStrategies)
    if (s == k) return true;
  return false;
}

}  // namespace

double speedOf(const SimConfig& c, size_t index) {
  if (c.speeds.empty()) return 0.2;  // Table 4.1
  return index < c.speeds.size() ? c.speeds[index] : c.speeds.back();
}

bool makeLayout(const sim::World& world, const SimConfig& cfg, ex::GridParams* gp,
                std::string* error) {
  gp->resolution = cfg.resolution;
  gp->origin_x = world.origin().x();
  gp->origin_y = world.origin().y();
  gp->width = static_cast<int>(std::ceil(world.size().x() / cfg.resolution));
  gp->height = static_cast<int>(std::ceil(world.size().y() / cfg.resolution));
  if (gp->width < 4 || gp->height < 4) {
    if (error) *error = "bad world: too small for the grid";
    return false;
  }
  return true;
}

bool worldStarts(const sim::World& world, int masters, std::vector<ex::Pose2D>* starts,
                 std::string* error) {
  starts->clear();
  for (int m = 0; m < masters; ++m) {
    const std::string name = "master" + std::to_string(m + 1);
    auto s = world.startPose(name);
    if (!s || !world.isFree(s->x, s->y)) {
      if (error) *error = "bad world: no free start pose for " + name;
      return false;
    }
    starts->push_back(ex::Pose2D{s->x, s->y, s->theta});
  }
  return true;
}

bool makeGroundTruth(const sim::World& world, const ex::GridParams& gp, const ex::Pose2D& start,
                     double robot_radius, GroundTruth* truth, std::string* error) {
  GroundTruth& t = *truth;
  t.grid = gp;
  const int W = gp.width, H = gp.height, N = W * H;
  t.width = W;
  t.height = H;
  t.cells = N;
  const ex::OccupancyGrid layout(gp);
  t.free.assign(N, 0);
  t.blocked.assign(N, 1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const ex::Point2D c = layout.cellToWorld(ex::Cell{x, y});
      t.free[layout.index(x, y)] = world.isFree(c.x, c.y) ? 1 : 0;
      t.blocked[layout.index(x, y)] = world.isFreeDisc(c.x, c.y, robot_radius) ? 0 : 1;
    }
  t.reach.compute(W, H, t.blocked, {layout.worldToCell(ex::Point2D{start.x, start.y})});
  // Truth for coverage: free cells within 0.6 m of a cell the robot can reach.
  cv::Mat reach(H, W, CV_8U, cv::Scalar(0));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) reach.at<uint8_t>(y, x) = t.reach.reachable(ex::Cell{x, y}) ? 1 : 0;
  const int k = static_cast<int>(std::ceil(0.6 / gp.resolution));
  cv::dilate(reach, reach,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * k + 1, 2 * k + 1)));
  t.reachable_free.assign(N, 0);
  t.reachable_count = 0;
  t.area = ex::Area{1e18, 1e18, -1e18, -1e18};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int i = layout.index(x, y);
      t.reachable_free[i] = t.free[i] && reach.at<uint8_t>(y, x);
      if (!t.reachable_free[i]) continue;
      ++t.reachable_count;
      const ex::Point2D c = layout.cellToWorld(ex::Cell{x, y});
      t.area.min_x = std::min(t.area.min_x, c.x - 0.5 * gp.resolution);
      t.area.min_y = std::min(t.area.min_y, c.y - 0.5 * gp.resolution);
      t.area.max_x = std::max(t.area.max_x, c.x + 0.5 * gp.resolution);
      t.area.max_y = std::max(t.area.max_y, c.y + 0.5 * gp.resolution);
    }
  if (t.reachable_count == 0) {
    if (error) *error = "bad world: master1's start reaches no free space";
    return false;
  }
  return true;
}

void applyOppositeStart(const sim::World& world, const SimConfig& cfg, const GroundTruth& truth,
                        std::vector<ex::Pose2D>* starts) {
  // The same starts for every strategy compared (issue 18): "opposite" only when asked for.
  if (!(starts->size() == 2 && cfg.starts == "opposite")) return;
  // 5.4.3: "the robots start from opposite corners": master2 at the reachable cell with
  // the most clearance among those furthest along the long axis from master1.
  const ex::OccupancyGrid layout(truth.grid);
  const ex::Area& area = truth.area;
  const ex::Pose2D s1 = (*starts)[0];
  const int axis = area.longAxis();
  const double c1 = axis == 0 ? s1.x : s1.y;
  const double mid =
      0.5 * ((axis == 0 ? area.min_x : area.min_y) + (axis == 0 ? area.max_x : area.max_y));
  double best = -1e18;
  ex::Pose2D p2 = (*starts)[1];
  for (int y = 0; y < truth.height; ++y)
    for (int x = 0; x < truth.width; ++x) {
      if (!truth.reach.reachable(ex::Cell{x, y})) continue;
      const ex::Point2D c = layout.cellToWorld(ex::Cell{x, y});
      if (world.clearance(c.x, c.y) < 0.6) continue;
      const double along = (axis == 0 ? c.x : c.y);
      const double score =
          (c1 < mid ? along : -along) - 0.3 * std::fabs((axis == 0 ? c.y - s1.y : c.x - s1.x));
      if (score > best) {
        best = score;
        p2 = ex::Pose2D{c.x, c.y, c1 < mid ? M_PI : 0.0};
      }
    }
  (*starts)[1] = p2;
}

std::string validateConfig(const SimConfig& c) {
  if (c.model != "steps" && c.model != "robots")
    return "unknown --model '" + c.model + "' (steps | robots)";
  for (double d : c.start_delays_s)
    if (!(d >= 0.0 && d <= 3600.0)) return "bad --start-delays: every delay must be 0..3600 s";
  if (!knownMasterStrategy(c.master_strategy))
    return "unknown master strategy '" + c.master_strategy +
           "' (single | frontier | subareas | dynamic | nearest | utility)";
  if (!al::parseStrategy(c.slave_strategy))
    return "unknown slave strategy '" + c.slave_strategy +
           "' (centralized | distributed | centralized_v1 | distributed_v1)";
  if (c.masters < 1 || c.masters > 2)
    return "impossible team: --masters must be 1 or 2 (got " + std::to_string(c.masters) + ")";
  if (c.master_strategy == "single" && c.masters != 1)
    return "impossible team: strategy 'single' needs --masters 1";
  if (c.slaves < 0 || c.slaves > 20)
    return "impossible team: --slaves must be 0..20 (got " + std::to_string(c.slaves) + ")";
  for (double v : c.speeds)
    if (!(v > 0.0) || !std::isfinite(v)) return "bad --speeds: every speed must be > 0 m/s";
  if (!(c.sensor_range > 0.5) || !std::isfinite(c.sensor_range))
    return "bad --sensor-range: must be > 0.5 m";
  if (!(c.t_task >= 0.0) || !std::isfinite(c.t_task)) return "bad --t-task: must be >= 0 s";
  if (!(c.scan_time >= 0.0) || !std::isfinite(c.scan_time))
    return "bad --scan-time: must be >= 0 s";
  if (c.handover != "balanced" && c.handover != "prospect" && c.handover != "none")
    return "bad --handover '" + c.handover + "' (balanced | prospect | none)";
  if (!(c.resolution >= 0.05 && c.resolution <= 1.0)) return "bad resolution: must be 0.05..1 m";
  if (!(c.max_step_m > 0.0)) return "bad --max-step: must be > 0 m";
  if (!(c.scan_spacing_m > 0.0)) return "bad scan spacing: must be > 0 m";
  if (c.subareas < 1) return "bad --subareas: must be >= 1";
  if (c.subarea_rows < 0) return "bad --subarea-rows: must be >= 0 (0: automatic)";
  if (!(c.event_loss >= 0.0 && c.event_loss < 1.0)) return "bad --loss: must be 0..1 (1 excluded)";
  if (!(c.latency_s >= 0.0 && c.latency_s <= 10.0)) return "bad --latency: must be 0..10 s";
  if (c.starts != "auto" && c.starts != "world" && c.starts != "opposite")
    return "bad --starts '" + c.starts + "' (auto | world | opposite)";
  return "";
}

bool simulate(const SimConfig& config, SimResult* result, std::string* error) {
  std::string err = validateConfig(config);
  if (!err.empty()) {
    if (error) *error = err;
    return false;
  }
  auto world = sim::World::load(config.world, &err);
  if (!world) {
    if (error) *error = "bad world: " + err;
    return false;
  }
  return simulate(*world, config, result, error);
}

bool simulate(const sim::World& world, const SimConfig& cfg, SimResult* out, std::string* error) {
  const std::string bad = validateConfig(cfg);
  if (!bad.empty()) {
    if (error) *error = bad;
    return false;
  }
  *out = SimResult{};
  out->world = world.name();
  out->model = cfg.model;
  out->master_strategy = cfg.master_strategy;
  out->slave_strategy = cfg.slave_strategy;
  const bool ok = cfg.model == "robots" ? simulateRobots(world, cfg, out, error)
                                        : simulateSteps(world, cfg, out, error);
  if (!ok) return false;
  // The first targets also in the map frame of the ROS run (master1's start pose, thesis 5.1).
  if (const auto a = world.startPose("master1")) {
    const double c = std::cos(a->theta), s = std::sin(a->theta);
    for (auto& r : out->robots) {
      const double dx = r.first_target.first - a->x, dy = r.first_target.second - a->y;
      r.first_target_map = {c * dx + s * dy, -s * dx + c * dy};
    }
  }
  return true;
}

std::string toJson(const SimResult& r, const SimConfig& c) {
  nlohmann::json j;
  j["world"] = r.world;
  j["model"] = c.model;
  j["masters"] = c.masters;
  j["slaves"] = c.slaves;
  j["master_strategy"] = r.master_strategy;
  j["slave_strategy"] = r.slave_strategy;
  j["handover"] = c.handover;
  j["seed"] = c.seed;
  j["t_task_s"] = c.t_task;
  j["scan_time_s"] = c.scan_time;
  j["sensor_range_m"] = c.sensor_range;
  j["localizability"] = c.localizability;
  j["subareas"] = c.subareas;
  j["subarea_rows"] = c.subarea_rows;
  j["exploration_time_s"] = r.exploration_time_s;
  j["slave_time_s"] = r.slave_time_s;
  j["total_time_s"] = r.total_time_s;
  j["coverage"] = r.coverage;
  j["overlap_ratio"] = r.overlap_ratio;
  j["features_total"] = r.features_total;
  j["features_found"] = r.features_found;
  j["tasks"] = r.tasks.size();
  j["events_sent"] = r.events_sent;
  j["events_lost"] = r.events_lost;
  j["protocol"] = {{"messages_sent", r.messages_sent},
                   {"messages_delivered", r.messages_delivered},
                   {"messages_failed", r.messages_failed},
                   {"packets", r.packets},
                   {"packets_lost", r.packets_lost},
                   {"payload_bytes", r.payload_bytes},
                   {"latency_mean_s", r.message_latency_mean_s},
                   {"latency_max_s", r.message_latency_max_s}};
  j["prospect"] = {
      {"a", c.weight_a},
      {"b", c.weight_b},
      {"normalize_distance", c.normalize_distance},
      {"l_min", c.l_min},
      {"coordination_range_m", c.coordination_range >= 0 ? c.coordination_range : c.sensor_range}};
  j["loss"] = c.event_loss;
  j["latency_s"] = c.latency_s;
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& rr : r.robots) {
    robots.push_back({{"name", rr.name},
                      {"role", rr.role},
                      {"speed", rr.speed},
                      {"path_length_m", rr.path_length_m},
                      {"navigation_time_s", rr.navigation_time_s},
                      {"task_time_s", rr.task_time_s},
                      {"idle_time_s", rr.idle_time_s},
                      {"finished_s", rr.finished_s},
                      {"steps", rr.steps},
                      {"tasks_done", rr.tasks_done}});
    if (rr.has_first_target)
      robots.back()["first_target"] = {{"x", rr.first_target.first},
                                       {"y", rr.first_target.second},
                                       {"map_x", rr.first_target_map.first},
                                       {"map_y", rr.first_target_map.second},
                                       {"t_s", rr.first_target_s}};
    if (!rr.first_candidates_map.empty()) {
      nlohmann::json c = nlohmann::json::array();
      for (const auto& p : rr.first_candidates_map) c.push_back({p.first, p.second});
      robots.back()["first_target"]["candidates_map"] = c;
    }
  }
  j["robots"] = robots;
  if (c.model == "robots") {
    nlohmann::json scans = nlohmann::json::array();
    for (const auto& sc : r.scans) scans.push_back({sc.x, sc.y, sc.theta, sc.robot, sc.t});
    j["scans"] = scans;  // [x, y, theta, robot, t]: model_eval --scan-poses
  }
  nlohmann::json cov = nlohmann::json::array();
  for (const auto& p : r.coverage_over_time) cov.push_back({p.first, p.second});
  j["coverage_over_time"] = cov;
  nlohmann::json parts = nlohmann::json::array();
  for (const auto& owned : r.owned_areas) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& b : owned) a.push_back({b[0], b[1], b[2], b[3]});
    parts.push_back(a);
  }
  j["final_partition"] = parts;
  // share of the explored cells each master saw first (the "final partition" of Figs. 5.10-5.14)
  std::vector<double> share(c.masters, 0.0);
  double total = 0.0;
  for (uint8_t v : r.first_seen)
    if (v >= 1 && v <= c.masters) {
      share[v - 1] += 1.0;
      total += 1.0;
    }
  for (auto& s : share) s = total > 0 ? s / total : 0.0;
  j["first_seen_share"] = share;
  return j.dump(1);
}

bool writePng(const sim::World& world, const SimResult& r, const std::string& file,
              std::string* error) {
  const int px = 4;  // pixels per grid cell
  const int W = r.grid_width, H = r.grid_height;
  if (W <= 0 || H <= 0) {
    if (error) *error = "nothing to draw";
    return false;
  }
  const double res = world.size().x() / W;
  cv::Mat img(H * px, W * px, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Vec3b colours[] = {{240, 240, 240}, {255, 200, 170}, {170, 200, 255}};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const uint8_t v = r.first_seen[y * W + x];
      const cv::Vec3b c = v == 255 ? cv::Vec3b(60, 60, 60) : colours[std::min<int>(v, 2)];
      cv::rectangle(img, cv::Rect(x * px, (H - 1 - y) * px, px, px), cv::Scalar(c[0], c[1], c[2]),
                    cv::FILLED);
    }
  auto toPx = [&](double wx, double wy) {
    return cv::Point(static_cast<int>((wx - r.origin_x) / res * px),
                     static_cast<int>((H - (wy - r.origin_y) / res) * px));
  };
  const cv::Scalar robot_col[] = {{200, 60, 0},  {0, 80, 220},  {0, 160, 0}, {160, 0, 160},
                                  {0, 160, 160}, {100, 100, 0}, {0, 0, 0}};
  for (size_t m = 0; m < r.owned_areas.size(); ++m)
    for (const auto& a : r.owned_areas[m])
      cv::rectangle(img, toPx(a[0], a[3]), toPx(a[2], a[1]), robot_col[m % 7], 1);
  for (size_t i = 0; i < r.robots.size(); ++i) {
    const auto& rr = r.robots[i];
    std::vector<cv::Point> pts;
    for (const auto& p : rr.path) pts.push_back(toPx(p.first, p.second));
    const cv::Scalar col = rr.role == "master" ? robot_col[i % 2] : robot_col[2 + i % 5];
    if (pts.size() >= 2) cv::polylines(img, pts, false, col, rr.role == "master" ? 2 : 1);
    if (!pts.empty()) cv::circle(img, pts.front(), 6, col, cv::FILLED);
  }
  for (const auto& lm : world.landmarks())
    if (!lm.isDistractor())
      cv::circle(img, toPx(lm.position.x(), lm.position.y()), 4, cv::Scalar(0, 0, 255), cv::FILLED);
  for (const auto& t : r.tasks) {
    const cv::Scalar col = t.slave >= 0 ? robot_col[2 + t.slave % 5] : cv::Scalar(0, 0, 0);
    cv::rectangle(img, toPx(t.x, t.y) - cv::Point(3, 3), toPx(t.x, t.y) + cv::Point(3, 3), col,
                  cv::FILLED);
  }
  std::ostringstream title;
  title << r.master_strategy << "  exploration " << static_cast<int>(r.exploration_time_s)
        << " s  coverage " << static_cast<int>(100 * r.coverage) << "%  overlap "
        << static_cast<int>(100 * r.overlap_ratio) << "%";
  if (r.slave_time_s > 0)
    title << "  slaves (" << r.slave_strategy << ") " << static_cast<int>(r.slave_time_s) << " s";
  cv::putText(img, title.str(), cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1);
  try {
    if (!cv::imwrite(file, img)) {
      if (error) *error = "cannot write " + file;
      return false;
    }
  } catch (const cv::Exception& e) {
    if (error) *error = "cannot write " + file + ": " + e.what();
    return false;
  }
  return true;
}

}  // namespace strategy_sim
}  // namespace coop_mapping
