// gtests of the ROS-free map fusion (thesis 6.5.4, 7.3, 7.4): transform by T, duplicate
// suppression, bad input, registration removing an injected pose error, fast OctoMap
// insertion against the plain one, grid merge, model error.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>

#include "coop_mapping/fusion/fast_octomap.h"
#include "coop_mapping/fusion/grid.h"
#include "coop_mapping/fusion/map_fusion.h"
#include "coop_mapping/fusion/model_error.h"
#include "coop_mapping/fusion/synthetic_room.h"

using namespace coop_mapping::fusion;

namespace {

Eigen::Isometry3d pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

SyntheticScanOptions smallScan(uint32_t seed) {
  SyntheticScanOptions o;
  o.lines = 120;
  o.points_per_line = 120;
  o.seed = seed;
  return o;
}

Scan roomScan(const Eigen::Isometry3d& p, uint32_t task, uint32_t seed,
              const SyntheticScanOptions& o) {
  Scan s = syntheticScan(SyntheticRoom::standard(), p, o);
  s.source = "slave1";
  s.task_id = task;
  return s;
}

double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

}  // namespace

TEST(FusionTransform, HomogeneousTransformMapsSensorPointsIntoMap) {
  const Eigen::Isometry3d p = pose(1.0, 2.0, 3.0, M_PI / 2);
  const Eigen::Matrix4d T = homogeneousTransform(p);
  EXPECT_DOUBLE_EQ(T(3, 3), 1.0);
  EXPECT_NEAR((T.block<1, 3>(3, 0).norm()), 0.0, 1e-15);
  ColoredPoint a;
  a.x = 1.0f;
  ColoredPoint bad;
  bad.x = std::nanf("");
  const auto out = transformPoints({a, bad}, T);
  ASSERT_EQ(out.size(), 1u);  // non-finite points dropped
  EXPECT_NEAR(out[0].x, 1.0, 1e-6);
  EXPECT_NEAR(out[0].y, 3.0, 1e-6);
  EXPECT_NEAR(out[0].z, 3.0, 1e-6);
  EXPECT_EQ(transformPoints({a, bad}, T, true).size(), 2u);
}

TEST(FusionTransform, FusedScanLiesOnTheRoomSurfaces) {
  // A scan taken at a rotated pose must land on the true surfaces after T.
  FusionOptions fo;
  fo.registration = false;
  MapFusion f(fo);
  const auto r = f.addScan(roomScan(pose(3.0, 2.5, 1.2, 0.7), 1, 1, smallScan(1)));
  ASSERT_EQ(r.status, FuseStatus::FUSED) << r.message;
  const SyntheticRoom room = SyntheticRoom::standard();
  ModelErrorEvaluator ev(room.floorPlan(0.05), room.height);
  const auto s = ev.evaluate(f.globalCloud());
  EXPECT_GT(s.points, 5000u);
  // range noise 3 mm + 2 cm voxel centroids on flat surfaces
  EXPECT_LT(s.mean, 0.01);
  EXPECT_LT(s.p95, 0.02);
}

TEST(FusionDuplicates, SameTaskFusedOnce) {
  FusionOptions fo;
  fo.registration = false;
  MapFusion f(fo);
  const Scan s = roomScan(pose(3.0, 3.0, 1.0, 0.0), 7, 1, smallScan(1));
  ASSERT_EQ(f.addScan(s).status, FuseStatus::FUSED);
  const size_t pts = f.pointCount(), vox = f.occupiedVoxelCount(), in = f.inputPointCount();
  const auto again = f.addScan(s);
  EXPECT_EQ(again.status, FuseStatus::DUPLICATE);
  EXPECT_NE(again.message.find("already fused"), std::string::npos);
  EXPECT_EQ(f.scanCount(), 1u);
  EXPECT_EQ(f.pointCount(), pts);
  EXPECT_EQ(f.occupiedVoxelCount(), vox);
  EXPECT_EQ(f.inputPointCount(), in);
  EXPECT_TRUE(f.hasScan("slave1", 7));
  // The same task id from another slave is another scan.
  Scan other = s;
  other.source = "slave2";
  EXPECT_EQ(f.addScan(other).status, FuseStatus::FUSED);
  EXPECT_EQ(f.scanCount(), 2u);
}

