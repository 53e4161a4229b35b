// RoSi geometry (thesis 6.5.1): hand-computed points with the in-line rotation term, the
// default range image size, dropped returns and malformed lines.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "coop_mapping/rosi/range_image.h"
#include "coop_mapping/rosi/synthetic_scene.h"

using namespace coop_mapping::rosi;

namespace {

LineData makeLine(uint32_t index, double beta) {
  LineData l;
  l.scan_id = 7;
  l.line_index = index;
  l.rotation_angle = beta;
  l.rotation_speed = M_PI / 6.0;  // half a turn in 6 s
  l.line_duration = 0.02;         // t_s = 20 ms
  l.angle_min = static_cast<float>(-50.0 * M_PI / 180.0);
  l.angle_increment = static_cast<float>(0.25 * M_PI / 180.0);
  l.range_max = 80.0f;
  l.ranges.assign(401, 5.0f);
  l.intensities.assign(401, 0.3f);
  return l;
}

}  // namespace

TEST(RosiGeometry, RotationTermMatchesThesisForm) {
  const LineData l = makeLine(0, 0.1);
  const double RG = l.rotation_speed, ts = l.line_duration;
  const double beta_end = 0.1 + RG * ts;
  for (int i : {0, 1, 137, 200, 399, 400}) {
    // 6.5.1: beta - (400 - i) RG t_s / 400, beta = angle after the line.
    EXPECT_NEAR(rotationAngleAt(l, i), beta_end - (400 - i) * RG * ts / 400.0, 1e-12) << i;
  }
  EXPECT_DOUBLE_EQ(rotationAngleAt(l, 0), 0.1);
  EXPECT_NEAR(rotationAngleAt(l, 400) - 0.1, M_PI / 6.0 * 0.02, 1e-12);  // 0.6 deg per line
}

TEST(RosiGeometry, HandComputedPointsIncludingRotation) {
  LineData l = makeLine(0, 0.1);
  l.ranges[0] = 2.0f;
  l.ranges[100] = 3.0f;
  l.ranges[400] = 2.5f;
  l.ranges[200] = 4.0f;
  GeometryConfig cfg;
  RangeImage img;
  AssemblyStats st;
  std::string err;
  ASSERT_TRUE(assembleRangeImage({l}, cfg, &img, &st, &err)) << err;
  ASSERT_EQ(img.rows, 1);
  ASSERT_EQ(img.cols, 401);
  // Hand-computed: alpha_i = -50 deg + i * 0.25 deg, beta_i = 0.1 + i/400 * (pi/6) * 0.02,
  // p = r (cos a, sin a cos b, sin a sin b).
  const struct {
    int i;
    double x, y, z;
  } expect[] = {{0, 1.2855752193730787, -1.5244348233829377, -0.15295366811976877},
                {100, 2.7189233611099497, -1.2611850988039495, -0.1298764911962329},
                {400, 1.6069690242163484, 1.9034369248274976, 0.2111360424285649},
                {200, 4.0, 0.0, 0.0}};
  for (const auto& e : expect) {
    const Eigen::Vector3f& p = img.points[img.index(0, e.i)];
    EXPECT_NEAR(p.x(), e.x, 2e-6) << e.i;
    EXPECT_NEAR(p.y(), e.y, 2e-6) << e.i;
    EXPECT_NEAR(p.z(), e.z, 2e-6) << e.i;
  }
  // Without the rotation term point 400 would sit 0.6 deg off: 2.5 m * sin(50) * 0.0105 rad.
  const Eigen::Vector3d no_comp = rosiPoint(50.0 * M_PI / 180.0, 0.1, 2.5);
  EXPECT_GT((img.points[img.index(0, 400)].cast<double>() - no_comp).norm(), 0.019);
}

TEST(RosiGeometry, DefaultConfigurationGives48000Points) {
  SyntheticScene scene;  // a closed room: every beam returns
  scene.addRoom({-6, -5, -0.8}, {8, 5, 2.2}, {200, 200, 200});
  ScanSpec spec;  // 100 deg, 0.25 deg, 20 Hz, half a turn in 6 s
  const auto lines = scene.scan(spec);
  ASSERT_EQ(lines.size(), 120u);  // 6 s x 20 Hz
  RangeImage img;
  AssemblyStats st;
  std::string err;
  ASSERT_TRUE(assembleRangeImage(lines, GeometryConfig(), &img, &st, &err)) << err;
  EXPECT_EQ(img.rows, 120);
  EXPECT_EQ(img.cols, 401);
  // The thesis counts 6 x 20 x 400 = 48,000 (400 steps per line); 401 beams give 48,120.
  EXPECT_EQ(img.validCount(), 120u * 401u);
  EXPECT_GE(img.validCount(), 48000u);
  EXPECT_NEAR(img.row_beta.back() - img.row_beta.front(), M_PI * 119.0 / 120.0, 1e-9);
  // Every point lies on the room's surfaces (within float rounding).
  for (size_t k = 0; k < img.size(); k += 97) {
    const Eigen::Vector3f& p = img.points[k];
    const double d =
        std::min<double>({std::abs(p.x() + 6), std::abs(p.x() - 8), std::abs(p.y() + 5),
                          std::abs(p.y() - 5), std::abs(p.z() + 0.8), std::abs(p.z() - 2.2)});
    EXPECT_LT(d, 1e-4) << k;
  }
}

