// World loading and ray casting (issue 3).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "coop_mapping/sim/world.h"

using coop_mapping::sim::FloorPlan;
using coop_mapping::sim::Landmark;
using coop_mapping::sim::LandmarkType;
using coop_mapping::sim::Material;
using coop_mapping::sim::Primitive;
using coop_mapping::sim::World;

namespace {

std::string tmpDir() {
  const std::string d = ::testing::TempDir() + "/coop_sim_world_test";
  std::system(("mkdir -p " + d).c_str());
  return d;
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

// A 10 x 6 m box (walls 0.2 m thick) at 0.1 m/cell, origin (-1, -2).
FloorPlan boxPlan() {
  FloorPlan p;
  p.resolution = 0.1;
  p.origin = Eigen::Vector2d(-1.0, -2.0);
  p.width = 100;
  p.height = 60;
  p.solid = cv::Mat::ones(p.height, p.width, CV_8U);
  p.solid(cv::Rect(2, 2, 96, 56)).setTo(0);
  p.known = cv::Mat::ones(p.height, p.width, CV_8U);
  return p;
}

}  // namespace

TEST(SimWorld, MissingFileNamesFile) {
  std::string err;
  EXPECT_FALSE(World::load("/nonexistent/x.world.yaml", &err));
  EXPECT_NE(err.find("/nonexistent/x.world.yaml"), std::string::npos) << err;
}

TEST(SimWorld, BoxWorldRayDistancesExact) {
  const World w = World::fromGrid(boxPlan());
  // Inner free area: x in [-0.8, 8.8], y in [-1.8, 3.8].
  const double x = 1.234, y = 0.567;
  EXPECT_NEAR(w.castRay(x, y, 0.0, 100.0), 8.8 - x, 1e-6);
  EXPECT_NEAR(w.castRay(x, y, M_PI, 100.0), x + 0.8, 1e-6);
  EXPECT_NEAR(w.castRay(x, y, M_PI / 2, 100.0), 3.8 - y, 1e-6);
  EXPECT_NEAR(w.castRay(x, y, -M_PI / 2, 100.0), y + 1.8, 1e-6);
  // Oblique rays: hit whichever wall comes first, in closed form.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ua(-M_PI, M_PI), ux(-0.7, 8.7), uy(-1.7, 3.7);
  for (int i = 0; i < 2000; ++i) {
    const double px = ux(rng), py = uy(rng), a = ua(rng);
    const double c = std::cos(a), s = std::sin(a);
    double t = 1e9;
    if (c > 1e-12) t = std::min(t, (8.8 - px) / c);
    if (c < -1e-12) t = std::min(t, (-0.8 - px) / c);
    if (s > 1e-12) t = std::min(t, (3.8 - py) / s);
    if (s < -1e-12) t = std::min(t, (-1.8 - py) / s);
    int axis = -1;
    ASSERT_NEAR(w.castRay(px, py, a, 100.0, &axis), t, 1e-6) << px << " " << py << " " << a;
    EXPECT_GE(axis, 0);
  }
  // Max range and start in a wall.
  EXPECT_DOUBLE_EQ(w.castRay(x, y, 0.0, 2.0), 2.0);
  EXPECT_DOUBLE_EQ(w.castRay(-0.95, 0.0, 0.0, 10.0), 0.0);
  EXPECT_DOUBLE_EQ(w.castRay(-50.0, 0.0, 0.0, 10.0), 0.0);
}

TEST(SimWorld, Ray3dFloorCeilingAndPrimitives) {
  const World w = World::fromGrid(boxPlan(), 2.5);
  const Eigen::Vector3d o(1.0, 0.0, 1.0);
  // Straight down / up.
  auto h = w.castRay3d(o, Eigen::Vector3d(0, 0, -1), 50.0);
  EXPECT_EQ(h.material, Material::FLOOR);
  EXPECT_NEAR(h.range, 1.0, 1e-9);
  h = w.castRay3d(o, Eigen::Vector3d(0, 0, 1), 50.0);
  EXPECT_EQ(h.material, Material::CEILING);
  EXPECT_NEAR(h.range, 1.5, 1e-9);
  // 45 deg down towards +x: floor at horizontal distance 1 m.
  h = w.castRay3d(o, Eigen::Vector3d(1, 0, -1), 50.0);
  EXPECT_EQ(h.material, Material::FLOOR);
  EXPECT_NEAR(h.range, std::sqrt(2.0), 1e-9);
  // Shallow: wall at x = 8.8 first (z there = 1 - 7.8 * 0.05 > 0).
  h = w.castRay3d(o, Eigen::Vector3d(1, 0, -0.05), 50.0);
  EXPECT_EQ(h.material, Material::WALL);
  EXPECT_NEAR(h.range, 7.8 * std::sqrt(1 + 0.0025), 1e-6);
  // A cylinder (other robot part) and a yawed box.
  std::vector<Primitive> extra(2);
  extra[0].kind = Primitive::CYLINDER;
  extra[0].centre = Eigen::Vector2d(4.0, 0.0);
  extra[0].radius = 0.5;
  extra[0].z0 = 0.0;
  extra[0].z1 = 2.0;
  extra[0].material = Material::BEACON;
  extra[1].kind = Primitive::BOX;
  extra[1].centre = Eigen::Vector2d(1.0, 2.0);
  extra[1].yaw = M_PI / 4;
  extra[1].half_x = extra[1].half_y = 0.5;
  extra[1].z0 = 0.0;
  extra[1].z1 = 0.5;
  h = w.castRay3d(o, Eigen::Vector3d(1, 0, 0), 50.0, &extra);
  EXPECT_EQ(h.material, Material::BEACON);
  EXPECT_NEAR(h.range, 2.5, 1e-9);
  // The box top is below z = 1: a horizontal ray misses, a ray at z = 0.3 hits the corner
  // vertex at distance 2 - 0.5 * sqrt(2).
  auto h2 = w.castRay2d(1.0, 0.0, 1.0, M_PI / 2, 50.0, &extra);
  EXPECT_EQ(h2.material, Material::WALL);
  h2 = w.castRay2d(1.0, 0.0, 0.3, M_PI / 2, 50.0, &extra);
  EXPECT_EQ(h2.material, Material::ROBOT_BODY);
  EXPECT_NEAR(h2.range, 2.0 - 0.5 * std::sqrt(2.0), 1e-9);
}

TEST(SimWorld, BuiltinWorldsLoadWithLandmarks) {
  for (const auto& name : World::builtinNames()) {
    std::string err;
    const auto w = World::load(name, &err);
    ASSERT_TRUE(w) << err;
    EXPECT_EQ(w->name(), name);
    int doors = 0, ext = 0, dis = 0;
    for (const auto& lm : w->landmarks()) {
      if (lm.type == LandmarkType::DOOR) ++doors;
      if (lm.type == LandmarkType::EXTINGUISHER) ++ext;
      if (lm.isDistractor()) ++dis;
    }
    EXPECT_GE(doors, 9) << name;
    EXPECT_GE(ext, 1) << name;
    EXPECT_GE(dis, 2) << name;
    for (const std::string r : {"master1", "master2", "slave1", "slave2", "slave7"}) {
      const auto p = w->startPose(r);
      ASSERT_TRUE(p) << name << " " << r;
      EXPECT_TRUE(w->isFreeDisc(p->x, p->y, 0.4)) << name << " " << r;
    }
  }
  std::string err;
  const auto corridor = World::load("corridor_30x10", &err);
  ASSERT_TRUE(corridor) << err;
  int doors = 0;
  for (const auto& lm : corridor->landmarks()) doors += lm.type == LandmarkType::DOOR;
  EXPECT_GE(doors, 10);
  EXPECT_NEAR(corridor->size().x(), 30.0, 1e-9);
  EXPECT_NEAR(corridor->size().y(), 10.0, 1e-9);
}

TEST(SimWorld, DoorIsRecessedAndHasFrame) {
  std::string err;
  const auto w = World::load("corridor_30x10", &err);
  ASSERT_TRUE(w) << err;
  const Landmark& d = w->landmarks()[0];  // north wall at y = 6.2, facing -y
  ASSERT_EQ(d.type, LandmarkType::DOOR);
  EXPECT_NEAR(d.position.y(), 6.2, 1e-9);
  // Horizontal ray at 1.5 m height towards the leaf from the corridor centre.
  const auto h =
      w->castRay3d(Eigen::Vector3d(d.position.x(), 5.0, 1.5), Eigen::Vector3d(0, 1, 0), 20.0);
  EXPECT_EQ(h.material, Material::DOOR);
  EXPECT_EQ(h.landmark_id, d.id);
  EXPECT_NEAR(h.range, 1.2 + d.depth, 1e-9);
  // Through the frame (just outside the leaf edge).
  const double xf = d.position.x() + 0.5 * d.width + 0.5 * d.frame_width;
  const auto hf = w->castRay3d(Eigen::Vector3d(xf, 5.0, 1.0), Eigen::Vector3d(0, 1, 0), 20.0);
  EXPECT_EQ(hf.material, Material::DOOR_FRAME);
  EXPECT_NEAR(hf.range, 1.2, 1e-9);
  // Corners of the leaf: width x height, on the recessed plane.
  const auto c = d.corners();
  EXPECT_NEAR((c[1] - c[0]).norm(), d.width, 1e-9);
  EXPECT_NEAR((c[3] - c[0]).norm(), d.height, 1e-9);
  EXPECT_NEAR(c[0].y(), 6.2 + d.depth, 1e-9);
  // Seen from the front (looking +y, the viewer's right is +x): bottom-right has larger x.
  EXPECT_GT(c[1].x(), c[0].x());
}

TEST(SimWorld, LoaderErrorsNameFileAndField) {
  const std::string d = tmpDir();
  cv::Mat img(40, 60, CV_8U, cv::Scalar(254));
  cv::rectangle(img, cv::Rect(0, 0, 60, 40), cv::Scalar(0), 2);
  cv::imwrite(d + "/box.png", img);
  writeFile(d + "/box.yaml",
            "image: box.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  struct Case {
    std::string world, expect;
  };
  const std::vector<Case> cases = {
      {"map: nothere.yaml\n", "map: file not found"},
      {"map: box.yaml\nwall_height: -1\n", "wall_height"},
      {"map: box.yaml\nstarts: {master1: [0.05, 0.05, 0]}\n", "starts.master1"},
      {"map: box.yaml\nlandmarks:\n  - {type: door, position: [3, 3.8], yaw: -1.57, width: -1}\n",
       "landmarks[0].width"},
      {"map: box.yaml\nlandmarks:\n  - {type: sofa, position: [3, 2]}\n", "landmarks[0].type"},
      {"map: box.yaml\nlandmarks:\n  - {type: door, position: [3, 3.8], yaw: -1.57}\n"
       "  - {type: door, position: [3.5, 3.8], yaw: -1.57}\n",
       "landmarks[1]: overlaps landmarks[0]"},
      {"map: box.yaml\nlandmarks:\n  - {type: door, position: [3, 2], yaw: -1.57}\n",
       "landmarks[0]: position"},
      {"map: box.yaml\nfeatures: sometimes\n", "features"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = d + "/w" + std::to_string(i) + ".world.yaml";
    writeFile(path, cases[i].world);
    std::string err;
    EXPECT_FALSE(World::load(path, &err)) << cases[i].world;
    EXPECT_NE(err.find(path), std::string::npos) << err;
    EXPECT_NE(err.find(cases[i].expect), std::string::npos) << err;
  }
  // Bad floor plans: the error names the floor-plan file and field.
  writeFile(d + "/bad_res.yaml", "image: box.png\nresolution: 0\norigin: [0, 0, 0]\n");
  writeFile(d + "/bad_img.yaml", "image: missing.png\nresolution: 0.1\n");
  std::string err;
  EXPECT_FALSE(World::load(d + "/bad_res.yaml", &err));
  EXPECT_NE(err.find("bad_res.yaml: resolution"), std::string::npos) << err;
  EXPECT_FALSE(World::load(d + "/bad_img.yaml", &err));
  EXPECT_NE(err.find("bad_img.yaml: image"), std::string::npos) << err;
  writeFile(d + "/garbage.world.yaml", "map: [unclosed\n");
  EXPECT_FALSE(World::load(d + "/garbage.world.yaml", &err));
  EXPECT_NE(err.find("garbage.world.yaml"), std::string::npos) << err;
  // And a good one with a valid door snapped onto the wall face.
  writeFile(d + "/ok.world.yaml",
            "map: box.yaml\nlandmarks:\n  - {type: door, position: [3, 3.7], yaw: -1.5}\n");
  const auto ok = World::load(d + "/ok.world.yaml", &err);
  ASSERT_TRUE(ok) << err;
  EXPECT_NEAR(ok->landmarks()[0].position.y(), 3.8, 1e-9);
  EXPECT_NEAR(ok->landmarks()[0].yaw, -M_PI / 2, 1e-12);
}

// A SLAM-made map: unknown outside, speckle, walls with leaks. Unknown counts as solid;
// rays through a leak into the unknown stop at the leak; nothing crashes; auto features
// and auto starts still work.
TEST(SimWorld, MessySlamMap) {
  const std::string d = tmpDir();
  cv::Mat img(300, 400, CV_8U, cv::Scalar(205));  // unknown
  cv::rectangle(img, cv::Rect(50, 50, 300, 200), cv::Scalar(254), cv::FILLED);
  cv::rectangle(img, cv::Rect(50, 50, 300, 200), cv::Scalar(0), 1);  // 1-cell walls
  // leaks: gaps in the wall that open into unknown space
  img(cv::Rect(120, 50, 3, 1)).setTo(254);
  img(cv::Rect(349, 140, 1, 4)).setTo(254);
  std::mt19937 rng(5);
  for (int i = 0; i < 300; ++i) {  // speckle
    img.at<uint8_t>(60 + rng() % 180, 60 + rng() % 280) = rng() % 2 ? 0 : 205;
  }
  cv::imwrite(d + "/slam.pgm", img);
  writeFile(d + "/slam.yaml",
            "image: slam.pgm\nresolution: 0.05\norigin: [-10.0, -7.5, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  writeFile(d + "/slam.world.yaml",
            "map: slam.yaml\nwall_height: 2.5\nstarts: auto\nfeatures: {mode: auto, seed: 9, "
            "doors: 6, extinguishers: 2, distractors: 2}\n");
  std::string err;
  const auto w = World::load(d + "/slam.world.yaml", &err);
  ASSERT_TRUE(w) << err;
  // Every ray from inside ends within the image (max 20 x 15 m), never at max range.
  const auto s = w->startPose("master1");
  ASSERT_TRUE(s);
  EXPECT_TRUE(w->isFreeDisc(s->x, s->y, 0.5));
  for (int i = 0; i < 3600; ++i) {
    const double r = w->castRay(s->x, s->y, i * 2 * M_PI / 3600, 1000.0);
    ASSERT_LT(r, 26.0);
    ASSERT_GE(r, 0.0);
  }
  // Leak cell column 120..122 at the top row: a ray up through it stops in the unknown
  // just beyond the wall line (image row 49 is unknown), i.e. at most one cell further.
  const double leak_x = -10.0 + 121.5 * 0.05;
  const double y_wall = -7.5 + (300 - 50) * 0.05;  // top edge of the wall row
  const double r = w->castRay(leak_x, y_wall - 1.0, M_PI / 2, 100.0);
  EXPECT_NEAR(r, 1.0, 1e-6);
  // The outside (unknown) is solid.
  EXPECT_FALSE(w->isFree(-9.9, -7.4));
  // Some features were placed and each is on a straight wall with free space in front.
  EXPECT_GE(w->landmarks().size(), 4u);
  for (const auto& lm : w->landmarks()) {
    const Eigen::Vector2d n(std::cos(lm.yaw), std::sin(lm.yaw));
    const Eigen::Vector2d front = lm.position + n * 0.5;
    EXPECT_TRUE(w->isFree(front.x(), front.y())) << lm.id;
  }
  // The same seed gives the same features.
  const auto w2 = World::load(d + "/slam.world.yaml", &err);
  ASSERT_TRUE(w2);
  ASSERT_EQ(w2->landmarks().size(), w->landmarks().size());
  for (size_t i = 0; i < w->landmarks().size(); ++i) {
    EXPECT_EQ(w2->landmarks()[i].position, w->landmarks()[i].position);
  }
  // A bare floor plan loads as a world too.
  const auto bare = World::load(d + "/slam.yaml", &err);
  ASSERT_TRUE(bare) << err;
  EXPECT_TRUE(bare->landmarks().empty());
  EXPECT_TRUE(bare->startPose("slave3"));
}

TEST(SimWorld, PlanarScanSeesPrimitivesAtHeight) {
  const World w = World::fromGrid(boxPlan());
  std::vector<Primitive> robot(1);
  robot[0].kind = Primitive::BOX;
  robot[0].centre = Eigen::Vector2d(4.0, 0.0);
  robot[0].half_x = 0.35;
  robot[0].half_y = 0.275;
  robot[0].z0 = 0.05;
  robot[0].z1 = 0.45;
  robot[0].robot_id = 2;
  std::vector<float> r(181);
  std::vector<Material> m(181);
  w.planarScan(0.0, 0.0, 0.3, -M_PI / 2, M_PI / 180, 181, 80.0, &robot, r.data(), m.data());
  EXPECT_NEAR(r[90], 4.0 - 0.35, 1e-6);
  EXPECT_EQ(m[90], Material::ROBOT_BODY);
  EXPECT_NEAR(r[0], 1.8, 1e-6);    // -90 deg: wall at y = -1.8
  EXPECT_NEAR(r[180], 3.8, 1e-5);  // +90 deg: wall at y = 3.8
  // Above the robot the scan passes.
  w.planarScan(0.0, 0.0, 0.6, -M_PI / 2, M_PI / 180, 181, 80.0, &robot, r.data(), m.data());
  EXPECT_NEAR(r[90], 8.8, 1e-6);
}
