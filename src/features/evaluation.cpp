#include "coop_mapping/features/evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "coop_mapping/sim/renderer.h"
#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace features {

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Eigen::Isometry3d bumblebeeOpticalAt(double x, double y, double yaw) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(std::sin(yaw), -std::cos(yaw), 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(x, y, 1.1);  // Bumblebee height (odete2_master.urdf)
  return T;
}

double rectIou(const cv::Rect& a, const cv::Rect& b) {
  const double i = (a & b).area();
  const double u = a.area() + b.area() - i;
  return u > 0 ? i / u : 0;
}

Eigen::Vector3d apparentDoorCorner(const sim::Landmark& door, int k, const Eigen::Vector3d& eye) {
  const auto corners = door.corners();
  const Eigen::Vector3d leaf = corners[k];
  const Eigen::Vector2d a = door.alongWall();
  const Eigen::Vector2d n(std::cos(door.yaw), std::sin(door.yaw));
  const double s_edge = k == 2 ? 0.5 * door.width : -0.5 * door.width;
  const Eigen::Vector2d c = eye.head<2>();
  const double s_eye = (c - door.position).dot(a);
  if (s_edge * (s_eye - s_edge) <= 0) return leaf;  // the leaf's edge is in view
  // The opening edge W on the wall face; the column plane through W meets the leaf's top
  // edge (the line position - n depth + a s at the leaf's top) at Lp; the image row of the
  // corner is Lp's, its disparity W's: the point of the edge at height
  // eye_z + (z_top - eye_z) |W - c| / |Lp - c|.
  const Eigen::Vector2d w = door.position + a * s_edge;
  const Eigen::Vector2d l0 = door.position - n * door.depth;
  const Eigen::Vector2d d = w - c;
  // c + t d = l0 + s a  ->  t from the 2x2 system.
  const double den = d.x() * (-a.y()) - d.y() * (-a.x());
  if (std::abs(den) < 1e-12) return leaf;
  const Eigen::Vector2d r = l0 - c;
  const double t = (r.x() * (-a.y()) - r.y() * (-a.x())) / den;
  if (!(t > 0)) return leaf;
  const double z_top = leaf.z();
  return Eigen::Vector3d(w.x(), w.y(), eye.z() + (z_top - eye.z()) / t);
}

