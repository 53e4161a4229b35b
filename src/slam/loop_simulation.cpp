#include "coop_mapping/slam/loop_simulation.h"

#include <cmath>
#include <map>
#include <random>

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
  auto rect = [this](double x0, double y0, double x1, double y1) {
    walls_.push_back({{x0, y0}, {x1, y0}});
    walls_.push_back({{x1, y0}, {x1, y1}});
    walls_.push_back({{x1, y1}, {x0, y1}});
    walls_.push_back({{x0, y1}, {x0, y0}});
  };
  rect(0, 0, L, W);          // outer walls
  rect(w, w, L - w, W - w);  // the central block (offices) the corridor loops around
  if (!landmarks_.empty()) return;
  std::mt19937 rng(config_.seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), height(0.5, 1.8);
  std::uniform_int_distribution<int> cls(1, 3);
  const double off = 0.02;  // landmarks sit 2 cm in front of their wall
  uint32_t id = 1;
  // Each wall face that borders the corridor: start, end (xy), and inward normal.
  struct Face { Eigen::Vector2d a, b, n; };
  const std::vector<Face> faces = {
      {{0.5, 0}, {L - 0.5, 0}, {0, 1}},             // outer bottom
      {{L, 0.5}, {L, W - 0.5}, {-1, 0}},            // outer right
      {{L - 0.5, W}, {0.5, W}, {0, -1}},            // outer top
      {{0, W - 0.5}, {0, 0.5}, {1, 0}},             // outer left
      {{w, w}, {L - w, w}, {0, -1}},                // block bottom
      {{L - w, w}, {L - w, W - w}, {1, 0}},         // block right
      {{L - w, W - w}, {w, W - w}, {0, 1}},         // block top
      {{w, W - w}, {w, w}, {-1, 0}},                // block left
  };
  for (const auto& f : faces) {
    const double len = (f.b - f.a).norm();
    const Eigen::Vector2d dir = (f.b - f.a) / len;
    for (double s = 0.5 * config_.landmark_spacing; s < len; s += config_.landmark_spacing) {
      const double ss = std::min(len, std::max(0.0, s + jitter(rng)));
      const Eigen::Vector2d p = f.a + ss * dir + off * f.n;
      MapLandmark l;
      l.id = id++;
      l.landmark_class = static_cast<uint8_t>(cls(rng));
      l.position = Eigen::Vector3d(p.x(), p.y(), height(rng));
      l.covariance.setZero();
      landmarks_.push_back(l);
    }
  }
}

Eigen::Vector3d LoopSimulation::startPose() const {
  const double c = 0.5 * config_.corridor_width;
  return Eigen::Vector3d(std::min(5.0, 0.5 * config_.length), c, 0.0);
}

bool LoopSimulation::lineOfSight(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  for (const auto& w : walls_)
    if (segmentsIntersect(a, b, w.first, w.second)) return false;
  return true;
}

std::vector<SimStep> LoopSimulation::run() const {
  const LoopSimConfig& c = config_;
  const double h = 0.5 * c.corridor_width;
  const Eigen::Vector3d start = startPose();
  const std::vector<Eigen::Vector2d> waypoints = {
      {c.length - h, h}, {c.length - h, c.width - h}, {h, c.width - h}, {h, h}, start.head<2>()};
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
        if (!lineOfSight(cam.head<2>(), l.position.head<2>())) continue;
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
