// model_top.png / model_perspective.png (issue 19): the camera is fitted to the model, so a
// small and a 150 m model both fill the picture; the ceiling is cut; the colours follow the
// height or the texture.
#include <gtest/gtest.h>

#include <random>

#include "coop_mapping/scenario/model_pictures.h"

namespace s = coop_mapping::scenario;

namespace {

// Walls of a row of `rooms` rooms (each room_x x size_y) as points every `step` m from the floor
// to `height`, a floor every 0.5 m and a ceiling at `height` + 0.2 (above any sensible cut).
std::vector<s::ColoredPoint> building(double x0, double y0, int rooms, double room_x, double size_y,
                                      double height, double step) {
  std::vector<s::ColoredPoint> pts;
  auto wall = [&](double ax, double ay, double bx, double by) {
    const double len = std::hypot(bx - ax, by - ay);
    for (double l = 0; l <= len; l += step)
      for (double z = 0; z <= height; z += step)
        pts.push_back({static_cast<float>(ax + (bx - ax) * l / len),
                       static_cast<float>(ay + (by - ay) * l / len), static_cast<float>(z), 180,
                       180, 180});
  };
  const double size_x = rooms * room_x;
  wall(x0, y0, x0 + size_x, y0);
  wall(x0, y0 + size_y, x0 + size_x, y0 + size_y);
  for (int r = 0; r <= rooms; ++r) wall(x0 + r * room_x, y0, x0 + r * room_x, y0 + size_y);
  for (double x = x0; x <= x0 + size_x; x += 0.5)
    for (double y = y0; y <= y0 + size_y; y += 0.5) {
      pts.push_back({static_cast<float>(x), static_cast<float>(y), 0.f, 120, 120, 120});
      pts.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(height + 0.2),
                     255, 255, 255});
    }
  return pts;
}

// The picture's long side is the requested one and the model covers at least half of the
// picture's width or height; nothing of the model touches the border (it is all inside).
void expectFramed(const cv::Mat& img, int long_side, const char* what) {
  SCOPED_TRACE(what);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(std::max(img.cols, img.rows), long_side);
  const cv::Rect box = s::contentBox(img);
  ASSERT_GT(box.area(), 0) << "empty picture";
  EXPECT_TRUE(box.width >= 0.5 * img.cols || box.height >= 0.5 * img.rows)
      << "model " << box.width << " x " << box.height << " px in " << img.cols << " x " << img.rows;
  EXPECT_GT(box.x, 0);
  EXPECT_GT(box.y, 0);
  EXPECT_LT(box.x + box.width, img.cols);
  EXPECT_LT(box.y + box.height, img.rows);
  // Not a few stray pixels: at least 2 % of the picture is model.
  int lit = 0;
  const cv::Vec3b bg = img.at<cv::Vec3b>(0, 0);
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) lit += img.at<cv::Vec3b>(v, u) != bg ? 1 : 0;
  EXPECT_GT(lit, 0.02 * img.total());
}

}  // namespace

TEST(ModelPictures, SmallModelFillsBothPictures) {
  // Three 4 x 5 m rooms far from the world's origin (the picture must not assume the origin).
  auto pts = building(40.0, -25.0, 3, 4.0, 5.0, 2.6, 0.05);
  s::ModelPictureOptions o;
  o.cut_z = 2.6;
  expectFramed(s::renderModelTop(pts, o), 1600, "top");
  expectFramed(s::renderModelPerspective(pts, o), 1600, "perspective");
}

TEST(ModelPictures, LargeModelFillsBothPictures) {
  // A 150 m x 20 m building of 15 rooms.
  auto pts = building(-75.0, 0.0, 15, 10.0, 20.0, 3.0, 0.1);
  s::ModelPictureOptions o;
  o.cut_z = 2.8;
  expectFramed(s::renderModelTop(pts, o), 1600, "top");
  expectFramed(s::renderModelPerspective(pts, o), 1600, "perspective");
}

