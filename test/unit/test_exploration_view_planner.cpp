// View planner (scan places for the RoSi scans, view_planner.h): set cover of the wall cells.
#include <gtest/gtest.h>

#include <cmath>

#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/view_planner.h"
#include "exploration_test_util.h"

using namespace coop_mapping::exploration;
using testing_util::gridParams;

namespace {
constexpr double kRes = 0.1;

// w x h m grid at 10 cm, everything Unknown.
OccupancyGrid unknownGrid(double w, double h) {
  return OccupancyGrid(gridParams(static_cast<int>(std::lround(w / kRes)),
                                  static_cast<int>(std::lround(h / kRes)), kRes));
}
// Sets the cells of the axis-aligned box [x0, x1) x [y0, y1) (metres) to `l`.
void box(OccupancyGrid* g, double x0, double y0, double x1, double y1, float l) {
  for (int y = static_cast<int>(std::lround(y0 / kRes));
       y < static_cast<int>(std::lround(y1 / kRes)); ++y)
    for (int x = static_cast<int>(std::lround(x0 / kRes));
         x < static_cast<int>(std::lround(x1 / kRes)); ++x)
      if (g->inBounds(x, y)) g->setLogOdds(x, y, l);
}
constexpr float kOpen = -1.0f, kOcc = 1.0f;

// A closed rectangular room: open interior [x0, x1] x [y0, y1], walls one cell thick around.
void room(OccupancyGrid* g, double x0, double y0, double x1, double y1) {
  box(g, x0 - kRes, y0 - kRes, x1 + kRes, y1 + kRes, kOcc);
  box(g, x0, y0, x1, y1, kOpen);
}

double headingOff(double a, double b) { return std::fabs(normalizeAngle(a - b)); }

int wallCells(const OccupancyGrid& g) {
  int n = 0;
  ViewPlanner vp;
  const auto r = vp.plan(g, {}, {});
  n = r.wall_cells;
  return n;
}
}  // namespace

TEST(ViewPlanner, OneStraightWallNeedsOneScan) {
  // Open 6 x 5 m area (its other sides unknown) in front of a 4 m wall.
  OccupancyGrid g = unknownGrid(10, 10);
  box(&g, 2, 2, 8, 7, kOpen);
  box(&g, 3, 7, 7, 7.1, kOcc);
  ViewPlanner vp;
  const auto r = vp.plan(g, {{5, 3}}, {});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.wall_cells, 40);
  ASSERT_EQ(r.scans.size(), 1u);
  EXPECT_GE(r.scans[0].new_cells, 38);
  EXPECT_LT(headingOff(r.scans[0].pose.theta, M_PI / 2), 0.6);  // faces the wall
  EXPECT_LT(r.scans[0].pose.y, 7.0);
}

TEST(ViewPlanner, TwoFacingWallsNeedTwoOppositeScans) {
  // A corridor piece: walls at y = 3 and y = 6.5 (4 m long), open between, ends unknown.
  OccupancyGrid g = unknownGrid(10, 10);
  box(&g, 3, 3.1, 7, 6.5, kOpen);
  box(&g, 3, 3, 7, 3.1, kOcc);
  box(&g, 3, 6.5, 7, 6.6, kOcc);
  ViewPlanner vp;
  const auto r = vp.plan(g, {{5, 4.5}}, {});
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.scans.size(), 2u);
  EXPECT_GT(headingOff(r.scans[0].pose.theta, r.scans[1].pose.theta), 2.0);
  EXPECT_GE(r.covered_after, static_cast<int>(0.95 * r.wall_cells));
}

TEST(ViewPlanner, ClosedRoomCoveredWithFewScans) {
  // 5 x 4 m room: a 100 deg cone sees at most two of its walls, so >= 2 scans; the greedy
  // covers (nearly) all of it with a handful.
  OccupancyGrid g = unknownGrid(8, 8);
  room(&g, 1, 1, 6, 5);
  ViewPlanner vp;
  const auto r = vp.plan(g, {{3.5, 3}}, {});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_GE(r.scans.size(), 2u);
  EXPECT_LE(r.scans.size(), 5u);
  EXPECT_GE(r.covered_after, static_cast<int>(0.85 * r.wall_cells));
}