TEST(RosiGeometry, NoReturnAndMaxRangeAreDropped) {
  LineData l = makeLine(3, 0.0);
  l.ranges[10] = 80.0f;                                    // max range = no return
  l.ranges[11] = std::numeric_limits<float>::quiet_NaN();  // no return
  l.ranges[12] = 0.0f;                                     // no return
  l.ranges[13] = std::numeric_limits<float>::infinity();
  l.ranges[14] = 79.5f;  // a real far return
  RangeImage img;
  AssemblyStats st;
  std::string err;
  ASSERT_TRUE(assembleRangeImage({l}, GeometryConfig(), &img, &st, &err)) << err;
  EXPECT_EQ(st.no_return, 4u);
  EXPECT_EQ(img.validCount(), 397u);
  for (int c = 10; c <= 13; ++c) EXPECT_EQ(img.valid[img.index(0, c)], 0) << c;
  EXPECT_EQ(img.valid[img.index(0, 14)], 1);
  GeometryConfig eight;  // the thesis' 8 m range images
  eight.max_range = 8.0;
  l.ranges[20] = 9.0f;
  ASSERT_TRUE(assembleRangeImage({l}, eight, &img, &st, &err)) << err;
  EXPECT_EQ(img.valid[img.index(0, 20)], 0);
  EXPECT_EQ(img.valid[img.index(0, 14)], 0);
}

TEST(RosiGeometry, LinesAreSortedByIndex) {
  std::vector<LineData> lines = {makeLine(2, 0.2), makeLine(0, 0.0), makeLine(1, 0.1)};
  RangeImage img;
  std::string err;
  ASSERT_TRUE(assembleRangeImage(lines, GeometryConfig(), &img, nullptr, &err)) << err;
  EXPECT_DOUBLE_EQ(img.row_beta[0], 0.0);
  EXPECT_DOUBLE_EQ(img.row_beta[2], 0.2);
  EXPECT_NEAR(img.rotation_per_row, 0.1, 1e-12);
}

TEST(RosiGeometry, MalformedLinesAreRejectedWithAReason) {
  GeometryConfig cfg;
  std::string err;
  LineData shortl = makeLine(0, 0.0);
  shortl.ranges.resize(300);
  shortl.intensities.resize(300);
  EXPECT_FALSE(validateLine(shortl, cfg, &err));
  EXPECT_NE(err.find("300 ranges, expected 401"), std::string::npos) << err;

  LineData nobeta = makeLine(0, std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(validateLine(nobeta, cfg, &err));
  EXPECT_NE(err.find("rotation angle"), std::string::npos) << err;

  LineData nospeed = makeLine(0, 0.0);
  nospeed.rotation_speed = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(validateLine(nospeed, cfg, &err));
  EXPECT_NE(err.find("rotation speed"), std::string::npos) << err;

  LineData badint = makeLine(0, 0.0);
  badint.intensities.resize(10);
  EXPECT_FALSE(validateLine(badint, cfg, &err));
  EXPECT_NE(err.find("intensities"), std::string::npos) << err;

  LineData noinc = makeLine(0, 0.0);
  noinc.angle_increment = 0.0f;
  EXPECT_FALSE(validateLine(noinc, cfg, &err));

  // A bad line inside a scan fails the whole assembly with its reason.
  RangeImage img;
  EXPECT_FALSE(assembleRangeImage({makeLine(0, 0.0), shortl}, cfg, &img, nullptr, &err));
  EXPECT_NE(err.find("expected 401"), std::string::npos) << err;
  EXPECT_FALSE(assembleRangeImage({makeLine(0, 0.0), makeLine(0, 0.1)}, cfg, &img, nullptr, &err));
  EXPECT_NE(err.find("duplicate"), std::string::npos) << err;
  EXPECT_FALSE(assembleRangeImage({}, cfg, &img, nullptr, &err));
  LineData other = makeLine(1, 0.1);
  other.scan_id = 8;
  EXPECT_FALSE(assembleRangeImage({makeLine(0, 0.0), other}, cfg, &img, nullptr, &err));
}
