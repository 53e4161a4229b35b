// Table 7.2 analogue: see feature_stability.h.
#include "coop_mapping/strategy_sim/feature_stability.h"

#include <chrono>
#include <cmath>

#include "coop_mapping/features/evaluation.h"
#include "coop_mapping/features/extractor.h"
#include "coop_mapping/sim/renderer.h"
#include "coop_mapping/sim/world.h"
#include "coop_mapping/strategy_sim/simulator.h"

namespace coop_mapping {
namespace strategy_sim {

namespace {

struct Capture {
  double x, y, yaw;
};

using features::bumblebeeOpticalAt;
using features::rectIou;

bool sees(const sim::World& w, double x, double y, const sim::Landmark& lm, double range) {
  const double dx = lm.position.x() - x, dy = lm.position.y() - y;
  const double d = std::hypot(dx, dy);
  if (d > range || d < 0.3) return false;
  // in front of its face and not behind a wall (the feature sits on the wall face)
  if (std::cos(lm.yaw) * -dx + std::sin(lm.yaw) * -dy <= 0.0) return false;
  return w.castRay(x, y, std::atan2(dy, dx), d + 0.5) >= d - 0.3;
}

StabilityRow score(const sim::World& w, const features::StereoFeatureExtractor& ex,
                   const std::vector<Capture>& stops, int views, const std::string& name,
                   const std::string& description, double range, uint32_t seed) {
  StabilityRow row;
  row.experiment = name;
  row.description = description;
  row.positions = static_cast<int>(stops.size());
  const auto& lms = w.landmarks();
  std::vector<int> state(lms.size(), -1);  // -1 not to find, 0 out of view, 1 appeared, 2 correct
  for (size_t j = 0; j < lms.size(); ++j) {
    if (lms[j].isDistractor()) continue;
    for (const auto& s : stops)
      if (sees(w, s.x, s.y, lms[j], range)) {
        state[j] = 0;
        break;
      }
  }
  const sim::CameraIntrinsics K = sim::CameraIntrinsics::centred(640, 480, 500.0);
  features::StereoCamera cam;
  cam.fx = K.fx;
  cam.fy = K.fy;
  cam.cx = K.cx;
  cam.cy = K.cy;
  cam.baseline = 0.12;
  cam.width = K.width;
  cam.height = K.height;
  sim::StereoRig rig(w, K, cam.baseline);
  double ms = 0.0;
  for (const auto& s : stops) {
    for (int v = 0; v < views; ++v) {
      const double yaw = s.yaw + 2.0 * M_PI * v / views;
      sim::RenderOptions opt;
      opt.noise_seed = seed * 7919u + static_cast<uint32_t>(row.captures);
      opt.ground_truth = true;
      sim::RenderOutput L, R;
      rig.renderPair(bumblebeeOpticalAt(s.x, s.y, yaw), opt, nullptr, &L, &R);
      const auto t0 = std::chrono::steady_clock::now();
      const features::ExtractionResult res = ex.process(L.image, R.image, cam);
      ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      ++row.captures;
      for (const auto& t : L.landmarks) {
        if (t.landmark_id < 0 || t.landmark_id >= static_cast<int>(lms.size())) continue;
        if (state[t.landmark_id] == 0 && t.in_front && t.pixels > 0) state[t.landmark_id] = 1;
      }
      for (const auto& f : res.features) {
        const std::string cls = features::className(f.cls);
        int best = -1;
        double best_iou = 0.0;
        for (const auto& t : L.landmarks) {
          if (t.bbox.area() == 0) continue;
          const double v2 = rectIou(f.left.region.bbox, t.bbox);
          if (v2 > best_iou) {
            best_iou = v2;
            best = t.landmark_id;
          }
        }
        const bool ok =
            best >= 0 && best_iou >= 0.3 && !lms[best].isDistractor() &&
            cls == (lms[best].type == sim::LandmarkType::DOOR ? "door" : "extinguisher");
        if (!ok) {
          ++row.false_detections;
          continue;
        }
        if (state[best] >= 0) state[best] = 2;
      }
    }
  }
  for (int s : state) {
    if (s < 0) continue;
    ++row.features;
    row.correct += s == 2;
    row.occlusion += s == 1;
    row.out_of_view += s == 0;
  }
  row.ms_per_pair = row.captures ? ms / row.captures : 0.0;
  return row;
}

}  // namespace

bool runStability(const StabilityConfig& c, std::vector<StabilityRow>* rows, std::string* error) {
  if (!features::parseSegmentation(c.segmentation)) {
    if (error)
      *error = "unknown segmentation '" + c.segmentation + "' (region_growing | mean_shift)";
    return false;
  }
  if (!(c.stop_spacing_m > 0.0) || !(c.view_distance_m > 0.5) || c.sweep_captures < 1 ||
      !(c.range_m > 0.0)) {
    if (error) *error = "bad stop spacing / view distance / sweep captures / range";
    return false;
  }
  std::string err;
  auto w = sim::World::load(c.world, &err);
  if (!w) {
    if (error) *error = "bad world: " + err;
    return false;
  }
  // The single master's exploration on this world (coop_sim): its path (A) and stops (C).
  SimConfig sc;
  sc.world = c.world;
  sc.master_strategy = "single";
  sc.masters = 1;
  sc.seed = c.seed;
  SimResult sr;
  if (!simulate(*w, sc, &sr, &err)) {
    if (error) *error = err;
    return false;
  }
  const auto& path = sr.robots.at(0).path;
  std::vector<Capture> a, b, stops;
  double since = c.stop_spacing_m;  // capture at the start point too
  for (size_t i = 1; i < path.size(); ++i) {
    const double dx = path[i].first - path[i - 1].first, dy = path[i].second - path[i - 1].second;
    since += std::hypot(dx, dy);
    if (since >= c.stop_spacing_m - 1e-9 && std::hypot(dx, dy) > 1e-9) {
      a.push_back(Capture{path[i].first, path[i].second, std::atan2(dy, dx)});
      since = 0.0;
    }
  }
  for (const auto& s : sr.robots.at(0).stops) stops.push_back(Capture{s[0], s[1], s[2]});
  for (const auto& lm : w->landmarks()) {
    if (lm.isDistractor()) continue;
    const double x = lm.position.x() + c.view_distance_m * std::cos(lm.yaw);
    const double y = lm.position.y() + c.view_distance_m * std::sin(lm.yaw);
    double d = c.view_distance_m;
    double px = x, py = y;
    while (d > 1.5 && !w->isFreeDisc(px, py, 0.4)) {  // a narrow corridor: come closer
      d -= 0.25;
      px = lm.position.x() + d * std::cos(lm.yaw);
      py = lm.position.y() + d * std::sin(lm.yaw);
    }
    if (w->isFreeDisc(px, py, 0.4)) b.push_back(Capture{px, py, lm.yaw + M_PI});
  }
  features::FeatureConfig fc = features::FeatureConfig::defaults();
  fc.segmentation = *features::parseSegmentation(c.segmentation);  // checked above
  const features::StereoFeatureExtractor ex(fc);
  rows->clear();
  rows->push_back(
      score(*w, ex, a, 1, "A", "along the corridor, a front view every 5 m", c.range_m, c.seed));
  rows->push_back(score(*w, ex, b, 1, "B",
                        "directed to good view points (4 m in front of each feature)", c.range_m,
                        c.seed));
  rows->push_back(score(*w, ex, stops, c.sweep_captures, "C",
                        "exploration strategy: 4-view sweep at every stop", c.range_m, c.seed));
  return true;
}

}  // namespace strategy_sim
}  // namespace coop_mapping
