#include "coop_mapping/slam/loop_simulation.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "coop_mapping/common/map_server.h"

namespace coop_mapping {
namespace slam {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Proper intersection of segments p-p2 and q-q2.
bool segmentsIntersect(const Eigen::Vector2d& p, const Eigen::Vector2d& p2,
                       const Eigen::Vector2d& q, const Eigen::Vector2d& q2) {
  const Eigen::Vector2d r = p2 - p, s = q2 - q;
  const double den = cross2(r, s);
  if (std::abs(den) < 1e-12) return false;
  const double t = cross2(q - p, s) / den;
  const double u = cross2(q - p, r) / den;
  return t > 0 && t < 1 && u >= 0 && u <= 1;
}

}  // namespace

LoopSimulation::LoopSimulation(const LoopSimConfig& config,
                               const std::vector<MapLandmark>& landmarks)
    : config_(config), landmarks_(landmarks) {
  const double L = config_.length, W = config_.width, w = config_.corridor_width;
  const Eigen::Vector2d o = config_.origin;
  auto rect = [this, o](double x0, double y0, double x1, double y1) {
    x0 += o.x();
    x1 += o.x();
    y0 += o.y();
    y1 += o.y();
    walls_.push_back({{x0, y0}, {x1, y0}});
    walls_.push_back({{x1, y0}, {x1, y1}});
    walls_.push_back({{x1, y1}, {x0, y1}});
    walls_.push_back({{x0, y1}, {x0, y0}});
  };
  rect(0, 0, L, W);          // outer walls
  rect(w, w, L - w, W - w);  // the central block (offices) the corridor loops around
  if (!landmarks_.empty() && !config_.add_point_features) return;
  const bool points_only = !landmarks_.empty();
  std::mt19937 rng(config_.seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), height(0.5, 1.8);
  std::uniform_int_distribution<int> cls(1, 3);
  const double off = 0.02;  // landmarks sit 2 cm in front of their wall
  uint32_t id = 1;
  for (const auto& l : landmarks_) id = std::max(id, l.id + 1);
  // Each wall face that borders the corridor: start, end (xy), and inward normal.
  struct Face {
    Eigen::Vector2d a, b, n;
  };
  const std::vector<Face> faces = {
      {{0.5, 0}, {L - 0.5, 0}, {0, 1}},      // outer bottom
      {{L, 0.5}, {L, W - 0.5}, {-1, 0}},     // outer right
      {{L - 0.5, W}, {0.5, W}, {0, -1}},     // outer top
      {{0, W - 0.5}, {0, 0.5}, {1, 0}},      // outer left
      {{w, w}, {L - w, w}, {0, -1}},         // block bottom
      {{L - w, w}, {L - w, W - w}, {1, 0}},  // block right
      {{L - w, W - w}, {w, W - w}, {0, 1}},  // block top
      {{w, W - w}, {w, w}, {-1, 0}},         // block left
  };
  for (const auto& f : faces) {
    const double len = (f.b - f.a).norm();
    const Eigen::Vector2d dir = (f.b - f.a) / len;
    for (double s = 0.5 * config_.landmark_spacing; s < len; s += config_.landmark_spacing) {
      const double ss = std::min(len, std::max(0.0, s + jitter(rng)));
      const Eigen::Vector2d p = o + f.a + ss * dir + off * f.n;
      MapLandmark l;
      l.id = id++;
      l.landmark_class = static_cast<uint8_t>(cls(rng));
      if (points_only) l.landmark_class = kClassPoint;
      l.position = Eigen::Vector3d(p.x(), p.y(), height(rng));
      l.covariance.setZero();
      landmarks_.push_back(l);
    }
  }
}

Eigen::Vector3d LoopSimulation::startPose() const {
  if (config_.has_start) return config_.start;
  const double c = 0.5 * config_.corridor_width;
  return Eigen::Vector3d(config_.origin.x() + std::min(5.0, 0.5 * config_.length),
                         config_.origin.y() + c, 0.0);
}

bool LoopSimulation::setFloorPlan(const std::string& map_yaml, std::string* error) {
  MapServerMap m;  // common/map_server.h; unknown counts as solid
  if (!loadMapServer(map_yaml, &m, error)) return false;
  grid_w_ = m.width;
  grid_h_ = m.height;
  grid_res_ = m.resolution;
  grid_origin_ = m.origin;
  grid_.assign(m.cells.size(), 1);
  for (size_t i = 0; i < m.cells.size(); ++i) grid_[i] = m.cells[i] == MapServerMap::kFree ? 0 : 1;
  return true;
}

bool LoopSimulation::lineOfSight(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  if (!grid_.empty()) {
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * grid_res_))));
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n);
      const int cx = static_cast<int>(std::floor((p.x() - grid_origin_.x()) / grid_res_));
      const int cy = static_cast<int>(std::floor((p.y() - grid_origin_.y()) / grid_res_));
      if (cx < 0 || cy < 0 || cx >= grid_w_ || cy >= grid_h_) return false;
      if (grid_[static_cast<size_t>(cy) * grid_w_ + cx]) return false;
    }
    return true;
  }
  for (const auto& w : walls_)
    if (segmentsIntersect(a, b, w.first, w.second)) return false;
  return true;
}