TEST(FusionDuplicates, TaskIdentityIsOwnerMasterAndId) {
  // After a takeover / reassignment another slave may scan the same task again (relayed by
  // another master): fused once. Two masters' tasks with the same id are two tasks.
  FusionOptions fo;
  fo.registration = false;
  MapFusion f(fo);
  Scan a = roomScan(pose(3.0, 3.0, 1.0, 0.0), 3, 1, smallScan(1));
  a.master = "master2";
  ASSERT_EQ(f.addScan(a).status, FuseStatus::FUSED);
  const size_t pts = f.pointCount(), vox = f.occupiedVoxelCount();
  Scan again = roomScan(pose(3.2, 2.9, 1.0, 0.4), 3, 2, smallScan(2));
  again.source = "slave1";  // another slave, the same task of master2
  again.master = "master2";
  const auto r = f.addScan(again);
  EXPECT_EQ(r.status, FuseStatus::DUPLICATE);
  EXPECT_NE(r.message.find("master2"), std::string::npos) << r.message;
  EXPECT_EQ(f.scanCount(), 1u);
  EXPECT_EQ(f.pointCount(), pts);
  EXPECT_EQ(f.occupiedVoxelCount(), vox);
  // master1's task 3, scanned by the slave that did master2's task 3: another task.
  Scan other = roomScan(pose(5.0, 2.6, 1.1, 0.6), 3, 3, smallScan(3));
  other.master = "master1";
  EXPECT_EQ(f.addScan(other).status, FuseStatus::FUSED);
  EXPECT_EQ(f.scanCount(), 2u);
  EXPECT_GT(f.inputPointCount(), 0u);
  EXPECT_TRUE(f.hasScan("master1", 3));
  EXPECT_TRUE(f.hasScan("master2", 3));
  EXPECT_FALSE(f.hasScan("slave1", 3));  // the slave is not part of the identity
  EXPECT_FALSE(f.hasScan("master1", 4));
}

TEST(FusionBadInput, RejectedWithMessageAndMapUnchanged) {
  MapFusion f;
  Scan nan_pose = roomScan(pose(3.0, 3.0, 1.0, 0.0), 1, 1, smallScan(1));
  nan_pose.pose.translation().x() = std::nan("");
  auto r = f.addScan(nan_pose);
  EXPECT_EQ(r.status, FuseStatus::REJECTED);
  EXPECT_NE(r.message.find("pose"), std::string::npos);

  Scan not_rotation = roomScan(pose(3.0, 3.0, 1.0, 0.0), 2, 1, smallScan(1));
  not_rotation.pose.linear() *= 2.0;
  EXPECT_EQ(f.addScan(not_rotation).status, FuseStatus::REJECTED);

  Scan empty;
  empty.task_id = 3;
  r = f.addScan(empty);
  EXPECT_EQ(r.status, FuseStatus::REJECTED);
  EXPECT_NE(r.message.find("finite points"), std::string::npos);

  Scan all_nan = empty;
  all_nan.points.assign(100, ColoredPoint());
  for (auto& p : all_nan.points) p.x = std::nanf("");
  EXPECT_EQ(f.addScan(all_nan).status, FuseStatus::REJECTED);

  EXPECT_EQ(f.scanCount(), 0u);
  EXPECT_EQ(f.pointCount(), 0u);
  // A rejected task may still be fused when it arrives intact.
  EXPECT_EQ(f.addScan(roomScan(pose(3.0, 3.0, 1.0, 0.0), 1, 1, smallScan(1))).status,
            FuseStatus::FUSED);
}

