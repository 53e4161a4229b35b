// The global mesh's per-scan triangulation (issue 19): the scan-order triangulation of Fig.
// 6.28 on the organized range image (fusion::triangulateOrganized) is the rosi library's
// (rosi::triangulate) triangle for triangle, agrees with pcl::OrganizedFastMesh on the same
// organized cloud, and is what MapFusion builds from a dense cloud with its image layout.
#include <gtest/gtest.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/organized_fast_mesh.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "coop_mapping/fusion/map_fusion.h"
#include "coop_mapping/fusion/scan.h"
#include "coop_mapping/rosi/synthetic_scene.h"
#include "coop_mapping/rosi/triangulation.h"

using namespace coop_mapping;
using Tri = std::array<uint32_t, 3>;

namespace {

// A RoSi II scan (6.5.1: 120 lines x 401 points, the 100 deg cone about the rosi x axis) of
// a room corner ahead: floor, far wall, side wall, a cabinet and a pillar (walls at many
// incidences, depth steps); no ceiling, so the upper rays have no return.
rosi::RangeImage roomImage() {
  rosi::SyntheticScene scene;
  auto box = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& size, double yaw,
                 const cv::Vec3b& bgr) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translation() = c;
    p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    scene.addBox(p, size, bgr);
  };
  box({3.0, 0.0, -1.05}, {10.0, 10.0, 0.1}, 0.0, {150, 150, 150});  // floor
  box({6.1, 0.0, 0.4}, {0.2, 8.0, 2.8}, 0.0, {180, 180, 180});      // far wall
  box({3.0, 3.1, 0.4}, {6.0, 0.2, 2.8}, 0.0, {170, 180, 190});      // side wall
  box({2.0, 1.5, -0.3}, {0.8, 0.5, 1.4}, 0.4, {40, 90, 200});       // cabinet
  scene.addCylinder({3.5, -1.0, -1.0}, 0.25, 2.8, {60, 200, 60});   // pillar
  rosi::ScanSpec spec;
  spec.noise_sigma = 0.005;
  rosi::RangeImage img;
  std::string err;
  EXPECT_TRUE(
      rosi::assembleRangeImage(scene.scan(spec), rosi::GeometryConfig(), &img, nullptr, &err))
      << err;
  return img;
}

// The organized cloud of the image (NaN where no return), as fusion::Scan holds it.
std::vector<fusion::ColoredPoint> organized(const rosi::RangeImage& img) {
  std::vector<fusion::ColoredPoint> pts(img.size());
  for (size_t k = 0; k < img.size(); ++k) {
    auto& p = pts[k];
    if (!img.valid[k]) {
      p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    p.x = img.points[k].x();
    p.y = img.points[k].y();
    p.z = img.points[k].z();
  }
  return pts;
}

Eigen::Vector3f at(const std::vector<fusion::ColoredPoint>& pts, uint32_t i) {
  return {pts[i].x, pts[i].y, pts[i].z};
}

Tri sorted(Tri t) {
  std::sort(t.begin(), t.end());
  return t;
}

// Distance from p to triangle (a, b, c) (closest point by regions, Ericson 5.1.5).
float pointTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                    const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const float denom = 1.f / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// Fraction of the triangles of `from` whose centroid lies within `tol` of the surface of `to`
// (triangles of the same image; those of the quad and its 8 neighbours are searched, which
// can only overestimate the distance).
double centroidsNear(const std::vector<Tri>& from, const std::vector<Tri>& to,
                     const std::vector<fusion::ColoredPoint>& pts, uint32_t width, uint32_t height,
                     float tol) {
  std::vector<std::vector<uint32_t>> by_quad(static_cast<size_t>(width) * height);
  for (uint32_t i = 0; i < to.size(); ++i)
    by_quad[*std::min_element(to[i].begin(), to[i].end())].push_back(i);
  size_t near = 0;
  for (const auto& t : from) {
    const Eigen::Vector3f g = (at(pts, t[0]) + at(pts, t[1]) + at(pts, t[2])) / 3.f;
    const uint32_t q = *std::min_element(t.begin(), t.end());
    const int r0 = static_cast<int>(q / width), c0 = static_cast<int>(q % width);
    float best = std::numeric_limits<float>::max();
    for (int r = r0 - 1; r <= r0 + 1; ++r)
      for (int c = c0 - 1; c <= c0 + 1; ++c) {
        if (r < 0 || c < 0 || r >= static_cast<int>(height) || c >= static_cast<int>(width))
          continue;
        for (uint32_t i : by_quad[static_cast<size_t>(r) * width + c]) {
          const Tri& o = to[i];
          best = std::min(best, pointTriangle(g, at(pts, o[0]), at(pts, o[1]), at(pts, o[2])));
        }
      }
    near += best <= tol ? 1 : 0;
  }
  return from.empty() ? 0.0 : static_cast<double>(near) / from.size();
}

}  // namespace