TEST(ViewPlanner, RoomWithAPillarIsScannedFromSeveralSides) {
  OccupancyGrid empty = unknownGrid(10, 10);
  room(&empty, 1, 1, 9, 9);
  OccupancyGrid pillar = empty;
  box(&pillar, 4.5, 4.5, 5.5, 5.5, kOcc);  // 1 x 1 m pillar in the middle
  ViewPlanner vp;
  const auto a = vp.plan(empty, {{2, 2}}, {});
  const auto b = vp.plan(pillar, {{2, 2}}, {});
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_GE(b.scans.size(), 2u);
  EXPECT_GE(b.scans.size(), a.scans.size());
  EXPECT_GE(b.covered_after, static_cast<int>(0.85 * b.wall_cells));
  // every face of the pillar is seen (from different places: no scan sees two opposite faces)
  std::vector<uint8_t> seen(pillar.size(), 0);
  for (const auto& s : b.scans)
    for (int i : vp.visibleWalls(pillar, s.pose)) seen[i] = 1;
  int faces[4] = {0, 0, 0, 0};  // x = 45, x = 54, y = 45, y = 54
  for (int k = 45; k < 55; ++k) {
    faces[0] += seen[pillar.index(45, k)];
    faces[1] += seen[pillar.index(54, k)];
    faces[2] += seen[pillar.index(k, 45)];
    faces[3] += seen[pillar.index(k, 54)];
  }
  for (int f : faces) EXPECT_GE(f, 7);
}

TEST(ViewPlanner, OccludedWallIsNotSeen) {
  // Open field; a 2 m wall A at y = 5 and a 1 m wall B at y = 7 right behind it.
  OccupancyGrid g = unknownGrid(10, 10);
  box(&g, 1, 1, 9, 9, kOpen);
  box(&g, 4, 5, 6, 5.1, kOcc);
  box(&g, 4.5, 7, 5.5, 7.1, kOcc);
  ViewPlanner vp;
  const auto seen = vp.visibleWalls(g, {5, 2, M_PI / 2});
  int a = 0, b = 0;
  for (int i : seen) {
    const Cell c = g.cellOf(i);
    if (c.y == 50) ++a;
    if (c.y == 70) ++b;
  }
  EXPECT_GE(a, 18);  // A's front face
  EXPECT_EQ(b, 0);   // B is behind A
  // Without A, B is seen from the same pose.
  box(&g, 4, 5, 6, 5.1, kOpen);
  int b2 = 0;
  for (int i : vp.visibleWalls(g, {5, 2, M_PI / 2})) b2 += g.cellOf(i).y == 70;
  EXPECT_GE(b2, 8);
}

TEST(ViewPlanner, ConeLimitsWhatOneHeadingSees) {
  // The wall of OneStraightWall seen from its front: facing it sees it, facing away nothing.
  OccupancyGrid g = unknownGrid(10, 10);
  box(&g, 2, 2, 8, 7, kOpen);
  box(&g, 3, 7, 7, 7.1, kOcc);
  ViewPlanner vp;
  EXPECT_GE(vp.visibleWalls(g, {5, 4, M_PI / 2}).size(), 38u);
  EXPECT_EQ(vp.visibleWalls(g, {5, 4, -M_PI / 2}).size(), 0u);
  // 90 deg off: only a part (the cone's edge) or nothing
  EXPECT_LT(vp.visibleWalls(g, {5, 4, 0.0}).size(), 20u);
}

