// features: auto and starts: auto on plans at any angle and on real building maps (issue 18).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "coop_mapping/sim/renderer.h"
#include "coop_mapping/sim/world.h"
#include "coop_mapping/sim/world_info.h"

using coop_mapping::sim::CameraIntrinsics;
using coop_mapping::sim::FloorPlan;
using coop_mapping::sim::Landmark;
using coop_mapping::sim::LandmarkType;
using coop_mapping::sim::Material;
using coop_mapping::sim::Renderer;
using coop_mapping::sim::World;

namespace {

const std::string kData = std::string(COOP_SOURCE_DIR) + "/test/data/worlds/";

// The real maps: COOP_REAL_WORLDS_DIR, else ../shared/worlds/real from the source dir (or
// from the worktree root two levels up); empty when missing.
std::string realDir() {
  auto has = [](const std::string& d) { return std::ifstream(d + "/willow.world.yaml").good(); };
  if (const char* e = std::getenv("COOP_REAL_WORLDS_DIR")) return has(e) ? e : "";
  for (const char* up : {"/../shared/worlds/real", "/../../shared/worlds/real"}) {
    const std::string d = std::string(COOP_SOURCE_DIR) + up;
    if (has(d)) return d;
  }
  return "";
}

Eigen::Vector2d rot(const Eigen::Vector2d& p, double a) {
  return Eigen::Vector2d(std::cos(a) * p.x() - std::sin(a) * p.y(),
                         std::sin(a) * p.x() + std::cos(a) * p.y());
}

// A 16 x 10 m building rotated by `deg` about the centre of a 25 x 25 m plan at 5 cm: two
// rooms split by a 0.2 m wall with a 1.2 m doorway, a 1 x 1 m pillar in the larger room.
FloorPlan rotatedBuilding(double deg) {
  FloorPlan p;
  p.resolution = 0.05;
  p.width = p.height = 500;
  p.solid = cv::Mat::ones(p.height, p.width, CV_8U);
  p.known = cv::Mat::ones(p.height, p.width, CV_8U);
  const double a = deg * M_PI / 180.0;
  const Eigen::Vector2d c(12.5, 12.5);
  auto poly = [&](std::vector<Eigen::Vector2d> pts, uint8_t v) {
    std::vector<cv::Point> cp;
    for (const auto& q : pts) {
      const Eigen::Vector2d w = c + rot(q, a);
      cp.emplace_back(static_cast<int>(std::lround(w.x() / p.resolution)),
                      static_cast<int>(std::lround(w.y() / p.resolution)));
    }
    cv::fillPoly(p.solid, std::vector<std::vector<cv::Point>>{cp}, cv::Scalar(v));
  };
  auto rect = [&](double x0, double y0, double x1, double y1, uint8_t v) {
    poly({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, v);
  };
  rect(-8, -5, 8, 5, 0);        // free inside
  rect(2.0, -5, 2.2, -0.6, 1);  // partition, doorway y in (-0.6, 0.6)
  rect(2.0, 0.6, 2.2, 5, 1);
  rect(-4.5, -0.5, -3.5, 0.5, 1);  // pillar
  return p;
}

// Checks every landmark: on a straight wall (a ray back from 0.3 m in front meets the face),
// 1 m free in front, yaw at the wall's angle mod 90 deg (when wall_deg >= 0), no overlaps.
void expectWellPlaced(const World& w, double wall_deg, const std::string& what) {
  const double tol = w.wallFaceTolerance();
  const auto& lms = w.landmarks();
  for (const auto& lm : lms) {
    SCOPED_TRACE(what + " landmark " + std::to_string(lm.id) + " " +
                 coop_mapping::sim::landmarkTypeName(lm.type));
    const Eigen::Vector2d n(std::cos(lm.yaw), std::sin(lm.yaw));
    const Eigen::Vector2d a = lm.alongWall();
    // The wall face: for cylinders the face is behind the body.
    const double off =
        lm.isCylinder() ? lm.radius + (lm.type == LandmarkType::BIN ? 0.05 : 0.03) : 0.0;
    const Eigen::Vector2d face = lm.position - n * off;
    const double half = lm.type == LandmarkType::DOOR ? 0.5 * lm.width + lm.frame_width : 0.2;
    for (double s : {-half, 0.0, half}) {
      const Eigen::Vector2d q = face + a * s + n * 0.3;
      const double t = w.castRay(q.x(), q.y(), std::atan2(-n.y(), -n.x()), 2.0);
      EXPECT_GE(t, 0.3 - 1e-6) << "s " << s;  // nothing in front of the face line
      EXPECT_LE(t, 0.3 + tol + 1e-6) << "s " << s;
      for (double d = 0.05; d <= 1.0; d += 0.1) {
        const Eigen::Vector2d f = face + a * s + n * d;
        EXPECT_TRUE(w.isFree(f.x(), f.y())) << "s " << s << " d " << d;
      }
    }
    if (wall_deg >= 0.0) {
      // A line fitted over 2 h of a digitised wall is off by up to one cell over 2 h.
      const double fit_half = lm.type == LandmarkType::DOOR ? half : 0.2;
      const double max_deg = std::atan(w.resolution() / (2.0 * fit_half)) * 180.0 / M_PI + 0.5;
      const double rel = std::fmod(lm.yaw * 180.0 / M_PI - wall_deg + 720.0, 90.0);
      EXPECT_LT(std::min(rel, 90.0 - rel), max_deg) << "yaw " << lm.yaw * 180.0 / M_PI;
    }
  }
  // Footprints (half lengths along the wall, radii) keep the 0.6 m spacing, so never overlap.
  auto extent = [](const Landmark& l) {
    return l.isCylinder() ? l.radius + 0.1 : 0.5 * l.width + l.frame_width;
  };
  for (size_t i = 0; i < lms.size(); ++i) {
    for (size_t j = i + 1; j < lms.size(); ++j) {
      EXPECT_GE((lms[i].position - lms[j].position).norm(), extent(lms[i]) + extent(lms[j]) + 0.5)
          << what << " " << i << " " << j;
    }
  }
}

int countType(const World& w, LandmarkType t) {
  int n = 0;
  for (const auto& lm : w.landmarks()) n += lm.type == t;
  return n;
}

}  // namespace

// The same building at 0, 17, 30 and 45 deg gets all its doors, extinguishers and
// distractors, each at the wall's angle (before issue 18: 0 at 30 deg, the scan ran along
// the image axes and doors snapped to 90 deg).
TEST(SimWorldAuto, RotatedBuildingGetsItsLandmarks) {
  for (double deg : {0.0, 17.0, 30.0, 45.0}) {
    World w = World::fromGrid(rotatedBuilding(deg), 2.8);
    const auto placed = w.placeFeaturesAuto(7, 8, 2, 2);
    const std::string what = "rotated " + std::to_string(deg);
    EXPECT_EQ(placed[0], 8) << what << ": " << w.featureReport().summary();
    EXPECT_EQ(placed[1], 2) << what;
    EXPECT_EQ(placed[2], 2) << what;
    EXPECT_EQ(countType(w, LandmarkType::DOOR), 8) << what;
    EXPECT_EQ(w.featureReport().doors.placed, 8);
    EXPECT_TRUE(w.featureReport().doors.why.empty()) << w.featureReport().doors.why;
    // Four outer walls, the partition's two faces (two pieces each), the pillar's four.
    EXPECT_GE(w.featureReport().wall_runs, 10) << what;
    expectWellPlaced(w, deg, what);
  }
}

// Wall runs are found at the walls' angle: on the 30 deg building, the runs longer than 3 m
// are the outer walls and the partition, all at 30 deg mod 90.
TEST(SimWorldAuto, WallRunsAtAnyAngle) {
  const World w = World::fromGrid(rotatedBuilding(30.0), 2.8);
  const auto runs = w.wallRuns(3.0);
  ASSERT_GE(runs.size(), 6u);
  double total = 0.0;
  for (const auto& r : runs) {
    const Eigen::Vector2d d = r.b - r.a;
    const double deg = std::atan2(d.y(), d.x()) * 180.0 / M_PI;
    const double rel = std::fmod(deg - 30.0 + 720.0, 90.0);
    EXPECT_LT(std::min(rel, 90.0 - rel), 1.5) << deg;
    EXPECT_NEAR(std::abs(r.normal.dot(d.normalized())), 0.0, 1e-6);
    // The normal points into the free space.
    const Eigen::Vector2d m = 0.5 * (r.a + r.b) + 0.2 * r.normal;
    EXPECT_TRUE(w.isFree(m.x(), m.y()));
    total += r.length();
  }
  // 2 x 16 + 2 x 10 m outside, 2 x (4.4 + 4.4) m of partition faces, minus corners.
  EXPECT_GT(total, 60.0);
  EXPECT_LT(total, 70.5);
}

// A door at 30 deg: snapped onto the fitted face, recessed leaf and flush frame in the ray
// caster (no staircase showing through), blue leaf in the rendered image.
TEST(SimWorldAuto, RotatedDoorIsRecessedFramedAndRendered) {
  const double a = 30.0 * M_PI / 180.0;
  World w = World::fromGrid(rotatedBuilding(30.0), 2.8);
  // South outer wall (y = -5 in the building frame), seen from inside: normal +y rotated.
  const Eigen::Vector2d c(12.5, 12.5);
  Landmark d;
  d.type = LandmarkType::DOOR;
  d.position = c + rot(Eigen::Vector2d(-5.0, -4.9), a);
  d.yaw = a + M_PI / 2 + 0.1;  // 6 deg off: the fit takes the wall's angle
  d.colour = coop_mapping::sim::Rgb{30, 60, 190};
  std::string err;
  ASSERT_TRUE(w.addLandmark(d, &err)) << err;
  const Landmark& lm = w.landmarks().back();
  EXPECT_NEAR(lm.yaw, a + M_PI / 2, 1.0 * M_PI / 180.0);
  const Eigen::Vector2d n(std::cos(lm.yaw), std::sin(lm.yaw));
  const Eigen::Vector2d al = lm.alongWall();
  // Rays at 1 m height from 1.5 m in front, across the opening: leaf exactly depth behind the
  // face, frame on the face, wall outside.
  int doors = 0, frames = 0;
  for (double s = -0.7; s <= 0.7; s += 0.01) {
    const Eigen::Vector2d o = lm.position + n * 1.5 + al * s;
    const auto h =
        w.castRay3d(Eigen::Vector3d(o.x(), o.y(), 1.0), Eigen::Vector3d(-n.x(), -n.y(), 0.0), 5.0);
    if (std::abs(s) < 0.5 - 1e-6) {
      EXPECT_EQ(h.material, Material::DOOR) << s;
      EXPECT_NEAR(h.range, 1.5 + lm.depth, 1e-6) << s;
      ++doors;
    } else if (std::abs(s) > 0.5 + 1e-6 && std::abs(s) < 0.5 + lm.frame_width - 1e-6) {
      EXPECT_EQ(h.material, Material::DOOR_FRAME) << s;
      EXPECT_NEAR(h.range, 1.5, 1e-6) << s;
      ++frames;
    } else if (std::abs(s) > 0.5 + lm.frame_width + 1e-6) {
      // Beyond the fitted span the staircase may stand up to the tolerance further out.
      EXPECT_EQ(h.material, Material::WALL) << s;
      EXPECT_GE(h.range, 1.5 - w.wallFaceTolerance()) << s;
    }
  }
  EXPECT_GT(doors, 90);
  EXPECT_GT(frames, 6);
  // Oblique rays (+-40 deg) into the leaf's middle also end on the leaf plane.
  for (double deg : {-40.0, -20.0, 20.0, 40.0}) {
    const Eigen::Vector2d dir = rot(-n, deg * M_PI / 180.0);
    const Eigen::Vector2d o = lm.position - dir * (1.5 / std::cos(deg * M_PI / 180.0));
    const auto h = w.castRay3d(Eigen::Vector3d(o.x(), o.y(), 1.0),
                               Eigen::Vector3d(dir.x(), dir.y(), 0.0), 5.0);
    EXPECT_EQ(h.material, Material::DOOR) << deg;
    const Eigen::Vector2d p = o + dir * h.range;
    EXPECT_NEAR((p - lm.position).dot(n), -lm.depth, 1e-6) << deg;
  }
  // The camera 2 m in front, looking at the door: fully visible, blue in the middle.
  const auto K = CameraIntrinsics::centred(640, 480, 400.0);
  Renderer r(w);
  const Eigen::Vector2d f = -n, right(f.y(), -f.x());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = Eigen::Vector3d(right.x(), right.y(), 0);
  T.linear().col(1) = Eigen::Vector3d(0, 0, -1);
  T.linear().col(2) = Eigen::Vector3d(f.x(), f.y(), 0);
  const Eigen::Vector2d cam = lm.position + n * 2.0;
  T.translation() = Eigen::Vector3d(cam.x(), cam.y(), 1.0);
  const auto gt = r.groundTruth(T, K);
  bool seen = false;
  for (const auto& t : gt.landmarks) {
    if (t.landmark_id != lm.id) continue;
    seen = true;
    EXPECT_GT(t.visible_fraction, 0.95);
    EXPECT_GT(t.pixels, 0.8 * (400.0 * 1.0 / 2.04) * (400.0 * 1.0 / 2.04));
  }
  EXPECT_TRUE(seen);
  coop_mapping::sim::RenderOptions o;
  o.noise_sigma = 0;
  coop_mapping::sim::RenderOutput img;
  r.render(T, K, o, nullptr, &img);
  for (int v : {200, 240, 280}) {
    for (int u : {280, 320, 360}) {
      const cv::Vec3b px = img.image.at<cv::Vec3b>(v, u);
      EXPECT_GT(px[0], 2 * px[2]) << u << "," << v;  // B > 2 R: the blue leaf
    }
  }
}

// Asked / placed / why: a 3 x 2.5 m room cannot hold 10 doors (spacing); a 1.3 m square
// room has no wall run long enough for a door at all.
TEST(SimWorldAuto, ReportSaysAskedPlacedAndWhy) {
  FloorPlan p;
  p.resolution = 0.05;
  p.width = 100;
  p.height = 80;
  p.solid = cv::Mat::ones(p.height, p.width, CV_8U);
  p.solid(cv::Rect(10, 10, 60, 50)).setTo(0);  // 3 x 2.5 m
  World small = World::fromGrid(p, 2.8);
  const auto placed = small.placeFeaturesAuto(3, 10, 0, 0);
  const auto& rep = small.featureReport();
  EXPECT_TRUE(rep.requested);
  EXPECT_EQ(rep.doors.asked, 10);
  EXPECT_EQ(rep.doors.placed, placed[0]);
  EXPECT_GE(placed[0], 1);
  EXPECT_LT(placed[0], 10);
  EXPECT_NE(rep.doors.why.find(std::to_string(10 - placed[0]) + " not placed"), std::string::npos)
      << rep.doors.why;
  EXPECT_NE(rep.doors.why.find("within 0.6 m of another landmark"), std::string::npos)
      << rep.doors.why;
  EXPECT_EQ(rep.extinguishers.asked, 0);
  EXPECT_TRUE(rep.extinguishers.why.empty());
  EXPECT_EQ(rep.distractors.asked, 0);
  const std::string sum = rep.summary();
  EXPECT_NE(sum.find("doors 10 asked, " + std::to_string(placed[0]) + " placed"), std::string::npos)
      << sum;
  EXPECT_NE(sum.find("extinguishers 0 asked, 0 placed"), std::string::npos) << sum;

  p.solid.setTo(1);
  p.solid(cv::Rect(10, 10, 26, 26)).setTo(0);  // 1.3 x 1.3 m
  World closet = World::fromGrid(p, 2.8);
  closet.placeFeaturesAuto(3, 2, 0, 0);
  EXPECT_EQ(closet.featureReport().doors.placed, 0);
  EXPECT_NE(closet.featureReport().doors.why.find("2 not placed: no wall run >= 1.42 m"),
            std::string::npos)
      << closet.featureReport().doors.why;
  EXPECT_EQ(World::fromGrid(p, 2.8).featureReport().summary(), "features: none asked");
}

// The same seed gives the same landmarks; another seed other ones.
TEST(SimWorldAuto, DeterministicFromSeed) {
  World a = World::fromGrid(rotatedBuilding(30.0), 2.8);
  World b = World::fromGrid(rotatedBuilding(30.0), 2.8);
  World c = World::fromGrid(rotatedBuilding(30.0), 2.8);
  a.placeFeaturesAuto(11, 6, 2, 2);
  b.placeFeaturesAuto(11, 6, 2, 2);
  c.placeFeaturesAuto(12, 6, 2, 2);
  ASSERT_EQ(a.landmarks().size(), b.landmarks().size());
  bool differs = a.landmarks().size() != c.landmarks().size();
  for (size_t i = 0; i < a.landmarks().size(); ++i) {
    EXPECT_EQ(a.landmarks()[i].position, b.landmarks()[i].position);
    EXPECT_EQ(a.landmarks()[i].yaw, b.landmarks()[i].yaw);
    EXPECT_EQ(a.landmarks()[i].type, b.landmarks()[i].type);
    if (!differs && (a.landmarks()[i].position - c.landmarks()[i].position).norm() > 1e-6)
      differs = true;
  }
  EXPECT_TRUE(differs);
}

// The committed crops of real maps (test/data/worlds, scripts/make_test_worlds.py) get what
// they ask, on straight walls with free space in front; rotated plans at the wall angles.
TEST(SimWorldAuto, RealMapCropsGetTheirLandmarks) {
  for (const std::string name :
       {"uwb_lab_crop15", "willow_crop15", "willow_crop15_rot30", "willow_crop15_rot45",
        "malaga_campus_crop20", "willow_10cm", "willow_10cm_rot30"}) {
    std::string err;
    const auto w = World::load(kData + name + ".world.yaml", &err);
    ASSERT_TRUE(w) << err;
    const auto& rep = w->featureReport();
    ASSERT_TRUE(rep.requested) << name;
    for (const auto* c : {&rep.doors, &rep.extinguishers, &rep.distractors}) {
      EXPECT_EQ(c->placed, c->asked) << name << ": " << rep.summary();
      EXPECT_EQ(c->outside_main, 0) << name << ": " << rep.summary();
    }
    expectWellPlaced(*w, -1.0, name);
  }
}

// Rotating a plan keeps its capacity for doors. Asked far more than fit (300), willow's crop
// and willow at 10 cm rotated by 30 / 45 deg get at least 80 % of the doors the unrotated
// plan gets (measured: crop 18 / 16 / 17, 10 cm 150 / 144). The 20 % allow for what the
// rotation itself changes: it resamples the plan (walls thicken by up to a cell, 2 % less
// free area), so runs of noisy wall near the straightness tolerance split or merge
// differently. Before issue 18 the rotated plans got 0 doors.
TEST(SimWorldAuto, RotatedRealMapsGetAboutAsManyDoors) {
  auto capacity = [](const std::string& name) {
    std::string err;
    const auto loaded = World::load(kData + name + ".world.yaml", &err);
    EXPECT_TRUE(loaded) << err;
    if (!loaded) return 0;
    World w = World::fromGrid(loaded->plan(), loaded->wallHeight());
    return w.placeFeaturesAuto(7, 300, 0, 0)[0];
  };
  const int crop = capacity("willow_crop15");
  const int crop30 = capacity("willow_crop15_rot30");
  const int crop45 = capacity("willow_crop15_rot45");
  EXPECT_GE(crop, 10);
  EXPECT_GE(crop30, 0.8 * crop) << crop30 << " vs " << crop;
  EXPECT_GE(crop45, 0.8 * crop) << crop45 << " vs " << crop;
  const int full = capacity("willow_10cm");
  const int full30 = capacity("willow_10cm_rot30");
  EXPECT_GE(full, 60);
  EXPECT_GE(full30, 0.8 * full) << full30 << " vs " << full;
}

// starts: auto puts the team in the building's main free area: here a corridor loop, with a
// more open hall behind a 0.5 m gap and a free blob at the end of a 0.1 m laser-ray
// artefact. Before issue 18 the team started in the hall (the most open cell overall),
// which the 0.8 m robots cannot leave.
TEST(SimWorldAuto, AutoStartsInTheMainFreeArea) {
  FloorPlan p;
  p.resolution = 0.05;
  p.width = 800;
  p.height = 400;
  p.solid = cv::Mat::ones(p.height, p.width, CV_8U);
  // Corridor loop 2.4 m wide around a 25 x 5 m block: x 1..31, y 1..11 m.
  p.solid(cv::Rect(20, 20, 600, 200)).setTo(0);
  p.solid(cv::Rect(68, 68, 504, 104)).setTo(1);
  // Hall 6 x 6 m at x 33..39, y 3..9, behind a 0.5 m gap in a 2 m wall (x 31..33).
  p.solid(cv::Rect(660, 60, 120, 120)).setTo(0);
  p.solid(cv::Rect(620, 115, 40, 10)).setTo(0);
  // Laser-ray artefact: 2 cells wide, from the loop's top up 5 m into a 4 x 4 m blob.
  p.solid(cv::Rect(300, 220, 2, 100)).setTo(0);
  p.solid(cv::Rect(260, 320, 80, 76)).setTo(0);
  const World w = World::fromGrid(p, 2.8);
  auto inHall = [](double x, double y) { return x > 33.0 && y > 2.9 && y < 9.1; };
  auto inBlob = [](double x, double y) { return y > 15.9; };
  std::vector<coop_mapping::sim::Pose2> starts;
  for (const std::string r : {"master1", "master2", "slave1", "slave2", "slave3", "slave4"}) {
    const auto s = w.startPose(r);
    ASSERT_TRUE(s) << r;
    EXPECT_FALSE(inHall(s->x, s->y)) << r << " " << s->x << ", " << s->y;
    EXPECT_FALSE(inBlob(s->x, s->y)) << r << " " << s->x << ", " << s->y;
    EXPECT_TRUE(w.inMainFreeArea(s->x, s->y)) << r;
    EXPECT_TRUE(w.isFreeDisc(s->x, s->y, 0.6)) << r;
    for (const auto& o : starts) EXPECT_GE(std::hypot(o.x - s->x, o.y - s->y), 1.2 - 1e-9) << r;
    starts.push_back(*s);
  }
  // The hall and the blob are free but not in the main area; the corridor is.
  EXPECT_TRUE(w.isFree(36.0, 6.0));
  EXPECT_FALSE(w.inMainFreeArea(36.0, 6.0));
  EXPECT_FALSE(w.inMainFreeArea(15.0, 17.5));
  EXPECT_TRUE(w.inMainFreeArea(2.0, 6.0));
}

// Auto starts on the rotated / cropped real maps: free with 0.6 m clearance, in the main
// free area (so all connected to each other for the 0.8 m robot), 1.2 m apart.
TEST(SimWorldAuto, AutoStartsOnRealMapCrops) {
  for (const std::string name :
       {"uwb_lab_crop15", "willow_crop15", "willow_crop15_rot30", "willow_crop15_rot45",
        "malaga_campus_crop20", "willow_10cm_rot30"}) {
    std::string err;
    const auto w = World::load(kData + name + ".world.yaml", &err);
    ASSERT_TRUE(w) << err;
    std::vector<coop_mapping::sim::Pose2> starts;
    for (const std::string r : {"master1", "master2", "slave1", "slave2", "slave3", "slave4"}) {
      const auto s = w->startPose(r);
      ASSERT_TRUE(s) << name << " " << r;
      EXPECT_TRUE(w->isFreeDisc(s->x, s->y, 0.6)) << name << " " << r;
      EXPECT_TRUE(w->inMainFreeArea(s->x, s->y)) << name << " " << r;
      for (const auto& o : starts) EXPECT_GE(std::hypot(o.x - s->x, o.y - s->y), 1.2 - 1e-9);
      starts.push_back(*s);
    }
    // The main area is most of the free space the map shows robots can drive in.
    const double main_m2 = cv::countNonZero(w->mainFreeArea()) * w->resolution() * w->resolution();
    EXPECT_GT(main_m2, 20.0) << name;
  }
}

// The real maps of ../shared/worlds/real get what they ask or say why not.
TEST(SimWorldAuto, SharedRealMaps) {
  const std::string dir = realDir();
  if (dir.empty()) {
    GTEST_SKIP() << "the real maps (../shared/worlds/real or COOP_REAL_WORLDS_DIR) are missing";
  }
  for (const std::string name : {"willow", "uwb_lab", "malaga_campus"}) {
    std::string err;
    const auto w = World::load(dir + "/" + name + ".world.yaml", &err);
    ASSERT_TRUE(w) << err;
    const auto& rep = w->featureReport();
    ASSERT_TRUE(rep.requested) << name;
    int placed = 0;
    for (const auto* c : {&rep.doors, &rep.extinguishers, &rep.distractors}) {
      EXPECT_TRUE(c->placed == c->asked || !c->why.empty()) << name << ": " << rep.summary();
      EXPECT_LE(c->placed, c->asked);
      placed += c->placed;
    }
    EXPECT_EQ(placed, static_cast<int>(w->landmarks().size())) << name;
    // Measured: willow and malaga_campus 20 / 4 / 2; uwb_lab (125 m of wall) 16 doors.
    EXPECT_GE(rep.doors.placed, 15) << name << ": " << rep.summary();
    EXPECT_EQ(rep.extinguishers.placed, rep.extinguishers.asked) << name;
    expectWellPlaced(*w, -1.0, name);
    const auto s = w->startPose("master1");
    ASSERT_TRUE(s);
    EXPECT_TRUE(w->inMainFreeArea(s->x, s->y)) << name;
  }
}

// sim_world_info prints the asked / placed counts.
TEST(SimWorldAuto, WorldInfoPrintsCounts) {
  const std::string path = kData + "willow_crop15_rot30.world.yaml";
  std::vector<char*> argv = {const_cast<char*>("sim_world_info"), const_cast<char*>(path.c_str())};
  testing::internal::CaptureStdout();
  const int rc = coop_mapping::sim::worldInfoMain(2, argv.data());
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc, 0);
  EXPECT_NE(out.find("features (auto, seed 7): doors 6 asked, 6 placed; extinguishers 2 asked, "
                     "2 placed; distractors 2 asked, 2 placed"),
            std::string::npos)
      << out;
}