TEST(ModelPictures, StrayPointsDoNotShrinkTheModel) {
  auto pts = building(0.0, 0.0, 2, 5.0, 5.0, 2.5, 0.05);
  // Three points seen through a window 200 m away.
  for (int i = 0; i < 3; ++i) pts.push_back({200.f + i, -150.f, 1.f, 180, 180, 180});
  s::ModelPictureOptions o;
  o.cut_z = 2.5;
  const s::ModelBounds b = s::modelBounds(pts, o);
  EXPECT_LT(b.hi.x(), 10.5);
  EXPECT_GT(b.lo.y(), -0.5);
  const cv::Mat top = s::renderModelTop(pts, o);
  const cv::Rect box = s::contentBox(top);
  EXPECT_GE(box.width, 0.5 * top.cols);
}

TEST(ModelPictures, CeilingIsCut) {
  // Only the ceiling (z = 2.8) and a cut at 2.5: nothing to draw.
  auto pts = building(0.0, 0.0, 1, 5.0, 5.0, 2.6, 0.05);
  std::vector<s::ColoredPoint> ceiling;
  for (const auto& p : pts)
    if (p.z > 2.7f) ceiling.push_back(p);
  ASSERT_FALSE(ceiling.empty());
  s::ModelPictureOptions o;
  o.cut_z = 2.5;
  EXPECT_FALSE(s::modelBounds(ceiling, o).valid());
  EXPECT_EQ(s::contentBox(s::renderModelTop(ceiling, o)).area(), 0);
  EXPECT_EQ(s::contentBox(s::renderModelPerspective(ceiling, o)).area(), 0);
  // With the walls, the ceiling's white never shows in texture colours.
  o.colour_by_height = false;
  const cv::Mat top = s::renderModelTop(pts, o);
  int white = 0;
  for (int v = 0; v < top.rows; ++v)
    for (int u = 0; u < top.cols; ++u) white += top.at<cv::Vec3b>(v, u) == cv::Vec3b(255, 255, 255);
  EXPECT_EQ(white, 0);
}

TEST(ModelPictures, ColoursFollowHeightOrTexture) {
  // A low red patch (z = 0) and a high red patch (z = 2) side by side, seen from above,
  // sampled every 2 cm (the fused cloud's voxel), closer than the drawn point size.
  std::vector<s::ColoredPoint> pts;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) {
      pts.push_back({i * 0.02f, j * 0.02f, 0.f, 255, 0, 0});
      pts.push_back({3.f + i * 0.02f, j * 0.02f, 2.f, 255, 0, 0});
    }
  s::ModelPictureOptions o;
  o.cut_z = 2.5;
  o.long_side_px = 800;
  cv::Mat top = s::renderModelTop(pts, o);
  const int row = top.rows / 2;
  const cv::Vec3b low = top.at<cv::Vec3b>(row, top.cols / 6);
  const cv::Vec3b high = top.at<cv::Vec3b>(row, top.cols * 5 / 6);
  EXPECT_GT(low[0], low[2]);    // turbo: the floor is blue (BGR)
  EXPECT_GT(high[2], high[0]);  // the top is red
  o.colour_by_height = false;
  top = s::renderModelTop(pts, o);
  const cv::Vec3b tex = top.at<cv::Vec3b>(row, top.cols / 6);
  EXPECT_EQ(tex, cv::Vec3b(0, 0, 255));
}

TEST(ModelPictures, NoPointsGiveASmallEmptyPicture) {
  s::ModelPictureOptions o;
  const std::vector<s::ColoredPoint> none;
  const cv::Mat top = s::renderModelTop(none, o);
  EXPECT_EQ(top.cols, 64);
  EXPECT_EQ(s::contentBox(top).area(), 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<s::ColoredPoint> bad = {{nan, 0.f, 0.f}, {0.f, nan, 1.f}};
  EXPECT_EQ(s::contentBox(s::renderModelPerspective(bad, o)).area(), 0);
}