TEST(FusionRegistration, RemovesInjected10cm3degError) {
  MapFusion f;  // registration on (GICP)
  const Eigen::Isometry3d pa = pose(3.0, 3.0, 1.0, 0.0);
  const Eigen::Isometry3d pb = pose(4.6, 2.6, 1.1, 0.6);
  ASSERT_EQ(f.addScan(roomScan(pa, 1, 1, smallScan(1))).status, FuseStatus::FUSED);

  // Injected error: 10 cm translation, 3 deg rotation about a skew axis.
  Scan b = roomScan(pb, 2, 2, smallScan(2));
  const Eigen::Vector3d dt(0.06, -0.07, 0.0387);
  ASSERT_NEAR(dt.norm(), 0.10, 0.001);
  const Eigen::Matrix3d dR =
      Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d(0.2, -0.3, 1.0).normalized())
          .toRotationMatrix();
  b.pose.translation() += dt;
  b.pose.linear() = dR * b.pose.linear();
  ASSERT_NEAR(angleBetween(b.pose.linear(), pb.linear()) * 180 / M_PI, 3.0, 1e-6);

  const auto r = f.addScan(b);
  ASSERT_EQ(r.status, FuseStatus::FUSED) << r.message;
  EXPECT_TRUE(r.registration.accepted) << r.registration.message;
  const double et = (r.pose.translation() - pb.translation()).norm();
  const double ea = angleBetween(r.pose.linear(), pb.linear()) * 180 / M_PI;
  EXPECT_LE(et, 0.01) << r.message;
  EXPECT_LE(ea, 0.3) << r.message;
  EXPECT_GT(r.registration.overlap, 0.5);
  EXPECT_NEAR(r.registration.origin_shift, 0.10, 0.01);
  EXPECT_NEAR(r.registration.rotation * 180 / M_PI, 3.0, 0.3);
  EXPECT_GT(r.registration.observability, 0.05);
  EXPECT_LT(r.registration.fit_after, 0.5 * r.registration.fit_before)
      << r.registration.fit_after << " / " << r.registration.fit_before;

  // Control: without registration the error stays in the map.
  FusionOptions off;
  off.registration = false;
  MapFusion g(off);
  g.addScan(roomScan(pa, 1, 1, smallScan(1)));
  const auto r2 = g.addScan(b);
  EXPECT_NEAR((r2.pose.translation() - pb.translation()).norm(), 0.10, 0.001);
}

