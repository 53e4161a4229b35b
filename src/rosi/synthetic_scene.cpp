// Ray-cast scene for RoSi ground truth; see synthetic_scene.h.
#include "coop_mapping/rosi/synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace coop_mapping {
namespace rosi {
namespace {

// Slab test in the box frame; returns the first t > eps (the exit when starting inside).
bool hitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& half,
            double* t) {
  double t0 = -std::numeric_limits<double>::infinity();
  double t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < -half[a] || o[a] > half[a]) return false;
      continue;
    }
    double ta = (-half[a] - o[a]) / d[a], tb = (half[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  constexpr double kEps = 1e-6;
  if (t0 > kEps) {
    *t = t0;
    return true;
  }
  if (t1 > kEps) {
    *t = t1;
    return true;
  }
  return false;
}

bool hitCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& base,
                 double radius, double height, double* t) {
  const double ox = o.x() - base.x(), oy = o.y() - base.y();
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a < 1e-12) return false;
  const double b = 2.0 * (ox * d.x() + oy * d.y());
  const double c = ox * ox + oy * oy - radius * radius;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  for (double tt : {(-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)}) {
    if (tt <= 1e-6) continue;
    const double z = o.z() + tt * d.z() - base.z();
    if (z >= 0.0 && z <= height) {
      *t = tt;
      return true;
    }
  }
  return false;
}

}  // namespace

void SyntheticScene::addBox(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size,
                            const cv::Vec3b& bgr, float remission) {
  Object o;
  o.pose = pose;
  o.half = 0.5 * size;
  o.bgr = bgr;
  o.remission = remission;
  objects_.push_back(o);
}

void SyntheticScene::addCylinder(const Eigen::Vector3d& base, double radius, double height,
                                 const cv::Vec3b& bgr, float remission) {
  Object o;
  o.cylinder = true;
  o.base = base;
  o.radius = radius;
  o.height = height;
  o.bgr = bgr;
  o.remission = remission;
  objects_.push_back(o);
}

void SyntheticScene::addRoom(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                             const cv::Vec3b& bgr, float remission) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = 0.5 * (min + max);
  addBox(pose, max - min, bgr, remission);  // rays from inside hit the box from within
}

void SyntheticScene::addDoor(const Eigen::Vector3d& face_centre, double yaw, double width,
                             double height, const cv::Vec3b& bgr, float remission) {
  constexpr double kDepth = 0.04;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = face_centre - pose.linear() * Eigen::Vector3d(0.5 * kDepth, 0.0, 0.0);
  addBox(pose, Eigen::Vector3d(kDepth, width, height), bgr, remission);
}

int SyntheticScene::raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t,
                            double* t_out) const {
  int best = -1;
  double best_t = max_t;
  for (size_t k = 0; k < objects_.size(); ++k) {
    const Object& ob = objects_[k];
    double t = 0.0;
    bool hit;
    if (ob.cylinder) {
      hit = hitCylinder(o, d, ob.base, ob.radius, ob.height, &t);
    } else {
      const Eigen::Isometry3d inv = ob.pose.inverse();
      hit = hitBox(inv * o, inv.linear() * d, ob.half, &t);
    }
    if (hit && t < best_t) best_t = t, best = static_cast<int>(k);
  }
  if (best >= 0) *t_out = best_t;
  return best;
}

std::vector<LineData> SyntheticScene::scan(const ScanSpec& spec) const {
  std::vector<LineData> lines;
  const int n = spec.points_per_line;
  const double inc = spec.cone / (n - 1);
  std::mt19937 rng(spec.seed);
  std::normal_distribution<double> noise(0.0, spec.noise_sigma > 0.0 ? spec.noise_sigma : 1.0);
  const int count = spec.lines();
  for (int L = 0; L < count; ++L) {
    LineData l;
    l.scan_id = spec.scan_id;
    l.line_index = static_cast<uint32_t>(L);
    l.stamp = L / spec.line_rate;
    l.rotation_angle = spec.start_angle + spec.rotation_speed * L / spec.line_rate;
    l.rotation_speed = spec.rotation_speed;
    l.line_duration = spec.line_duration;
    l.angle_min = static_cast<float>(-0.5 * spec.cone);
    l.angle_increment = static_cast<float>(inc);
    l.range_max = static_cast<float>(spec.range_max);
    l.ranges.resize(n);
    l.intensities.resize(n);
    for (int i = 0; i < n; ++i) {
      const double alpha = static_cast<double>(l.angle_min) + i * static_cast<double>(inc);
      const double beta = rotationAngleAt(l, i);
      double t = 0.0;
      const int hit =
          raycast(Eigen::Vector3d::Zero(), rosiDirection(alpha, beta), spec.range_max, &t);
      if (hit < 0) {
        l.ranges[i] = static_cast<float>(spec.range_max);
        l.intensities[i] = 0.0f;
        continue;
      }
      if (spec.noise_sigma > 0.0) t += noise(rng);
      t += spec.range_bias;
      l.ranges[i] = static_cast<float>(t);
      l.intensities[i] = objects_[hit].remission;
    }
    lines.push_back(std::move(l));
  }
  return lines;
}

cv::Mat SyntheticScene::render(const CameraModel& cam) const {
  cv::Mat img(cam.height, cam.width, CV_8UC3, cv::Scalar(0, 0, 0));
  const Eigen::Isometry3d rosi_from_cam = cam.camera_from_rosi.inverse();
  const Eigen::Vector3d o = rosi_from_cam.translation();
  for (int v = 0; v < cam.height; ++v) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(v);
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d d = rosi_from_cam.linear() * cam.pixelRay(u + 0.5, v + 0.5);
      double t = 0.0;
      const int hit = raycast(o, d, 1e3, &t);
      if (hit >= 0) row[u] = objects_[hit].bgr;
    }
  }
  return img;
}

CameraModel makeRosiCamera(int width, int height, double hfov, const Eigen::Vector3d& offset) {
  CameraModel cam;
  cam.width = width;
  cam.height = height;
  const double f = 0.5 * width / std::tan(0.5 * hfov);
  cam.K << f, 0.0, 0.5 * width, 0.0, f, 0.5 * height, 0.0, 0.0, 1.0;
  // Optical frame (z forward, x right, y down) relative to rosi (x forward, y left, z up).
  Eigen::Matrix3d rosi_R_cam;
  rosi_R_cam << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d rosi_from_cam = Eigen::Isometry3d::Identity();
  rosi_from_cam.linear() = rosi_R_cam;
  rosi_from_cam.translation() = offset;
  cam.camera_from_rosi = rosi_from_cam.inverse();
  return cam;
}

}  // namespace rosi
}  // namespace coop_mapping