TEST(ViewPlanner, WallsCoveredByThePeersPlannedScansAreNotPlannedAgain) {
  OccupancyGrid g = unknownGrid(10, 10);
  box(&g, 3, 3.1, 7, 6.5, kOpen);
  box(&g, 3, 3, 7, 3.1, kOcc);
  box(&g, 3, 6.5, 7, 6.6, kOcc);
  ViewPlanner vp;
  // master 1 plans
  const auto first = vp.plan(g, {{5, 4.5}}, {});
  ASSERT_EQ(first.scans.size(), 2u);
  // master 2 knows master 1's planned (not done) tasks: nothing left to plan
  std::vector<ExistingScan> peer;
  for (const auto& s : first.scans) peer.push_back({s.pose, false});
  const auto second = vp.plan(g, {{5, 4.5}}, peer);
  ASSERT_TRUE(second.ok);
  EXPECT_TRUE(second.scans.empty());
  EXPECT_EQ(second.covered_before, first.covered_after);
  // knowing only one of them, it plans the other wall only
  const auto third = vp.plan(g, {{5, 4.5}}, {peer[0]});
  ASSERT_EQ(third.scans.size(), 1u);
  EXPECT_GT(headingOff(third.scans[0].pose.theta, peer[0].pose.theta), 2.0);
}

TEST(ViewPlanner, PlannedScanCoveredByADoneScanIsRedundant) {
  OccupancyGrid g = unknownGrid(10, 10);
  box(&g, 2, 2, 8, 7, kOpen);
  box(&g, 3, 7, 7, 7.1, kOcc);
  ViewPlanner vp;
  // a done scan in front of the wall, a planned one a little to the side facing it too
  const std::vector<ExistingScan> ex{{{5, 3.5, M_PI / 2}, true}, {{4.5, 4, M_PI / 2}, false}};
  const auto r = vp.plan(g, {{5, 3}}, ex);
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.existing_remaining.size(), 2u);
  EXPECT_EQ(r.existing_remaining[0], 0);  // a done scan's cells are its own cover
  EXPECT_LT(r.existing_remaining[1], vp.minGain(r.wall_cells));
  EXPECT_TRUE(r.scans.empty());
}

TEST(ViewPlanner, PlacesAreReachableWithClearance) {
  // Two rooms; the second has no door: its walls are not planned for (no slave gets there).
  OccupancyGrid g = unknownGrid(14, 8);
  room(&g, 1, 1, 6, 6);
  room(&g, 8, 1, 13, 6);
  ViewPlannerParams p;
  ViewPlanner vp(p);
  const auto r = vp.plan(g, {{3, 3}}, {});
  ASSERT_TRUE(r.ok);
  ASSERT_FALSE(r.scans.empty());
  TraversabilityParams tp;
  tp.robot_radius = p.min_clearance;
  const auto mask = traversabilityMask(g, tp);
  DistanceTransform dt;
  dt.compute(g.width(), g.height(), mask, {g.worldToCell({3, 3})});
  for (const auto& s : r.scans) {
    const Cell c = g.worldToCell({s.pose.x, s.pose.y});
    EXPECT_EQ(mask[g.index(c.x, c.y)], 0) << s.pose.x << " " << s.pose.y;
    EXPECT_TRUE(dt.reachable(c));
    EXPECT_LT(s.pose.x, 6.0);
  }
  // with both rooms reachable (no seeds = every place with clearance), the second is planned
  const auto all = vp.plan(g, {}, {});
  bool second_room = false;
  for (const auto& s : all.scans) second_room |= s.pose.x > 8.0;
  EXPECT_TRUE(second_room);
}