TEST(FusionMesh, ScanOrderTriangulationIsTheRosiOne) {
  const rosi::RangeImage img = roomImage();
  const auto pts = organized(img);
  const auto ours = fusion::triangulateOrganized(pts, img.cols, img.rows);
  const rosi::Mesh thesis = rosi::triangulate(img, rosi::TriangulationConfig());
  ASSERT_GT(thesis.triangles.size(), 40000u);
  std::set<Tri> a, b;
  for (const auto& t : ours) a.insert(sorted(t));
  for (const auto& t : thesis.triangles) b.insert(sorted(t));
  EXPECT_EQ(a, b);
  // Every non-degenerate triangle faces the scanner at the origin.
  size_t checked = 0, facing = 0;
  for (const auto& t : ours) {
    const Eigen::Vector3f p0 = at(pts, t[0]);
    const Eigen::Vector3f n = (at(pts, t[1]) - p0).cross(at(pts, t[2]) - p0);
    if (n.norm() < 1e-6f) continue;
    ++checked;
    facing += n.dot(-(p0 + at(pts, t[1]) + at(pts, t[2]))) > 0.f ? 1 : 0;
  }
  EXPECT_GT(checked, ours.size() * 9 / 10);
  EXPECT_EQ(facing, checked);
}

TEST(FusionMesh, ScanOrderTriangulationAgreesWithOrganizedFastMesh) {
  const rosi::RangeImage img = roomImage();
  const auto pts = organized(img);
  const auto ours = fusion::triangulateOrganized(pts, img.cols, img.rows);

  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->width = img.cols;
  cloud->height = img.rows;
  cloud->is_dense = false;
  for (const auto& p : pts) cloud->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  cloud->width = img.cols;  // push_back makes the cloud 1 x n
  cloud->height = img.rows;
  pcl::OrganizedFastMesh<pcl::PointXYZ> ofm;
  ofm.setInputCloud(cloud);
  ofm.setTrianglePixelSize(1);
  // The same diagonal as Fig. 6.28's quads. Depth steps: OrganizedFastMesh's default shadow
  // test (an edge within 12.5 deg of the line of sight is dropped) also drops the floor seen
  // at grazing incidence (6 % fewer triangles here); its range-dependent edge limit with the
  // thesis' numbers (an edge up to 0.05 m + 0.10 x range, the bound a depth step of the
  // variable range threshold exceeds) is the like-for-like rule.
  ofm.setTriangulationType(pcl::OrganizedFastMesh<pcl::PointXYZ>::TRIANGLE_LEFT_CUT);
  ofm.setAngleTolerance(0.f);
  ofm.setMaxEdgeLength(0.05f, 0.10f, 0.f);
  ofm.setViewpoint(Eigen::Vector3f::Zero());
  std::vector<pcl::Vertices> polygons;
  ofm.reconstruct(polygons);
  std::vector<Tri> theirs;
  for (const auto& v : polygons) {
    ASSERT_EQ(v.vertices.size(), 3u);
    theirs.push_back({static_cast<uint32_t>(v.vertices[0]), static_cast<uint32_t>(v.vertices[1]),
                      static_cast<uint32_t>(v.vertices[2])});
  }
  ASSERT_GT(ours.size(), 40000u);
  // Same triangle count within 3 %.
  const double ratio = static_cast<double>(ours.size()) / theirs.size();
  EXPECT_NEAR(ratio, 1.0, 0.03) << ours.size() << " vs " << theirs.size();
  // The same surface: >= 98 % of either mesh's triangle centres within 1 cm of the other mesh.
  const double a = centroidsNear(ours, theirs, pts, img.cols, img.rows, 0.01f);
  const double b = centroidsNear(theirs, ours, pts, img.cols, img.rows, 0.01f);
  EXPECT_GE(a, 0.98);
  EXPECT_GE(b, 0.98);
  std::printf("scan order %zu triangles, OrganizedFastMesh %zu; centres within 1 cm: %.4f / %.4f\n",
              ours.size(), theirs.size(), a, b);
}