std::vector<SimStep> LoopSimulation::run() const {
  const LoopSimConfig& c = config_;
  const double h = 0.5 * c.corridor_width;
  const Eigen::Vector3d start = startPose();
  // Corridor centre-line corners, counter-clockwise from the lower left.
  const Eigen::Vector2d o = c.origin;
  const std::vector<Eigen::Vector2d> corners = {
      o + Eigen::Vector2d(h, h), o + Eigen::Vector2d(c.length - h, h),
      o + Eigen::Vector2d(c.length - h, c.width - h), o + Eigen::Vector2d(h, c.width - h)};
  // Entry: the nearest point of the centre line (the start may be in a hall off the loop).
  size_t edge = 0;
  Eigen::Vector2d entry = start.head<2>();
  double best = std::numeric_limits<double>::infinity();
  for (size_t e = 0; e < 4; ++e) {
    const Eigen::Vector2d a = corners[e], b = corners[(e + 1) % 4];
    const double t = std::clamp((start.head<2>() - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    const Eigen::Vector2d p = a + t * (b - a);
    const double d = (p - start.head<2>()).norm();
    if (d < best) {
      best = d;
      edge = e;
      entry = p;
    }
  }
  std::vector<Eigen::Vector2d> waypoints;
  if (best > 1e-6) waypoints.push_back(entry);
  for (size_t i = 1; i <= 4; ++i) waypoints.push_back(corners[(edge + i) % 4]);
  waypoints.push_back(entry);
  std::mt19937 rng(c.seed * 7919u + 13u);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double dt = 1.0 / c.odom_rate;
  const int frame_every = std::max(1, static_cast<int>(std::lround(c.odom_rate / c.obs_rate)));

  std::vector<SimStep> steps;
  SimStep s0;
  s0.true_pose = start;
  s0.odom_pose = Eigen::Vector3d::Zero();
  steps.push_back(s0);
  Eigen::Vector3d truth = start, odom = Eigen::Vector3d::Zero();
  size_t wp = 0;
  long k = 0;
  while (wp < waypoints.size()) {
    // Command: turn in place towards the waypoint, then drive straight to it.
    const Eigen::Vector2d to = waypoints[wp] - truth.head<2>();
    const double dist = to.norm();
    double v = 0, omega = 0;
    if (dist < 1e-9) {
      ++wp;
      continue;
    }
    const double herr = wrapAngle(std::atan2(to.y(), to.x()) - truth(2));
    if (std::abs(herr) > 1e-9 && dist > 1e-6) {
      omega = std::copysign(std::min(c.turn_rate, std::abs(herr) / dt), herr);
    } else {
      v = std::min(c.speed, dist / dt);
    }
    ++k;
    truth = motionModel(truth, v * dt, omega * dt);
    if (omega == 0 && v * dt >= dist - 1e-12) {
      truth.head<2>() = waypoints[wp];  // land exactly on the waypoint
    }
    // Odometry: wheel speeds with independent noise sigma_v (eq. A.4, A.8).
    const double ur = v + 0.5 * omega * c.wheel_distance + c.sigma_v * n01(rng);
    const double ul = v - 0.5 * omega * c.wheel_distance + c.sigma_v * n01(rng);
    SimStep st;
    st.t = k * dt;
    st.dt = dt;
    st.ds = 0.5 * (ur + ul) * dt;
    st.dtheta = (ur - ul) / c.wheel_distance * dt;
    odom = motionModel(odom, st.ds, st.dtheta);
    st.true_pose = truth;
    st.odom_pose = odom;
    if (k % frame_every == 0) {
      st.has_frame = true;
      const Eigen::Vector3d cam = sensorOrigin(truth, c.sensor_offset);
      for (const auto& l : landmarks_) {
        const Eigen::Vector3d z = observe(truth, l.position, c.sensor_offset);
        if (z(0) > c.max_range || std::abs(z(1)) > c.max_bearing ||
            std::abs(z(2)) > c.max_elevation)
          continue;
        // Stop short: landmarks on a wall face must not be occluded by their own wall.
        const Eigen::Vector2d ray = l.position.head<2>() - cam.head<2>();
        const double margin = grid_.empty() ? 0.03 : 1.5 * grid_res_;
        if (!lineOfSight(cam.head<2>(), cam.head<2>() + ray * (1.0 - margin / ray.norm())))
          continue;
        Observation o;
        o.z = z + Eigen::Vector3d(c.sigma_range * n01(rng), c.sigma_bearing * n01(rng),
                                  c.sigma_elevation * n01(rng));
        o.z(1) = wrapAngle(o.z(1));
        o.R = Eigen::Vector3d(c.sigma_range * c.sigma_range, c.sigma_bearing * c.sigma_bearing,
                              c.sigma_elevation * c.sigma_elevation)
                  .asDiagonal();
        o.landmark_class = l.landmark_class;
        o.landmark_id = c.with_ids ? l.id : 0;
        o.sensor_offset = c.sensor_offset;
        st.observations.push_back(o);
        st.true_ids.push_back(l.id);
      }
    }
    steps.push_back(st);
  }
  return steps;
}

bool loadWorldLandmarks(const std::string& path, const std::string& robot,
                        std::vector<MapLandmark>* landmarks, Eigen::Vector3d* start,
                        std::string* error, double door_z, bool door_corners) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const std::exception& e) {
    if (error) *error = "cannot read world file '" + path + "': " + e.what();
    return false;
  }
  try {
    const YAML::Node lms = root["landmarks"];
    if (!lms || !lms.IsSequence()) {
      if (error) *error = "world file '" + path + "': no 'landmarks' sequence";
      return false;
    }
    std::vector<MapLandmark> out;
    uint32_t id = 1;
    for (const auto& n : lms) {
      const std::string type = n["type"] ? n["type"].as<std::string>() : "";
      if (type != "door" && type != "extinguisher") continue;  // distractors are not landmarks
      if (!n["position"] || n["position"].size() < 2) {
        if (error) *error = "world file '" + path + "': landmark without position [x, y]";
        return false;
      }
      MapLandmark l;
      l.id = id++;
      l.landmark_class = type == "door" ? kClassDoor : kClassExtinguisher;
      double z = door_z;
      if (type == "extinguisher") {
        const double h = n["height"] ? n["height"].as<double>() : 0.4;
        z = (n["z"] ? n["z"].as<double>() : 0.8) + 0.5 * h;
      }
      l.position = Eigen::Vector3d(n["position"][0].as<double>(), n["position"][1].as<double>(), z);
      l.covariance.setZero();
      out.push_back(l);
      if (type == "door" && door_corners) {
        // The two top corners of the leaf (the features node's door corners), class DOOR_CORNER.
        const double yaw = n["yaw"] ? n["yaw"].as<double>() : 0.0;
        const double w = n["width"] ? n["width"].as<double>() : 1.0;
        const double h = n["height"] ? n["height"].as<double>() : 2.0;
        const Eigen::Vector2d along(-std::sin(yaw), std::cos(yaw));
        for (double side : {-0.5, 0.5}) {
          MapLandmark c = l;
          c.id = id++;
          c.landmark_class = kClassDoorCorner;
          c.position.head<2>() += side * w * along;
          c.position(2) = h;
          out.push_back(c);
        }
      }
    }
    if (start && !robot.empty()) {
      const YAML::Node s = root["starts"] ? root["starts"][robot] : YAML::Node();
      if (!s || !s.IsSequence() || s.size() != 3) {
        if (error) *error = "world file '" + path + "': no start pose for '" + robot + "'";
        return false;
      }
      *start = Eigen::Vector3d(s[0].as<double>(), s[1].as<double>(), s[2].as<double>());
    }
    *landmarks = std::move(out);
  } catch (const std::exception& e) {
    if (error) *error = "world file '" + path + "': " + e.what();
    return false;
  }
  return true;
}

MapErrors compareMaps(const std::vector<MapLandmark>& estimate,
                      const std::vector<MapLandmark>& truth, bool use_ids, double max_dist) {
  MapErrors e;
  std::map<uint32_t, int> hits;
  double se = 0, tr = 0;
  for (const auto& est : estimate) {
    const MapLandmark* best = nullptr;
    double bd = max_dist;
    for (const auto& t : truth) {
      if (use_ids) {
        if (t.id == est.id) {
          best = &t;
          bd = (t.position - est.position).norm();
          break;
        }
        continue;
      }
      if (t.landmark_class != est.landmark_class) continue;
      const double d = (t.position - est.position).norm();
      if (d < bd) {
        bd = d;
        best = &t;
      }
    }
    if (!best) {
      ++e.unmatched;
      continue;
    }
    if (hits[best->id]++ > 0) ++e.duplicates;
    ++e.matched;
    se += bd * bd;
    tr += est.covariance.trace();
  }
  if (e.matched) {
    e.landmark_rmse = std::sqrt(se / e.matched);
    e.mean_trace_cov = tr / e.matched;
  }
  return e;
}

}  // namespace slam
}  // namespace coop_mapping