// A room behind a 0.9 m door (the narrowest the body passes with 5 cm a side, issue 18): the
// places need 0.65 m of clearance, which shuts the door, but the slaves drive with their own
// inflation (reach_clearance 0.40): the room behind it is planned for. Without reach_clearance
// it is not (the cause of the unscanned rooms of computer_center_60x20).
TEST(ViewPlanner, RoomBehindANarrowDoorIsReachedWithTheSlavesClearance) {
  OccupancyGrid g = unknownGrid(14, 8);
  room(&g, 1, 1, 6, 6);
  room(&g, 7, 1, 13, 6);
  box(&g, 6.0, 3.0, 7.0, 3.9, kOpen);  // the door through the two walls, 0.9 m wide
  ViewPlannerParams p;
  p.min_clearance = 0.65;
  auto inSecondRoom = [](const ViewPlanResult& r) {
    int n = 0;
    for (const auto& s : r.scans) n += s.pose.x > 7.0;
    return n;
  };
  const auto shut = ViewPlanner(p).plan(g, {{3, 3}}, {});
  ASSERT_TRUE(shut.ok);
  EXPECT_EQ(inSecondRoom(shut), 0);
  p.reach_clearance = 0.40;
  const auto open = ViewPlanner(p).plan(g, {{3, 3}}, {});
  ASSERT_TRUE(open.ok);
  EXPECT_GE(inSecondRoom(open), 1);
  // the places themselves keep min_clearance
  TraversabilityParams tp;
  tp.robot_radius = p.min_clearance;
  const auto mask = traversabilityMask(g, tp);
  for (const auto& s : open.scans) {
    const Cell c = g.worldToCell({s.pose.x, s.pose.y});
    EXPECT_EQ(mask[g.index(c.x, c.y)], 0) << s.pose.x << " " << s.pose.y;
  }
}

// A corridor explored up to x = 7 (Unknown beyond): a scan facing the Unknown end is
// unsettled (the walls there are not known yet) and needs min_new_cells_unsettled; a scan
// facing back along the known corridor does not. Once the corridor is closed, nothing is
// unsettled and the plan is the one without the rule.
TEST(ViewPlanner, PlacesLookingIntoUnknownSpaceNeedTheLargerGain) {
  OccupancyGrid g = unknownGrid(14, 6);
  box(&g, 0.5, 1.1, 7.0, 3.9, kOpen);  // open towards +x, Unknown from x = 7
  box(&g, 0.5, 1.0, 7.0, 1.1, kOcc);
  box(&g, 0.5, 3.9, 7.0, 4.0, kOcc);
  box(&g, 0.4, 1.0, 0.5, 4.0, kOcc);
  ViewPlannerParams p;
  p.min_new_cells = 10;
  const auto plain = ViewPlanner(p).plan(g, {{3, 2.5}}, {});
  ASSERT_TRUE(plain.ok);
  bool plain_faces_unknown = false;
  for (const auto& s : plain.scans) plain_faces_unknown |= std::cos(s.pose.theta) > 0.8;
  EXPECT_TRUE(plain_faces_unknown);  // without the rule the +x facing scans are chosen
  p.min_new_cells_unsettled = 100000;
  const auto settled = ViewPlanner(p).plan(g, {{3, 2.5}}, {});
  ASSERT_TRUE(settled.ok);
  ASSERT_FALSE(settled.scans.empty());  // the known walls, seen looking back along them
  for (const auto& s : settled.scans)
    EXPECT_LT(std::cos(s.pose.theta), 0.8) << s.pose.x << " " << s.pose.theta;
  // the corridor closed at x = 7: every place settled, the plan as without the rule
  box(&g, 7.0, 1.0, 7.1, 4.0, kOcc);
  const auto closed = ViewPlanner(p).plan(g, {{3, 2.5}}, {});
  p.min_new_cells_unsettled = 0;
  const auto closed_plain = ViewPlanner(p).plan(g, {{3, 2.5}}, {});
  ASSERT_EQ(closed.scans.size(), closed_plain.scans.size());
  for (size_t k = 0; k < closed.scans.size(); ++k)
    EXPECT_DOUBLE_EQ(closed.scans[k].pose.theta, closed_plain.scans[k].pose.theta);
  p.unsettled_fraction = 1.5;
  EXPECT_FALSE(validateViewPlannerParams(p).empty());
}

