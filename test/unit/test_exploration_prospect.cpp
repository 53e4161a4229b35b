// Prospect values (thesis 4.2, eq. 4.2-4.7), the worked example of 4.2.4 and the baselines.
#include <gtest/gtest.h>

#include <cmath>

#include "coop_mapping/exploration/prospect.h"
#include "exploration_test_util.h"

using namespace coop_mapping::exploration;
using testing_util::uniformGrid;

namespace {
const double kS2 = std::sqrt(2.0);

FrontierRegion regionAt(const OccupancyGrid& g, Cell c) {
  FrontierRegion r;
  r.cells = {c};
  r.target = c;
  r.target_world = g.cellToWorld(c);
  r.centroid = r.target_world;
  return r;
}

DistanceTransform openDt(const OccupancyGrid& g, Cell from) {
  DistanceTransform dt;
  TraversabilityParams tp;
  tp.robot_radius = 0.0;
  dt.compute(g, tp, {from});
  return dt;
}
}  // namespace

TEST(ExplorationProspect, LocalizabilityCountsOnlyVisibleFeaturesNearerIsBetter) {
  auto g = uniformGrid(100, 100, 0.1, -1.0f);
  for (int y = 40; y < 60; ++y) g.setLogOdds(50, y, 1.0f);  // wall x = 5.0..5.1, y = 4..6
  LocalizabilityParams lp;
  lp.visibility_range = 6.0;
  lp.los_tolerance = 0.2;
  const Point2D from{3.05, 5.05};
  const Landmark2D near{4.05, 5.05, 1.0};    // 1 m, in sight
  const Landmark2D behind{7.05, 5.05, 1.0};  // 4 m, behind the wall
  const Landmark2D side{3.05, 8.05, 1.0};    // 3 m, in sight
  const Landmark2D far{3.05, 9.95, 1.0};     // 4.9 m
  EXPECT_NEAR(featureVisibility(g, from, near, lp), 1.0 - 1.0 / 6.0, 1e-9);
  EXPECT_DOUBLE_EQ(featureVisibility(g, from, behind, lp), 0.0);  // occluded
  lp.line_of_sight = false;
  EXPECT_NEAR(featureVisibility(g, from, behind, lp), 1.0 - 4.0 / 6.0, 1e-9);
  lp.line_of_sight = true;
  EXPECT_GT(featureVisibility(g, from, side, lp), featureVisibility(g, from, far, lp));
  const double q = localizationQuality(g, from, {near, behind, side}, lp);
  EXPECT_NEAR(q, (1.0 - 1.0 / 6.0) + (1.0 - 3.0 / 6.0), 1e-9);
  EXPECT_NEAR(localizabilityCost(q, lp), 1.0 / q, 1e-12);             // eq. 4.3
  EXPECT_DOUBLE_EQ(localizabilityCost(0.0, lp), lp.no_feature_cost);  // 4.2.5
}

TEST(ExplorationProspect, CoordinationValueIsZeroAtAndAroundReservedTargets) {
  const std::vector<Reservation> res{{"master1", {5.0, 5.0}, 2.0}};
  EXPECT_EQ(coordinationValue({5.0, 5.0}, res), 0);  // chosen by a robot
  EXPECT_EQ(coordinationValue({6.5, 5.0}, res), 0);  // in its sensor range
  EXPECT_EQ(coordinationValue({7.5, 5.0}, res), 1);
  EXPECT_EQ(coordinationValue({5.0, 5.0}, res, "master1"), 1);  // own reservation ignored
}

TEST(ExplorationProspect, CoordinationIsAnExclusionNotAZeroProduct) {
  const auto g = uniformGrid(50, 50, 0.2, -1.0f);
  const auto dt = openDt(g, Cell{5, 5});
  std::vector<FrontierRegion> regions{regionAt(g, Cell{10, 5}), regionAt(g, Cell{40, 40})};
  const std::vector<Reservation> res{{"master2", regions[0].target_world, 1.0}};
  ProspectParams pp;
  auto ev = evaluateRegions(g, dt, regions, nullptr, res, "master1", pp);
  EXPECT_EQ(ev[0].e_cor, 0);
  EXPECT_DOUBLE_EQ(ev[0].total, 0.0);  // eq. 4.7 literally: product with 0 ...
  const auto sel = selectTarget(&ev, res, "master1", pp);
  EXPECT_EQ(sel.index, 1);  // ... but the reserved region is excluded, not chosen
  ASSERT_EQ(sel.ranking.size(), 1u);
  pp.use_coordination = false;  // eq. 4.5 (one robot): the nearer region again
  ev = evaluateRegions(g, dt, regions, nullptr, res, "master1", pp);
  EXPECT_EQ(selectTarget(&ev, res, "master1", pp).index, 0);
}