TEST(FusionMesh, DenseCloudWithItsLayoutIsMeshedInScanOrder) {
  // What rosi_capture sends: the valid points only, plus the validity mask of the image.
  const rosi::RangeImage img = roomImage();
  const auto pts = organized(img);
  std::vector<fusion::ColoredPoint> dense;
  std::vector<uint8_t> mask((img.size() + 7) / 8, 0);
  for (size_t k = 0; k < img.size(); ++k) {
    if (!img.valid[k]) continue;
    dense.push_back(pts[k]);
    mask[k / 8] |= static_cast<uint8_t>(1u << (k % 8));
  }
  ASSERT_LT(dense.size(), img.size());  // some cells without a return (the layout matters)
  std::vector<fusion::ColoredPoint> back;
  std::string err;
  ASSERT_TRUE(fusion::organizeScan(dense, img.cols, img.rows, mask, &back, &err)) << err;
  ASSERT_EQ(back.size(), pts.size());
  for (size_t k = 0; k < pts.size(); ++k) {
    ASSERT_EQ(back[k].finite(), pts[k].finite()) << k;
    if (pts[k].finite()) {
      ASSERT_EQ(back[k].x, pts[k].x);
    }
  }

  fusion::FusionOptions fo;
  fo.registration = false;
  fusion::MapFusion f(fo);
  fusion::Scan s;
  s.source = "slave1";
  s.task_id = 1;
  s.points = back;
  s.width = img.cols;
  s.height = img.rows;
  s.pose.translation() = Eigen::Vector3d(10.0, 5.0, 1.0);
  ASSERT_EQ(f.addScan(s).status, fusion::FuseStatus::FUSED);
  const auto expect = fusion::triangulateOrganized(pts, img.cols, img.rows);
  EXPECT_EQ(f.meshTriangleCount(), expect.size());
  // The mesh is carried into the map by the scan's T: its vertices are the transformed points.
  const fusion::TriangleMesh mesh = f.globalMesh();
  const auto& v = mesh.vertices[mesh.triangles.front()[0]];
  bool found = false;
  for (const auto& p : dense)
    found |= std::abs(p.x + 10.0f - v.x) < 1e-4f && std::abs(p.y + 5.0f - v.y) < 1e-4f &&
             std::abs(p.z + 1.0f - v.z) < 1e-4f;
  EXPECT_TRUE(found);
}

TEST(FusionMesh, BadLayoutIsRejectedWithAReason) {
  std::vector<fusion::ColoredPoint> dense(5), out;
  std::string err;
  EXPECT_FALSE(fusion::organizeScan(dense, 4, 4, {0xff}, &out, &err));  // 1 byte, 2 needed
  EXPECT_NE(err.find("2 expected"), std::string::npos) << err;
  EXPECT_FALSE(fusion::organizeScan(dense, 4, 4, {0x0f, 0x00}, &out, &err));  // 4 cells, 5 pts
  EXPECT_NE(err.find("marks 4 cells"), std::string::npos) << err;
  EXPECT_FALSE(fusion::organizeScan(dense, 0, 4, {}, &out, &err));
  EXPECT_NE(err.find("no cells"), std::string::npos) << err;
  EXPECT_TRUE(fusion::organizeScan(dense, 4, 4, {0x1f, 0x00}, &out, &err)) << err;
  EXPECT_EQ(out.size(), 16u);
}

TEST(FusionMesh, DepthStepIsNotBridged) {
  // 10 x 10 image: the left half a plane at 2 m, the right half at 4 m (x ahead).
  std::vector<fusion::ColoredPoint> pts;
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 10; ++c) {
      const float d = c < 5 ? 2.f : 4.f;
      fusion::ColoredPoint p;
      p.x = d;
      p.y = d * 0.01f * (c - 5);
      p.z = d * 0.01f * (r - 5);
      pts.push_back(p);
    }
  const auto tris = fusion::triangulateOrganized(pts, 10, 10);
  EXPECT_EQ(tris.size(), 2u * 9 * 8);  // every quad but the 9 across the step
  for (const auto& t : tris) {
    const bool near = pts[t[0]].x < 3.f;
    EXPECT_EQ(pts[t[1]].x < 3.f, near);
    EXPECT_EQ(pts[t[2]].x < 3.f, near);
  }
}