// A scan whose pose is right keeps it: the alignment cannot fit clearly better than the pose
// itself (min_improvement), so no "correction" moves it along the room's structure.
TEST(FusionRegistration, RightPoseIsKept) {
  MapFusion f;
  const Eigen::Isometry3d pa = pose(3.0, 3.0, 1.0, 0.0);
  const Eigen::Isometry3d pb = pose(4.6, 2.6, 1.1, 0.6);
  ASSERT_EQ(f.addScan(roomScan(pa, 1, 1, smallScan(1))).status, FuseStatus::FUSED);
  const auto r = f.addScan(roomScan(pb, 2, 2, smallScan(2)));
  ASSERT_EQ(r.status, FuseStatus::FUSED) << r.message;
  EXPECT_FALSE(r.registration.accepted);
  EXPECT_NE(r.registration.message.find("no clear improvement"), std::string::npos)
      << r.registration.message;
  EXPECT_GT(r.registration.fit_after, 0.8 * r.registration.fit_before);  // no clear gain
  EXPECT_NEAR((r.pose.translation() - pb.translation()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(angleBetween(r.pose.linear(), pb.linear()), 0.0, 1e-9);
}

TEST(FusionRegistration, ImplausibleCorrectionIsRejected) {
  // Source and target are parallel planes 0.45 m apart: the pose must be kept.
  RegistrationOptions o;
  o.max_translation = 0.3;  // a 0.45 m jump is implausible for a localized slave
  ScanRegistration reg(o);
  std::vector<Eigen::Vector3f> src, tgt;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) {
      src.emplace_back(i * 0.05f, j * 0.05f, 0.0f);
      tgt.emplace_back(i * 0.05f, j * 0.05f, 0.45f);
    }
  const auto r = reg.align(src, tgt);
  EXPECT_FALSE(r.accepted);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(r.correction.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(FusionRegistration, CorridorWithoutEndsIsIllConditioned) {
  // Floor, ceiling and two side walls along x only: nothing fixes x, so no correction.
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 40; ++j) {
      const float x = i * 0.05f, t = j * 0.05f;
      pts.emplace_back(x, t, 0.0f);
      pts.emplace_back(x, t, 2.5f);
      pts.emplace_back(x, 0.0f, t * 1.25f);
      pts.emplace_back(x, 2.0f, t * 1.25f);
    }
  std::vector<Eigen::Vector3f> shifted;
  for (const auto& p : pts) shifted.push_back(p + Eigen::Vector3f(0.1f, 0.0f, 0.02f));
  ScanRegistration reg;
  const auto r = reg.align(shifted, pts, Eigen::Vector3d(5, 1, 1));
  EXPECT_FALSE(r.accepted);
  EXPECT_LT(r.observability, 0.01);
  EXPECT_NE(r.message.find("ill-conditioned"), std::string::npos) << r.message;
}

TEST(FusionOctomap, FastInsertionAgreesWithPlainInsertion) {
  const SyntheticRoom room = SyntheticRoom::standard();
  const Eigen::Isometry3d p = pose(3.0, 3.0, 1.0, 0.3);
  const Scan s = syntheticScan(room, p, smallScan(3));
  const auto pts = transformPoints(s.points, homogeneousTransform(p));
  octomap::Pointcloud pc;
  for (const auto& q : pts) pc.push_back(q.x, q.y, q.z);
  const octomap::point3d origin(3.0f, 3.0f, 1.0f);

  octomap::OcTree plain(0.05), discrete(0.05), fast(0.05), fast2(0.05);
  plain.insertPointCloud(pc, origin);
  discrete.insertPointCloud(pc, origin, -1, false, true);
  const InsertStats st = insertScanFast(fast, pc, origin);
  FastInsertOptions two;
  two.threads = 2;
  insertScanFast(fast2, pc, origin, two);

  EXPECT_EQ(st.points, pc.size());
  EXPECT_LT(st.unique_endpoints, pc.size());  // de-duplication did something
  EXPECT_GT(st.free_updates, st.occupied_updates);
  EXPECT_GE(occupiedAgreement(discrete, fast), 0.999);
  EXPECT_GE(occupiedAgreement(fast, fast2), 1.0);
  EXPECT_GE(occupiedAgreement(plain, fast), 0.99);
  // The free voxels too: the same as insertPointCloud(..., discretize = true).
  EXPECT_GE(freeAgreement(discrete, fast), 0.999);
  EXPECT_GE(freeAgreement(fast, fast2), 1.0);
  EXPECT_GT(discrete.getNumLeafNodes(), 0u);
  // True sensor origin: the space around the sensor is known free, the walls occupied.
  const auto* n = fast.search(origin);
  ASSERT_NE(n, nullptr);
  EXPECT_FALSE(fast.isNodeOccupied(n));
  const auto wall = *std::max_element(pts.begin(), pts.end(),
                                      [](const auto& a, const auto& b) { return a.y < b.y; });
  ASSERT_GT(wall.y, 5.9f);
  const auto* w = fast.search(octomap::point3d(wall.x, wall.y, wall.z));
  ASSERT_NE(w, nullptr);
  EXPECT_TRUE(fast.isNodeOccupied(w));

  // Across scans: a second viewpoint keeps the walls and agrees with the plain map.
  const Eigen::Isometry3d p2 = pose(5.0, 2.0, 1.2, 1.0);
  const auto pts2 =
      transformPoints(syntheticScan(room, p2, smallScan(4)).points, homogeneousTransform(p2));
  octomap::Pointcloud pc2;
  for (const auto& q : pts2) pc2.push_back(q.x, q.y, q.z);
  const octomap::point3d o2(5.0f, 2.0f, 1.2f);
  plain.insertPointCloud(pc2, o2);
  discrete.insertPointCloud(pc2, o2, -1, false, true);
  insertScanFast(fast, pc2, o2);
  EXPECT_GE(occupiedAgreement(plain, fast), 0.99);
  EXPECT_GE(occupiedAgreement(discrete, fast), 0.999);
  EXPECT_GE(freeAgreement(discrete, fast), 0.999);
}

TEST(FusionOctomap, BoundedRangesKeepOccupiedVoxelsNearTheSensor) {
  const SyntheticRoom room = SyntheticRoom::standard();
  const Eigen::Isometry3d p = pose(3.0, 3.0, 1.0, 0.0);
  const auto pts =
      transformPoints(syntheticScan(room, p, smallScan(5)).points, homogeneousTransform(p));
  octomap::Pointcloud pc;
  for (const auto& q : pts) pc.push_back(q.x, q.y, q.z);
  octomap::OcTree full(0.05), ranged(0.05);
  insertScanFast(full, pc, octomap::point3d(3, 3, 1));
  FastInsertOptions o;
  o.max_range = 2.5;
  o.max_free_range = 1.0;
  insertScanFast(ranged, pc, octomap::point3d(3, 3, 1), o);
  // Floor below the sensor (1 m away) is occupied in both; the far wall (5 m) only in full.
  // The floor hit nearest below the sensor and a hit on the x = 8 wall (5 m away).
  ColoredPoint f, x;
  double best = 1e9;
  for (const auto& q : pts) {
    const double d = std::hypot(q.x - 3.0, q.y - 3.0);
    if (q.z < 0.05f && d < best) {
      best = d;
      f = q;
    }
    if (q.x > x.x) x = q;
  }
  ASSERT_LT(best, 1.0);
  ASSERT_GT(x.x, 7.9f);
  const octomap::point3d floor(f.x, f.y, f.z), far_wall(x.x, x.y, x.z);
  ASSERT_NE(ranged.search(floor), nullptr);
  EXPECT_TRUE(ranged.isNodeOccupied(ranged.search(floor)));
  ASSERT_NE(full.search(far_wall), nullptr);
  EXPECT_TRUE(full.isNodeOccupied(full.search(far_wall)));
  const auto* fw = ranged.search(far_wall);
  EXPECT_TRUE(fw == nullptr || !ranged.isNodeOccupied(fw));
}

TEST(FusionMesh, OrganizedScanIsTriangulatedAndCeilingCut) {
  FusionOptions fo;
  fo.registration = false;
  MapFusion f(fo);
  f.addScan(roomScan(pose(3.0, 3.0, 1.0, 0.0), 1, 1, smallScan(1)));
  // 120 x 120 image, most 2x2 blocks on planes: close to 2 triangles per block.
  EXPECT_GT(f.meshTriangleCount(), 119u * 119u);
  const auto cut = f.globalMesh(2.2);
  EXPECT_LT(cut.triangles.size(), f.meshTriangleCount());
  EXPECT_GT(cut.triangles.size(), f.meshTriangleCount() / 3);
  for (const auto& v : cut.vertices) EXPECT_LE(v.z, 2.2f);
  for (const auto& p : f.globalCloud(2.2)) EXPECT_LE(p.z, 2.2f);
  EXPECT_LT(f.globalCloud(2.2).size(), f.pointCount());
  // A given mesh is used as it is.
  Scan s;
  s.task_id = 9;
  s.source = "slave3";
  for (int i = 0; i < 12; ++i) {
    ColoredPoint p;
    p.x = 1.0f + 0.1f * (i % 4);
    p.y = 1.0f + 0.1f * (i / 4);
    s.points.push_back(p);
  }
  s.width = 12;
  s.triangles = {{0, 1, 4}, {1, 5, 4}, {0, 1, 200}};  // the last is out of range: dropped
  const size_t before = f.meshTriangleCount();
  ASSERT_EQ(f.addScan(s).status, FuseStatus::FUSED);
  EXPECT_EQ(f.meshTriangleCount(), before + 2);
}

TEST(FusionMesh, DenseUnorganizedScanIsMeshedOnTheSurfaces) {
  // rosi_capture sends dense clouds (height 1, invalid points dropped).
  Scan s = roomScan(pose(3.0, 3.0, 1.0, 0.2), 1, 1, smallScan(1));
  std::vector<ColoredPoint> dense;
  for (const auto& p : s.points)
    if (p.finite()) dense.push_back(p);
  s.points = dense;
  s.width = static_cast<uint32_t>(dense.size());
  s.height = 1;
  FusionOptions fo;
  fo.registration = false;
  MapFusion f(fo);
  ASSERT_EQ(f.addScan(s).status, FuseStatus::FUSED);
  const TriangleMesh mesh = f.globalMesh();
  // ~2 triangles per vertex on a closed-ish surface; greedy projection leaves some holes.
  EXPECT_GT(mesh.triangles.size(), mesh.vertices.size());
  const SyntheticRoom room = SyntheticRoom::standard();
  ModelErrorEvaluator ev(room.floorPlan(0.05), room.height);
  EXPECT_LT(ev.evaluate(mesh.vertices).mean, 0.02);
  fo.mesh_voxel = 0.0;
  MapFusion off(fo);
  off.addScan(s);
  EXPECT_EQ(off.meshTriangleCount(), 0u);
}

TEST(FusionGrid, MaxEvidenceMerge) {
  EXPECT_EQ(maxEvidence(-1, 0), 0);
  EXPECT_EQ(maxEvidence(100, -1), 100);
  EXPECT_EQ(maxEvidence(0, 100), 100);  // tie goes to occupied
  EXPECT_EQ(maxEvidence(70, 10), 10);
  EXPECT_EQ(maxEvidence(-1, -1), -1);

  OccupancyGrid2D a;  // 1 m x 1 m at 0.1 m, free, one wall cell
  a.resolution = 0.1;
  a.width = a.height = 10;
  a.data.assign(100, 0);
  a.data[5 * 10 + 9] = 100;  // cell (9,5): x in [0.9,1.0]
  OccupancyGrid2D b = a;     // shifted by 0.5 m in x, unknown except a free stripe
  b.origin_x = 0.5;
  b.data.assign(100, -1);
  for (uint32_t r = 0; r < 10; ++r) b.data[r * 10 + 4] = 0;  // x in [0.9, 1.0] -> free
  OccupancyGrid2D c;                                         // invalid: skipped
  c.width = 3;
  const OccupancyGrid2D m = mergeGrids({a, b, c});
  ASSERT_TRUE(m.valid());
  EXPECT_EQ(m.width, 15u);
  EXPECT_EQ(m.height, 10u);
  EXPECT_DOUBLE_EQ(m.origin_x, 0.0);
  EXPECT_EQ(m.valueAt(0.95, 0.55), 100);  // occupied beats free
  EXPECT_EQ(m.valueAt(0.95, 0.15), 0);
  EXPECT_EQ(m.valueAt(1.25, 0.55), -1);  // only b there, unknown
  EXPECT_EQ(m.valueAt(0.25, 0.25), 0);   // only a
  EXPECT_FALSE(mergeGrids({c}).valid());

  // map_server round trip
  const std::string dir = ::testing::TempDir();
  std::string err;
  ASSERT_TRUE(saveMapServer(m, dir + "/merged.pgm", dir + "/merged.yaml", &err)) << err;
  OccupancyGrid2D back;
  ASSERT_TRUE(loadMapServer(dir + "/merged.yaml", &back, &err)) << err;
  EXPECT_EQ(back.width, m.width);
  EXPECT_EQ(back.height, m.height);
  EXPECT_NEAR(back.resolution, 0.1, 1e-9);
  EXPECT_EQ(back.data, m.data);
  EXPECT_FALSE(loadMapServer(dir + "/missing.yaml", &back, &err));
  EXPECT_NE(err.find("missing.yaml"), std::string::npos);
}

TEST(FusionModelError, DistancesToSyntheticRoomSurfaces) {
  const SyntheticRoom room = SyntheticRoom::standard();
  ModelErrorEvaluator ev(room.floorPlan(0.05), room.height);
  ASSERT_TRUE(ev.valid());
  EXPECT_NEAR(ev.pointError({1.0, 0.5, 1.4}), 0.5, 1e-6);    // wall y = 0
  EXPECT_NEAR(ev.pointError({4.0, 3.0, 1.4}), 1.4, 1e-6);    // floor and ceiling
  EXPECT_NEAR(ev.pointError({4.0, 3.0, 0.03}), 0.03, 1e-6);  // floor
  EXPECT_NEAR(ev.pointError({4.0, 3.0, 2.75}), 0.05, 1e-6);  // ceiling
  EXPECT_NEAR(ev.pointError({2.6, 1.7, 1.4}), 0.2, 1e-6);    // pillar face x = 2.4
  // Fused cloud from two exact scans is within noise; shifting it by 4 cm shows as ~4 cm on
  // the floor points.
  FusionOptions fo;
  fo.registration = false;
  MapFusion f(fo);
  f.addScan(roomScan(pose(3.0, 3.0, 1.0, 0.0), 1, 1, smallScan(1)));
  f.addScan(roomScan(pose(5.5, 2.5, 1.1, 0.5), 2, 2, smallScan(2)));
  const auto cloud = f.globalCloud();
  const auto s = ev.evaluate(cloud);
  EXPECT_EQ(s.points, cloud.size());
  EXPECT_LT(s.mean, 0.01);
  std::vector<ColoredPoint> floor_up;
  for (auto p : cloud)
    if (p.z < 0.02 && p.x > 0.5 && p.x < 7.5 && p.y > 0.5 && p.y < 5.5) {
      p.z += 0.04f;
      floor_up.push_back(p);
    }
  ASSERT_GT(floor_up.size(), 500u);
  EXPECT_NEAR(ev.evaluate(floor_up).mean, 0.04, 0.005);
  OccupancyGrid2D empty;
  EXPECT_FALSE(ModelErrorEvaluator(empty, 2.8).valid());
}

// The registration method is parsed once at the boundary (map_fusion's ~registration_method).
TEST(FusionRegistration, MethodNamesRoundTrip) {
  for (const auto m : {RegistrationMethod::kGicp, RegistrationMethod::kPointToPlane,
                       RegistrationMethod::kPointToPoint})
    EXPECT_EQ(parseRegistrationMethod(registrationMethodName(m)), m);
  EXPECT_FALSE(parseRegistrationMethod("GICP").has_value());
  EXPECT_FALSE(parseRegistrationMethod("").has_value());
  EXPECT_FALSE(parseRegistrationMethod("point-to-plane").has_value());
}
