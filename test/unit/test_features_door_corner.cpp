// The DOOR_CORNER landmark (thesis 6.4.3) on the simulator's renders: the upper corner of the
// recessed door leaf, a fixed 3D point whatever the view. The leaf lies 4 cm behind the wall
// face; seen from beside the door, the opening's edge on the wall face hides the leaf's edge
// on that side, so the corner the images show lies up to 4 cm in front of the leaf's corner
// and moves with the view point. doorCorners() corrects it with the recess prior (leafCorner).
#include <gtest/gtest.h>

#include <cmath>

#include "coop_mapping/features/classification.h"
#include "coop_mapping/features/evaluation.h"
#include "coop_mapping/features/extractor.h"
#include "coop_mapping/sim/renderer.h"
#include "coop_mapping/sim/world.h"
#include "coop_test/sim_plans.h"

using namespace coop_mapping::features;
namespace sim = coop_mapping::sim;

namespace {

/// The 20 x 10 m box with one door of the built-in worlds (blue leaf 1 x 2 m, 4 cm recess,
/// light frame) on the wall x = 19.8, facing -x, centred at y = 5.
sim::World oneDoorWorld() {
  sim::World w = sim::World::fromGrid(coop_test::box20(), 2.8);
  std::string err;
  const auto corridor = sim::World::load("corridor_30x10", &err);
  EXPECT_TRUE(corridor) << err;
  sim::Landmark door = corridor->landmarks().at(0);
  EXPECT_EQ(door.type, sim::LandmarkType::DOOR);
  door.position = Eigen::Vector2d(19.8, 5.0);
  door.yaw = M_PI;
  EXPECT_TRUE(w.addLandmark(door, &err)) << err;
  return w;
}

StereoCamera bumblebee() {
  StereoCamera c;  // f = 500 px, B = 0.12 m, 640x480, centred: sim::CameraIntrinsics::centred
  return c;
}

struct View {
  ExtractionResult res;
  Eigen::Isometry3d pose;  ///< left optical frame in the world
};

/// The pair seen from `range` m in front of the door's bottom centre on the wall face,
/// `angle` off its normal (positive: towards the door's right seen from the front), looking
/// at it.
View viewAt(const sim::World& w, double range, double angle) {
  const sim::Landmark& d = w.landmarks().at(0);
  const Eigen::Vector2d n(std::cos(d.yaw), std::sin(d.yaw));
  const Eigen::Vector2d a = d.alongWall();
  const Eigen::Vector2d c = d.position + range * (std::cos(angle) * n + std::sin(angle) * a);
  const double yaw = std::atan2(d.position.y() - c.y(), d.position.x() - c.x());
  View v;
  v.pose = bumblebeeOpticalAt(c.x(), c.y(), yaw);
  const sim::StereoRig rig(w, sim::CameraIntrinsics::centred(640, 480, 500.0), 0.12);
  sim::RenderOptions opt;
  opt.noise_seed = 7;
  sim::RenderOutput L, R;
  rig.renderPair(v.pose, opt, nullptr, &L, &R);
  v.res = StereoFeatureExtractor().process(L.image, R.image, bumblebee());
  return v;
}

}  // namespace

