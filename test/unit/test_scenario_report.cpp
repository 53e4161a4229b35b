#include <gtest/gtest.h>

#include "coop_mapping/scenario/report.h"

namespace s = coop_mapping::scenario;

namespace {
s::Grid2D box(int w, int h, int8_t fill) {
  s::Grid2D g;
  g.width = w;
  g.height = h;
  g.resolution = 0.1;
  g.data.assign(size_t(w) * h, fill);
  return g;
}
}  // namespace

TEST(ScenarioReport, PathLength) {
  EXPECT_NEAR(s::pathLength({{0, 0}, {3, 4}, {3, 5}}), 6.0, 1e-12);
  EXPECT_EQ(s::pathLength({}), 0.0);
}

TEST(ScenarioReport, CoverageCountsOnlyTruthFreeCells) {
  s::Grid2D g = box(10, 10, -1);
  // explore the left half (x < 0.5 m)
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 5; ++x) g.data[y * 10 + x] = 0;
  // ground truth: everything free except the column x in [0.9, 1.0)
  auto truth = [](double x, double) { return x < 0.9; };
  EXPECT_NEAR(s::coverageRatio(g, truth), 50.0 / 90.0, 1e-12);
  // an occupied explored cell does not count as covered free space
  g.data[0] = 100;
  EXPECT_NEAR(s::coverageRatio(g, truth), 49.0 / 90.0, 1e-12);
}

TEST(ScenarioReport, OverlapRatio) {
  std::vector<uint8_t> a{1, 1, 0, 0}, b{0, 1, 1, 0};
  EXPECT_NEAR(s::overlapRatio({a, b}), 4.0 / 3.0 - 1.0, 1e-12);
  EXPECT_NEAR(s::overlapRatio({a}), 0.0, 1e-12);
}

TEST(ScenarioReport, ExplorationPictureHasTheGridSize) {
  s::Grid2D g = box(20, 10, 0);
  g.data[5] = 100;
  s::Track t{"master1", true, {{0.1, 0.1}, {1.5, 0.5}}};
  cv::Mat img = s::renderExploration(g, {t}, {}, {{1.0, 0.5}}, {}, 3);
  EXPECT_EQ(img.cols, 60);
  EXPECT_EQ(img.rows, 30);
}

TEST(ScenarioReport, TaskTallyPerOwnerMaster) {
  using coop_mapping::scenario::TaskKey;
  const std::set<TaskKey> all = {{"master1", 1}, {"master1", 2}, {"master2", 1}};
  // master1's task 2 and master2's task 1 scanned; a scan of a task no list holds is ignored.
  const std::set<TaskKey> scanned = {{"master1", 2}, {"master2", 1}, {"master2", 7}};
  const auto t = coop_mapping::scenario::tallyTasks(all, scanned);
  EXPECT_EQ(t.total, 3u);
  EXPECT_EQ(t.done, 2u);
  ASSERT_EQ(t.per_master.size(), 2u);
  EXPECT_EQ(t.per_master.at("master1"), std::make_pair(2, 1));
  EXPECT_EQ(t.per_master.at("master2"), std::make_pair(1, 1));
  const auto none = coop_mapping::scenario::tallyTasks({}, scanned);
  EXPECT_EQ(none.total, 0u);
  EXPECT_EQ(none.done, 0u);
  EXPECT_TRUE(none.per_master.empty());
}
