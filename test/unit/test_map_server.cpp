// The one map_server loader (common/map_server.h): trinary cells, y up, negate, validation.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "coop_mapping/common/map_server.h"

using coop_mapping::loadMapServer;
using coop_mapping::MapServerMap;

namespace {

std::string tempDir() {
  char tmpl[] = "/tmp/test_map_server_XXXXXX";
  const char* d = mkdtemp(tmpl);
  return d ? d : "/tmp";
}

void writeFile(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// 3 x 2 image: top row black (occupied), grey (unknown), white (free); bottom row white.
void writeImage(const std::string& path) {
  cv::Mat img(2, 3, CV_8U, cv::Scalar(254));
  img.at<uint8_t>(0, 0) = 0;
  img.at<uint8_t>(0, 1) = 205;
  ASSERT_TRUE(cv::imwrite(path, img));
}

}  // namespace

TEST(MapServer, TrinaryCellsWithTheImageBottomAsRowZero) {
  const std::string d = tempDir();
  writeImage(d + "/m.pgm");
  writeFile(d + "/m.yaml",
            "image: m.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  MapServerMap m;
  std::string err;
  ASSERT_TRUE(loadMapServer(d + "/m.yaml", &m, &err)) << err;
  EXPECT_EQ(m.width, 3);
  EXPECT_EQ(m.height, 2);
  EXPECT_DOUBLE_EQ(m.resolution, 0.5);
  EXPECT_DOUBLE_EQ(m.origin.x(), -1.0);
  EXPECT_DOUBLE_EQ(m.origin.y(), 2.0);
  EXPECT_EQ(m.image_path, d + "/m.pgm");
  EXPECT_EQ(m.at(0, 1), MapServerMap::kOccupied);  // the image's top row is y = 1
  EXPECT_EQ(m.at(1, 1), MapServerMap::kUnknown);
  EXPECT_EQ(m.at(2, 1), MapServerMap::kFree);
  for (int x = 0; x < 3; ++x) EXPECT_EQ(m.at(x, 0), MapServerMap::kFree);
}

TEST(MapServer, NegateSwapsBlackAndWhite) {
  const std::string d = tempDir();
  writeImage(d + "/m.pgm");
  writeFile(d + "/m.yaml", "image: m.pgm\nresolution: 0.1\nnegate: 1\n");
  MapServerMap m;
  std::string err;
  ASSERT_TRUE(loadMapServer(d + "/m.yaml", &m, &err)) << err;
  EXPECT_EQ(m.at(0, 1), MapServerMap::kFree);
  EXPECT_EQ(m.at(2, 1), MapServerMap::kOccupied);
  EXPECT_DOUBLE_EQ(m.origin.x(), 0.0);  // origin is optional
}

TEST(MapServer, BadInputNamesTheFileAndTheField) {
  const std::string d = tempDir();
  writeImage(d + "/m.pgm");
  const struct {
    const char* yaml;
    const char* field;
  } cases[] = {
      {"resolution: 0.1\n", "image: missing"},
      {"image: m.pgm\n", "resolution: missing"},
      {"image: m.pgm\nresolution: 0\n", "resolution: must be in (0, 10]"},
      {"image: m.pgm\nresolution: abc\n", "resolution: not a number"},
      {"image: m.pgm\nresolution: 0.1\norigin: [1]\n", "origin: expected a list"},
      {"image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0.5]\n", "origin: a rotated map"},
      {"image: m.pgm\nresolution: 0.1\nfree_thresh: 0.7\n",
       "free_thresh: must be in [0, occupied_thresh)"},
      {"image: m.pgm\nresolution: 0.1\noccupied_thresh: 1.5\n",
       "occupied_thresh: must be in (0, 1]"},
      {"image: m.pgm\nresolution: 0.1\nnegate: maybe\n", "negate: expected 0 or 1"},
      {"image: none.pgm\nresolution: 0.1\n", "image: file not found"},
  };
  for (const auto& c : cases) {
    writeFile(d + "/bad.yaml", c.yaml);
    MapServerMap m;
    std::string err;
    EXPECT_FALSE(loadMapServer(d + "/bad.yaml", &m, &err)) << c.yaml;
    EXPECT_NE(err.find(d + "/bad.yaml: " + c.field), std::string::npos) << err;
  }
  writeFile(d + "/garbage.pgm", "not an image");
  writeFile(d + "/bad.yaml", "image: garbage.pgm\nresolution: 0.1\n");
  MapServerMap m;
  std::string err;
  EXPECT_FALSE(loadMapServer(d + "/bad.yaml", &m, &err));
  EXPECT_NE(err.find("image: cannot decode"), std::string::npos) << err;
  EXPECT_FALSE(loadMapServer(d + "/no_such.yaml", &m, &err));
  EXPECT_NE(err.find("no_such.yaml"), std::string::npos) << err;
}