// At 5 m from -50 to +50 deg off the door's normal the corners found lie on the leaf's
// corners (Landmark::corners(), the ground truth of the map): median within the issue's
// 2 cm, each within 4 cm (0.1 px of disparity is 4 cm at 5 m: f B / Z^2 = 2.4 px/m). On
// the side where the opening hides the leaf's edge the corner the images show lies the
// recess in front of it (apparentDoorCorner), and the recess model takes it back.
TEST(FeaturesDoorCorner, LeafCornerWithin2cmAt5mFromSeveralAngles) {
  const sim::World w = oneDoorWorld();
  const sim::Landmark& door = w.landmarks().at(0);
  const auto truth = door.corners();  // 2 = top-right, 3 = top-left seen from the front
  std::vector<double> errors, seen_errors, near_seen_to_leaf, near_errors;
  for (double deg : {-50.0, -35.0, -20.0, 0.0, 20.0, 35.0, 50.0}) {
    const View v = viewAt(w, 5.0, deg * M_PI / 180);
    ASSERT_EQ(v.res.features.size(), 1u) << deg << " deg";
    const StereoFeature& f = v.res.features[0];
    EXPECT_EQ(f.cls, FeatureClass::DOOR);
    EXPECT_GE(f.corners.size(), std::fabs(deg) > 40 ? 1u : 2u) << deg << " deg";
    for (const Corner& c : f.corners) {
      const Eigen::Vector3d pw = v.pose * c.point;
      const int k = (pw - truth[2]).norm() < (pw - truth[3]).norm() ? 2 : 3;
      const double err = (pw - truth[k]).norm();
      EXPECT_LT(err, 0.04) << deg << " deg, corner " << k << ": " << pw.transpose() << " vs "
                           << truth[k].transpose();
      errors.push_back(err);
      const Eigen::Vector3d seen_w = v.pose * c.seen;
      const Eigen::Vector3d apparent = apparentDoorCorner(door, k, v.pose.translation());
      seen_errors.push_back((seen_w - apparent).norm());
      if ((apparent - truth[k]).norm() > 0.03) {  // this edge hidden by the opening's
        near_seen_to_leaf.push_back((seen_w - truth[k]).norm());
        near_errors.push_back(err);
      }
    }
  }
  ASSERT_GE(errors.size(), 12u);
  EXPECT_LT(median(errors), 0.02);
  EXPECT_LT(median(seen_errors), 0.02);  // the image corners themselves
  // Each oblique view (+-20..50 deg) has one hidden leaf edge: seen ~4 cm in front of the
  // leaf's corner, mapped onto it.
  ASSERT_GE(near_errors.size(), 4u);
  EXPECT_GT(median(near_seen_to_leaf), 0.03);
  EXPECT_LT(median(near_errors), 0.02);
}

// leafCorner on exact projections: the seen corner on the wall face (hidden leaf edge) and
// the leaf's own corner (visible edge) both give the leaf's corner; a camera in front of the
// opening or a zero recess leaves the triangulation unchanged.
TEST(FeaturesDoorCorner, LeafCornerInvertsTheOpeningOcclusion) {
  const StereoCamera cam = bumblebee();
  const double recess = 0.04;
  // Door along the direction `along` (camera frame, horizontal), its top-right leaf corner
  // at L; normal towards the camera. The wall-face edge W = L + recess n.
  for (double yaw_deg : {-40.0, -15.0, 0.0, 25.0, 45.0}) {
    const double t = yaw_deg * M_PI / 180;
    const Eigen::Vector3d along(std::cos(t), 0, std::sin(t));
    const Eigen::Vector3d L(0.3, -0.9, 5.0);
    Eigen::Vector3d n(-along.z(), 0, along.x());
    if (n.dot(L) > 0) n = -n;
    const Eigen::Vector3d W = L + recess * n;
    const Eigen::Vector3d cams[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d(cam.baseline, 0, 0)};
    cv::Point2d px[2];
    for (int c = 0; c < 2; ++c) {
      // Hidden for camera c when it lies beyond the edge along the wall (right corner: +along).
      const bool hidden = (cams[c] - W).dot(along) > 0;
      // Column of the seen vertical edge; row of the leaf's top line on that column ray.
      const Eigen::Vector3d X = (hidden ? W : L) - cams[c];
      const double u = cam.cx + cam.fx * X.x() / X.z();
      const double r = (u - cam.cx) / cam.fx;
      // Column ray cams[c] + s (r, ., 1) meets the top line L + q along.
      const double den = along.z() * r - along.x();
      const double s = (along.z() * (L.x() - cams[c].x()) - along.x() * L.z()) / den;
      const double v = cam.cy + cam.fy * L.y() / s;
      px[c] = cv::Point2d(u, v);
    }
    const Eigen::Vector3d est = leafCorner(px[0], px[1], true, along, recess, cam);
    EXPECT_LT((est - L).norm(), 1e-6) << yaw_deg << " deg: " << est.transpose();
    if (recess > 0) {
      const Eigen::Vector3d plain =
          cam.triangulate(px[0].x, 0.5 * (px[0].y + px[1].y), px[0].x - px[1].x);
      EXPECT_LT((leafCorner(px[0], px[1], true, along, 0.0, cam) - plain).norm(), 1e-12);
    }
  }
}