namespace {

// Ground truth of one landmark in a pair: its class and whether a detection is expected.
struct GT {
  const sim::LandmarkTruth* t;
  std::string cls;
  bool eligible;
  bool matched = false;
};

bool loadWorlds(const EvaluationConfig& cfg, std::vector<sim::World>* worlds, std::string* error) {
  std::vector<std::string> names = cfg.worlds.empty() ? sim::World::builtinNames() : cfg.worlds;
  for (const std::string& n : names) {
    std::string err;
    auto w = sim::World::load(n, &err);
    if (!w) {
      if (error) *error = err;
      return false;
    }
    worlds->push_back(std::move(*w));
  }
  if (worlds->empty()) {
    if (error) *error = "no worlds";
    return false;
  }
  return true;
}

StereoCamera stereoCameraOf(const sim::CameraIntrinsics& K, double baseline) {
  StereoCamera cam;
  cam.fx = K.fx;
  cam.fy = K.fy;
  cam.cx = K.cx;
  cam.cy = K.cy;
  cam.baseline = baseline;
  cam.width = K.width;
  cam.height = K.height;
  return cam;
}

// A camera pose in front of a random landmark, 2-9 m away, looking at it (or away,
// for the out-of-view cases), in free space.
bool drawPose(const sim::World& w, const EvaluationConfig& cfg, std::mt19937* rng_state,
              std::uniform_real_distribution<double>* uniform, Eigen::Isometry3d* pose) {
  std::mt19937& rng = *rng_state;
  std::uniform_real_distribution<double>& U = *uniform;
  const std::vector<sim::Landmark>& lms = w.landmarks();
  for (int attempt = 0; attempt < 200; ++attempt) {
    const sim::Landmark& t = lms[static_cast<size_t>(U(rng) * lms.size()) % lms.size()];
    const Eigen::Vector3d c = t.centre();
    const double dist = 2.0 + 7.0 * U(rng);
    const double off = (U(rng) - 0.5) * 2.0 * 1.0;  // up to +-57 deg off the normal
    const double a = t.yaw + off;
    const double x = c.x() + dist * std::cos(a), y = c.y() + dist * std::sin(a);
    if (!w.isFreeDisc(x, y, 0.4)) continue;
    double yaw = std::atan2(c.y() - y, c.x() - x) + (U(rng) - 0.5) * 0.5;
    if (U(rng) < cfg.out_of_view_fraction) yaw += (U(rng) < 0.5 ? -1 : 1) * (0.5 + 0.4 * U(rng));
    *pose = bumblebeeOpticalAt(x, y, yaw);
    return true;
  }
  return false;
}

// Occluder: a grey pillar between the camera and a point 3-6 m ahead.
std::vector<sim::Primitive> drawOccluder(const sim::World& w, const EvaluationConfig& cfg,
                                         const Eigen::Isometry3d& pose, std::mt19937* rng_state,
                                         std::uniform_real_distribution<double>* uniform) {
  std::mt19937& rng = *rng_state;
  std::uniform_real_distribution<double>& U = *uniform;
  std::vector<sim::Primitive> extra;
  if (U(rng) < cfg.occluder_fraction) {
    const Eigen::Vector3d fwd = pose.linear().col(2);
    const Eigen::Vector3d right = pose.linear().col(0);
    const double d = 1.5 + 2.0 * U(rng), s = (U(rng) - 0.5) * 1.5;
    sim::Primitive p;
    p.kind = sim::Primitive::BOX;
    p.centre = (pose.translation() + d * fwd + s * right).head<2>();
    p.half_x = p.half_y = 0.15 + 0.15 * U(rng);
    p.z0 = 0;
    p.z1 = 2.2;
    p.material = sim::Material::ROBOT_BODY;
    p.colour = sim::Rgb{120, 120, 120};
    if (w.isFreeDisc(p.centre.x(), p.centre.y(), p.half_x * 1.5)) extra.push_back(p);
  }
  return extra;
}

void writePair(const EvaluationConfig& cfg, int i, const sim::World& w,
               const sim::RenderOptions& opt, const sim::RenderOutput& L,
               const sim::RenderOutput& R) {
  char name[64];
  std::snprintf(name, sizeof(name), "/pair_%04d", i);
  cv::imwrite(cfg.output_dir + name + "_left.png", L.image);
  cv::imwrite(cfg.output_dir + name + "_right.png", R.image);
  std::ofstream f(cfg.output_dir + name + "_truth.yaml");
  f << "world: " << w.name() << "\nnight: " << (opt.night ? "true" : "false") << "\nlandmarks:\n";
  for (const auto& t : L.landmarks)
    f << "  - {id: " << t.landmark_id << ", type: " << sim::landmarkTypeName(t.type)
      << ", visible: " << t.visible_fraction << ", centre_camera: [" << t.centre_camera.x() << ", "
      << t.centre_camera.y() << ", " << t.centre_camera.z() << "]}\n";
}

// Ground truth of this pair.
std::vector<GT> pairTruths(const EvaluationConfig& cfg, const sim::RenderOutput& L,
                           const sim::RenderOutput& R) {
  std::vector<GT> gts;
  for (const sim::LandmarkTruth& t : L.landmarks) {
    double vis_r = 0;
    for (const sim::LandmarkTruth& r : R.landmarks)
      if (r.landmark_id == t.landmark_id) vis_r = r.visible_fraction;
    const std::string cls = t.type == sim::LandmarkType::DOOR           ? "door"
                            : t.type == sim::LandmarkType::EXTINGUISHER ? "extinguisher"
                                                                        : "distractor";
    const double range = t.centre_camera.norm();
    const bool eligible = cls != "distractor" && t.in_front && range >= cfg.min_range &&
                          range <= cfg.max_range &&
                          std::min(t.visible_fraction, vis_r) >= cfg.min_visible;
    gts.push_back({&t, cls, eligible});
  }
  return gts;
}

// The DOOR_CORNER landmarks are the upper leaf corners (Landmark::corners(): 2 =
// top-right, 3 = top-left seen from the front), in the left optical frame: the
// mapped point Corner::point against them; the corner the images show
// (Corner::seen, before the recess model) against apparentDoorCorner().
void scoreDoorCorners(const StereoFeature& f, const sim::Landmark& door,
                      const Eigen::Isometry3d& pose, const Eigen::Isometry3d& cam_T_world,
                      EvaluationResult* out) {
  const auto corners = door.corners();
  for (const Corner& c : f.corners) {
    double e = 1e9;
    int kk = 2;
    for (int k : {2, 3}) {
      const double ek = (c.point - cam_T_world * corners[k]).norm();
      if (ek < e) {
        e = ek;
        kk = k;
      }
    }
    if (e > 0.5) continue;  // not one of the two upper corners
    const double ev =
        (c.seen - cam_T_world * apparentDoorCorner(door, kk, pose.translation())).norm();
    out->corner_errors.push_back(e);
    out->visible_corner_errors.push_back(ev);
    const double z = c.point.norm();
    if (z >= 4.5 && z <= 5.5) {
      out->corner_errors_5m.push_back(e);
      out->visible_corner_errors_5m.push_back(ev);
    }
  }
}

// One detection against the truths of its pair: true or false positive, centre and corner
// errors.
void scoreFeature(const StereoFeature& f, const sim::World& w, const Eigen::Isometry3d& pose,
                  const Eigen::Isometry3d& cam_T_world, std::vector<GT>* gts,
                  EvaluationResult* out) {
  const std::string cls = className(f.cls);
  ClassScore& cs = out->classes[cls];
  GT* best = nullptr;
  double best_iou = 0;
  for (GT& g : *gts) {
    if (g.t->bbox.area() == 0) continue;
    const double v = rectIou(f.left.region.bbox, g.t->bbox);
    if (v > best_iou) {
      best_iou = v;
      best = &g;
    }
  }
  if (!best || best_iou < 0.3 || best->cls != cls) {
    ++cs.false_positives;  // nothing there, a distractor, or the wrong class
    ++out->all.false_positives;
    return;
  }
  if (best->matched || !best->eligible) return;  // duplicates / don't-care truths
  best->matched = true;
  ++cs.true_positives;
  ++out->all.true_positives;
  const double err = (f.point - best->t->centre_camera).norm();
  cs.centre_errors.push_back(err);
  out->all.centre_errors.push_back(err);
  if (f.cls == FeatureClass::DOOR) {
    scoreDoorCorners(f, w.landmarks()[best->t->landmark_id], pose, cam_T_world, out);
  }
}

// A missed truth: where it was and why the extractor dropped it.
Miss missOf(const GT& g, int i, const sim::World& w, const sim::RenderOptions& opt,
            const Eigen::Isometry3d& pose, const sim::RenderOutput& R,
            const ExtractionResult& res) {
  Miss m;
  m.pair = i;
  m.world = w.name();
  m.cls = g.cls;
  m.range = g.t->centre_camera.norm();
  m.night = opt.night;
  const sim::Landmark& lm = w.landmarks()[static_cast<size_t>(g.t->landmark_id)];
  const Eigen::Vector3d to_cam = pose.translation() - lm.centre();
  m.view_angle = std::acos(
      std::max(-1.0, std::min(1.0, (std::cos(lm.yaw) * to_cam.x() + std::sin(lm.yaw) * to_cam.y()) /
                                       std::max(1e-9, to_cam.head<2>().norm()))));
  m.visible = g.t->visible_fraction;
  for (const sim::LandmarkTruth& r : R.landmarks)
    if (r.landmark_id == g.t->landmark_id) m.visible = std::min(m.visible, r.visible_fraction);
  m.reason = "no_region";
  double best = 0.3;
  for (const RejectedFeature& rf : res.rejected) {
    const double v = rectIou(rf.bbox, g.t->bbox);
    if (v > best) {
      best = v;
      m.reason = rejectionName(rf.reason);
      m.width = rf.width;
      m.height = rf.height;
    }
  }
  if (m.reason == "no_region") {
    for (const Hypothesis& h : res.left_hypotheses)
      if (rectIou(h.region.bbox, g.t->bbox) > 0.05) m.reason = "region_bbox_mismatch";
  }
  return m;
}

}  // namespace