TEST(ExplorationProspect, TotalProspectTradesDistanceAgainstLocalizability) {
  const auto g = uniformGrid(100, 100, 0.1, -1.0f);
  const auto dt = openDt(g, Cell{10, 50});
  // near region (2 m) without features in range, far region (4 m) with one feature 1.2 m away
  std::vector<FrontierRegion> regions{regionAt(g, Cell{30, 50}), regionAt(g, Cell{50, 50})};
  const std::vector<Landmark2D> lms{
      {g.cellToWorld(Cell{50, 62}).x, g.cellToWorld(Cell{50, 62}).y, 1.0}};
  ProspectParams pp;
  pp.localizability.visibility_range = 2.0;
  auto ev = evaluateRegions(g, dt, regions, &lms, {}, "m", pp);
  EXPECT_NEAR(ev[0].distance_m, 2.0, 1e-5);  // eq. 4.2
  EXPECT_NEAR(ev[1].distance_m, 4.0, 1e-5);
  EXPECT_NEAR(ev[0].e_d, 0.5, 1e-6);  // normalised by the farthest region
  EXPECT_NEAR(ev[1].e_d, 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(ev[0].e_l, pp.localizability.no_feature_cost);
  EXPECT_NEAR(ev[1].e_l, 1.0 / 0.4, 1e-6);     // vis = 1 - 1.2 / 2
  EXPECT_NEAR(ev[0].total, 0.5 + 10.0, 1e-6);  // eq. 4.5 with a = b = 1
  EXPECT_NEAR(ev[1].total, 1.0 + 2.5, 1e-6);
  EXPECT_EQ(selectTarget(&ev, {}, "m", pp).index, 1);
  // b = 0 removes the localizability term: the nearer one wins
  pp.b = 0.0;
  ev = evaluateRegions(g, dt, regions, &lms, {}, "m", pp);
  EXPECT_EQ(selectTarget(&ev, {}, "m", pp).index, 0);
  // a = 2 on metres (no normalisation): 4 + 10 vs 16 + 2.5 -> the near one
  pp.b = 1.0;
  pp.a = 2.0;
  pp.normalize_distance = false;
  ev = evaluateRegions(g, dt, regions, &lms, {}, "m", pp);
  EXPECT_NEAR(ev[0].total, 4.0 + 10.0, 1e-4);
  EXPECT_NEAR(ev[1].total, 16.0 + 2.5, 1e-4);
  EXPECT_EQ(selectTarget(&ev, {}, "m", pp).index, 0);
  // no feature map at all: E^l neutral, nearest wins
  pp = ProspectParams{};
  ev = evaluateRegions(g, dt, regions, nullptr, {}, "m", pp);
  EXPECT_DOUBLE_EQ(ev[0].e_l, 1.0);
  EXPECT_EQ(selectTarget(&ev, {}, "m", pp).index, 0);
}

TEST(ExplorationProspect, LminFallbackGoesToTheNearestRegion) {
  const auto g = uniformGrid(100, 100, 0.1, -1.0f);
  const auto dt = openDt(g, Cell{10, 50});
  std::vector<FrontierRegion> regions{regionAt(g, Cell{30, 50}), regionAt(g, Cell{50, 50})};
  // weak features: quality 0.1 at the near region, 0.3 at the far one
  const Point2D n = regions[0].target_world, f = regions[1].target_world;
  const std::vector<Landmark2D> lms{{n.x, n.y - 0.5, 0.2}, {f.x, f.y + 0.5, 0.6}};
  ProspectParams pp;
  pp.localizability.visibility_range = 1.0;  // each region sees only its own landmark at 0.5 m
  auto ev = evaluateRegions(g, dt, regions, &lms, {}, "m", pp);
  ASSERT_NEAR(ev[0].quality, 0.1, 1e-6);
  ASSERT_NEAR(ev[1].quality, 0.3, 1e-6);
  auto sel = selectTarget(&ev, {}, "m", pp);
  EXPECT_EQ(sel.index, 1);  // 1 + 3.33 < 0.5 + 10
  EXPECT_FALSE(sel.fallback_nearest);
  pp.l_min = 0.5;
  sel = selectTarget(&ev, {}, "m", pp);
  EXPECT_TRUE(sel.fallback_nearest);
  EXPECT_EQ(sel.index, 0);
}

// Worked example of 4.2.4: at stage n there are five frontier regions and two robots. Robot 1
// chooses the best region; robot 2 uses E^cor = 0 for it and for every region in the visibility
// range of robot 1's sensor around it, and picks a destination far from robot 1.
TEST(ExplorationProspect, WorkedExampleTwoRobotsFiveRegions) {
  const auto g = uniformGrid(100, 100, 0.1, -1.0f);
  const Cell r1{10, 50}, r2{20, 50};
  const std::vector<Cell> targets{{30, 50}, {35, 70}, {90, 50}, {60, 10}, {40, 30}};
  std::vector<FrontierRegion> regions;
  for (const auto& c : targets) regions.push_back(regionAt(g, c));
  ProspectParams pp;
  const double sensor = 2.5;
  // Robot 1 (nobody has chosen anything yet): nearest region A = targets[0], 2 m away.
  auto dt1 = openDt(g, r1);
  auto ev1 = evaluateRegions(g, dt1, regions, nullptr, {}, "master1", pp);
  EXPECT_NEAR(ev1[0].distance_m, 2.0, 1e-5);
  EXPECT_NEAR(ev1[4].distance_m, (2 * kS2 + 1.0), 1e-4);  // (30,20) cells -> 20 diag + 10 lateral
  const auto s1 = selectTarget(&ev1, {}, "master1", pp);
  ASSERT_EQ(s1.index, 0);
  const std::vector<Reservation> ack{{"master1", regions[s1.index].target_world, sensor}};
  // Robot 2: without coordination it would take A too (1 m away) ...
  auto dt2 = openDt(g, r2);
  ProspectParams alone = pp;
  alone.use_coordination = false;
  auto ev2 = evaluateRegions(g, dt2, regions, nullptr, ack, "master2", alone);
  EXPECT_EQ(selectTarget(&ev2, ack, "master2", alone).index, 0);
  // ... with E^cor: A (chosen), B (2.06 m from A) and E (2.24 m from A) are excluded
  ev2 = evaluateRegions(g, dt2, regions, nullptr, ack, "master2", pp);
  EXPECT_EQ(ev2[0].e_cor, 0);
  EXPECT_EQ(ev2[1].e_cor, 0);
  EXPECT_EQ(ev2[4].e_cor, 0);
  EXPECT_EQ(ev2[2].e_cor, 1);
  EXPECT_EQ(ev2[3].e_cor, 1);
  const auto s2 = selectTarget(&ev2, ack, "master2", pp);
  // D (4 m diag + 0 -> 40 cells diag: 4 sqrt2 = 5.66 m) beats C (7 m)
  EXPECT_NEAR(ev2[3].distance_m, 4 * kS2, 1e-4);
  EXPECT_NEAR(ev2[2].distance_m, 7.0, 1e-4);
  EXPECT_EQ(s2.index, 3);
  ASSERT_EQ(s2.ranking.size(), 2u);
  EXPECT_EQ(s2.ranking[1], 2);  // next best if D fails
  EXPECT_GT(distance(regions[s2.index].target_world, regions[s1.index].target_world), sensor);
}

TEST(ExplorationProspect, NearestFrontierBaselineIgnoresCoordination) {
  const auto g = uniformGrid(60, 20, 0.2, -1.0f);
  const auto dt = openDt(g, Cell{5, 10});
  std::vector<FrontierRegion> regions{regionAt(g, Cell{10, 10}), regionAt(g, Cell{50, 10})};
  const std::vector<Reservation> res{{"other", regions[0].target_world, 3.0}};
  ProspectParams pp;
  pp.method = SelectionMethod::NEAREST_FRONTIER;
  auto ev = evaluateRegions(g, dt, regions, nullptr, res, "me", pp);
  EXPECT_EQ(selectTarget(&ev, res, "me", pp).index, 0);
  SelectionMethod m;
  ASSERT_TRUE(parseSelectionMethod("burgard", &m));
  EXPECT_EQ(m, SelectionMethod::BURGARD);
  EXPECT_FALSE(parseSelectionMethod("random", &m));
}

TEST(ExplorationProspect, BurgardBaselineReducesUtilityNearOthersTargets) {
  const auto g = uniformGrid(60, 20, 0.2, -1.0f);
  const auto dt = openDt(g, Cell{5, 10});
  // near region (1 m) right at the other's target, far region (9 m)
  std::vector<FrontierRegion> regions{regionAt(g, Cell{10, 10}), regionAt(g, Cell{50, 10})};
  const std::vector<Reservation> res{{"other", regions[0].target_world, 3.0}};
  ProspectParams pp;
  pp.method = SelectionMethod::BURGARD;
  pp.burgard_beta = 0.5;
  auto ev = evaluateRegions(g, dt, regions, nullptr, res, "me", pp);
  const auto sel = selectTarget(&ev, res, "me", pp);
  // U0 = 1 - 1 - 0.5 * (1/9), U1 = 1 - 0.5 * 1
  EXPECT_NEAR(ev[0].utility, -0.5 / 9.0, 1e-6);
  EXPECT_NEAR(ev[1].utility, 0.5, 1e-6);
  EXPECT_EQ(sel.index, 1);
  // no reservations: the cost term decides
  ev = evaluateRegions(g, dt, regions, nullptr, {}, "me", pp);
  EXPECT_EQ(selectTarget(&ev, {}, "me", pp).index, 0);
}