TEST(ViewPlanner, LandmarkBonusFavoursThePlaceFacingIt) {
  OccupancyGrid g = unknownGrid(10, 10);
  box(&g, 3, 3.1, 7, 6.5, kOpen);
  box(&g, 3, 3, 7, 3.1, kOcc);
  box(&g, 3, 6.5, 7, 6.6, kOcc);
  ViewPlanner vp;
  // a door in the middle of the upper wall: the first scan faces it (bonus), and the cover
  // is still complete with two scans
  const Landmark2D door{5.0, 6.5, 1.0};
  const auto with = vp.plan(g, {{5, 4.5}}, {}, {door});
  ASSERT_EQ(with.scans.size(), 2u);
  EXPECT_EQ(with.scans[0].landmarks, 1);
  EXPECT_EQ(with.scans[1].landmarks, 0);  // faced already
  const auto& s0 = with.scans[0].pose;
  EXPECT_LE(headingOff(std::atan2(door.y - s0.y, door.x - s0.x), s0.theta), vp.params().half_cone);
  EXPECT_GE(with.covered_after, static_cast<int>(0.95 * with.wall_cells));
  // without the landmark no scan claims one
  for (const auto& s : vp.plan(g, {{5, 4.5}}, {}).scans) EXPECT_EQ(s.landmarks, 0);
}

TEST(ViewPlanner, MaxScansAndMinimumGain) {
  OccupancyGrid g = unknownGrid(10, 10);
  room(&g, 1, 1, 9, 9);
  ViewPlannerParams p;
  p.max_scans = 1;
  EXPECT_EQ(ViewPlanner(p).plan(g, {{2, 2}}, {}).scans.size(), 1u);
  p.max_scans = 40;
  p.min_new_fraction = 0.9;  // no single scan sees 90 % of the walls
  EXPECT_TRUE(ViewPlanner(p).plan(g, {{2, 2}}, {}).scans.empty());
  p.min_new_fraction = 0.0;
  p.min_new_cells = 100000;
  EXPECT_TRUE(ViewPlanner(p).plan(g, {{2, 2}}, {}).scans.empty());
}

TEST(ViewPlanner, BadInputs) {
  ViewPlanner vp;
  // an empty grid (OccupancyGrid makes it 1 x 1 Unknown): nothing to cover, no error
  const auto e = vp.plan(OccupancyGrid(gridParams(0, 0, 0.1)), {}, {});
  EXPECT_TRUE(e.ok) << e.error;
  EXPECT_TRUE(e.scans.empty());
  // all unknown: nothing to cover, no error
  const auto u = vp.plan(unknownGrid(5, 5), {{1, 1}}, {});
  EXPECT_TRUE(u.ok);
  EXPECT_TRUE(u.scans.empty());
  EXPECT_EQ(wallCells(unknownGrid(5, 5)), 0);
  OccupancyGrid g = unknownGrid(8, 8);
  room(&g, 1, 1, 6, 5);
  // NaN pose of a start / an existing scan
  const auto n1 = vp.plan(g, {{NAN, 1}}, {});
  EXPECT_FALSE(n1.ok);
  EXPECT_NE(n1.error.find("finite"), std::string::npos);
  const auto n2 = vp.plan(g, {{3, 3}}, {{{3, 3, NAN}, false}});
  EXPECT_FALSE(n2.ok);
  EXPECT_TRUE(vp.visibleWalls(g, {NAN, 3, 0}).empty());
  // a start outside the grid reaches nothing: no scans, no error
  const auto out = vp.plan(g, {{-50, -50}}, {});
  EXPECT_TRUE(out.ok);
  EXPECT_TRUE(out.scans.empty());
  // invalid parameters
  ViewPlannerParams p;
  p.half_cone = 2.0;
  EXPECT_FALSE(validateViewPlannerParams(p).empty());
  const auto bad = ViewPlanner(p).plan(g, {{3, 3}}, {});
  EXPECT_FALSE(bad.ok);
  EXPECT_FALSE(bad.error.empty());
  p = ViewPlannerParams{};
  p.range = NAN;
  EXPECT_FALSE(validateViewPlannerParams(p).empty());
  EXPECT_TRUE(validateViewPlannerParams(ViewPlannerParams{}).empty());
}
