// Table 7.2 analogue (feature_stability.h) on the small corridor world: every feature is
// scored once per experiment, the good view points (B) and the exploration stops with a sweep
// (C) find nearly all of them, bad arguments give clear errors.
#include <gtest/gtest.h>

#include "coop_mapping/strategy_sim/feature_stability.h"

namespace ss = coop_mapping::strategy_sim;

TEST(StrategySimFeatures, StabilityExperimentsOnTheCorridor) {
  ss::StabilityConfig c;
  c.world = "corridor_30x10";
  std::vector<ss::StabilityRow> rows;
  std::string err;
  ASSERT_TRUE(ss::runStability(c, &rows, &err)) << err;
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& r : rows) {
    EXPECT_GT(r.features, 5) << r.experiment;
    EXPECT_EQ(r.correct + r.occlusion + r.out_of_view, r.features) << r.experiment;
    EXPECT_LE(r.false_detections, 2) << r.experiment;
    EXPECT_GE(r.captures, r.positions) << r.experiment;
  }
  EXPECT_EQ(rows[0].experiment, "A");
  EXPECT_GE(rows[0].positions, 4);                     // a 30 m corridor walked in 5 m stops
  EXPECT_EQ(rows[2].captures, 4 * rows[2].positions);  // a 4-view sweep at every stop
  EXPECT_GE(rows[1].correct, 0.8 * rows[1].features);
  EXPECT_GE(rows[2].correct, 0.8 * rows[2].features);
  EXPECT_GE(rows[2].correct, rows[0].correct);  // sweeps see more than front views
}

TEST(StrategySimFeatures, BadArguments) {
  std::vector<ss::StabilityRow> rows;
  std::string err;
  ss::StabilityConfig c;
  c.segmentation = "hough";
  EXPECT_FALSE(ss::runStability(c, &rows, &err));
  EXPECT_NE(err.find("segmentation"), std::string::npos);
  c = ss::StabilityConfig{};
  c.world = "/nonexistent/world.yaml";
  EXPECT_FALSE(ss::runStability(c, &rows, &err));
  EXPECT_NE(err.find("bad world"), std::string::npos);
  c = ss::StabilityConfig{};
  c.sweep_captures = 0;
  EXPECT_FALSE(ss::runStability(c, &rows, &err));
}