bool evaluate(const StereoFeatureExtractor& extractor, const EvaluationConfig& cfg,
              EvaluationResult* out, std::string* error) {
  std::vector<sim::World> worlds;
  if (!loadWorlds(cfg, &worlds, error)) return false;
  const sim::CameraIntrinsics K = sim::CameraIntrinsics::centred(640, 480, 500.0);
  const double baseline = 0.12;
  const StereoCamera cam = stereoCameraOf(K, baseline);
  *out = EvaluationResult();
  double total_ms = 0;
  std::mt19937 rng(cfg.seed);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < cfg.pairs; ++i) {
    const sim::World& w = worlds[i % worlds.size()];
    if (w.landmarks().empty()) continue;
    Eigen::Isometry3d pose;
    if (!drawPose(w, cfg, &rng, &U, &pose)) continue;
    const std::vector<sim::Primitive> extra = drawOccluder(w, cfg, pose, &rng, &U);
    sim::RenderOptions opt;
    opt.night = U(rng) < cfg.night_fraction;
    opt.noise_seed = cfg.seed * 7919u + static_cast<uint32_t>(i);
    opt.ground_truth = true;
    sim::StereoRig rig(w, K, baseline);
    sim::RenderOutput L, R;
    rig.renderPair(pose, opt, extra.empty() ? nullptr : &extra, &L, &R);
    const auto t0 = std::chrono::steady_clock::now();
    const ExtractionResult res = extractor.process(L.image, R.image, cam);
    total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++out->pairs;
    if (!cfg.output_dir.empty()) writePair(cfg, i, w, opt, L, R);
    std::vector<GT> gts = pairTruths(cfg, L, R);
    const Eigen::Isometry3d cam_T_world = pose.inverse();
    for (const StereoFeature& f : res.features) scoreFeature(f, w, pose, cam_T_world, &gts, out);
    for (const GT& g : gts) {
      if (!g.eligible || g.matched) continue;
      ++out->classes[g.cls].false_negatives;
      ++out->all.false_negatives;
      out->misses.push_back(missOf(g, i, w, opt, pose, R, res));
    }
  }
  out->ms_per_pair = out->pairs > 0 ? total_ms / out->pairs : 0;
  return true;
}

}  // namespace features
}  // namespace coop_mapping
