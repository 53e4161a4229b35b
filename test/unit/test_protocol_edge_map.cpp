// Edge maps (thesis 5.2.1): the receiver's reconstruction gives back the sender's obstacle and
// free cells as seen from the scanning position, and the edge map is much smaller than the grid.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "coop_mapping/protocol/edge_map.h"

namespace p = coop_mapping::protocol;

namespace {
// A 12 x 10 m room (0.05 m cells) with an inner wall with a door, a box and a pillar; outside
// the room and one unexplored corner are unknown.
p::GridMap room() {
  p::GridMap g;
  g.width = 260;
  g.height = 220;
  g.resolution = 0.05;
  g.origin_x = -0.5;
  g.origin_y = -0.5;
  g.cells.assign(static_cast<size_t>(g.width) * g.height, -1);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const auto [mx, my] = g.centre(x, y);
      if (mx < 0 || my < 0 || mx > 12 || my > 10) continue;  // unknown outside
      int8_t v = 0;
      if (mx < 0.1 || my < 0.1 || mx > 11.9 || my > 9.9) v = 100;        // outer walls
      if (std::fabs(mx - 6.0) < 0.1 && (my < 4.0 || my > 5.2)) v = 100;  // wall, door 4..5.2
      if (mx > 2.0 && mx < 3.0 && my > 6.0 && my < 6.6) v = 100;         // box
      if (std::hypot(mx - 4.0, my - 2.5) < 0.3) v = 100;                 // pillar
      if (mx > 10.0 && my > 8.0 && v == 0) v = -1;                       // unexplored corner
      g.at(x, y) = v;
    }
  }
  return g;
}

p::GridMap blankLike(const p::GridMap& g) {
  p::GridMap b = g;
  std::fill(b.cells.begin(), b.cells.end(), -1);
  return b;
}

// Independent visibility: march from the scanning position to a cell centre in 1/10 cell steps.
int visibility(const p::GridMap& g, double sx, double sy, int x, int y, double range) {
  const auto [tx, ty] = g.centre(x, y);
  const double d = std::hypot(tx - sx, ty - sy);
  if (d > range - g.resolution) return -1;
  const int steps = std::max(1, static_cast<int>(d / (0.1 * g.resolution)));
  const auto target = std::make_pair(x, y);
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const auto c = g.cellOf(sx + t * (tx - sx), sy + t * (ty - sy));
    if (c == target) break;
    if (!g.inside(c.first, c.second)) return -1;
    const int v = g.at(c.first, c.second);
    if (v != 0) return -1;  // blocked (or unknown) before the target
  }
  return g.at(x, y);
}
}  // namespace

TEST(EdgeMap, BresenhamEndpointsAndConnectivity) {
  const auto l = p::bresenham(0, 0, 7, -3);
  ASSERT_FALSE(l.empty());
  EXPECT_EQ(l.front(), std::make_pair(0, 0));
  EXPECT_EQ(l.back(), std::make_pair(7, -3));
  EXPECT_EQ(l.size(), 8u);  // one cell per step of the major axis
  for (size_t i = 1; i < l.size(); ++i) {
    EXPECT_LE(std::abs(l[i].first - l[i - 1].first), 1);
    EXPECT_LE(std::abs(l[i].second - l[i - 1].second), 1);
  }
}

TEST(EdgeMap, ReconstructionGivesBackVisibleCells) {
  const p::GridMap g = room();
  for (const auto& [sx, sy] :
       std::vector<std::pair<double, double>>{{3.0, 4.0}, {8.7, 6.3}, {5.5, 8.8}}) {
    SCOPED_TRACE("scan at " + std::to_string(sx) + "," + std::to_string(sy));
    p::EdgeMapOptions opt;
    opt.sensor_range = 8.0;
    const p::EdgeMapData e = p::extractEdgeMap(g, sx, sy, 0.3, opt);
    ASSERT_GT(e.obstacles.size(), 100u);
    p::GridMap r = blankLike(g);
    ASSERT_GT(p::reconstructEdgeMap(e, &r), 0u);

    size_t rec_free = 0, rec_free_ok = 0, rec_occ = 0, rec_occ_ok = 0;
    size_t vis_free = 0, vis_free_got = 0, vis_occ = 0, vis_occ_got = 0;
    for (int y = 0; y < g.height; ++y) {
      for (int x = 0; x < g.width; ++x) {
        const int orig = g.at(x, y), rec = r.at(x, y);
        if (rec == 0) {
          ++rec_free;
          rec_free_ok += orig == 0;
        } else if (rec == 100) {
          ++rec_occ;
          rec_occ_ok += orig >= 65;
        }
        const int vis = visibility(g, sx, sy, x, y, opt.sensor_range);
        if (vis == 0) {
          ++vis_free;
          vis_free_got += rec == 0;
        } else if (vis >= 65) {
          ++vis_occ;
          vis_occ_got += rec == 100;
        }
      }
    }
    // Nothing is invented: every reconstructed obstacle is a sender's obstacle, every
    // reconstructed free cell a sender's free cell.
    EXPECT_EQ(rec_occ_ok, rec_occ);
    EXPECT_EQ(rec_free_ok, rec_free);
    // And what the sender saw from the scanning position comes back.
    ASSERT_GT(vis_free, 5000u);
    EXPECT_GE(static_cast<double>(vis_free_got) / vis_free, 0.97);
    EXPECT_GE(static_cast<double>(vis_occ_got) / vis_occ, 0.90);
    // Nothing behind the inner wall / beyond the door line of sight is claimed... and the
    // unexplored corner stays unknown.
    const auto [ux, uy] = g.cellOf(11.0, 9.0);
    EXPECT_EQ(r.at(ux, uy), -1);
    // Size saving (the reason for edge maps, 5.2.1).
    const double ratio = static_cast<double>(p::edgeMapWireBytes(e)) / p::gridWireBytes(g);
    EXPECT_LT(ratio, 0.35) << "edge map " << p::edgeMapWireBytes(e) << " B vs grid "
                           << p::gridWireBytes(g) << " B";
    RecordProperty("edge_map_size_ratio", std::to_string(ratio));
    std::printf(
        "scan (%.1f, %.1f): %zu obstacle + %zu free-end points, %zu B vs grid %zu B (ratio %.3f), "
        "free recall %.3f, obstacle recall %.3f\n",
        sx, sy, e.obstacles.size(), e.free_ends.size(), p::edgeMapWireBytes(e), p::gridWireBytes(g),
        ratio, double(vis_free_got) / vis_free, double(vis_occ_got) / vis_occ);
  }
}

TEST(EdgeMap, BadInputGivesEmptyResult) {
  p::GridMap g = room();
  EXPECT_TRUE(p::extractEdgeMap(g, -50.0, 3.0, 0.0).obstacles.empty());  // outside the grid
  p::GridMap broken = g;
  broken.cells.resize(10);
  EXPECT_TRUE(p::extractEdgeMap(broken, 3.0, 3.0, 0.0).obstacles.empty());
  p::EdgeMapData e = p::extractEdgeMap(g, 3.0, 4.0, 0.0);
  EXPECT_EQ(p::reconstructEdgeMap(e, &broken), 0u);
  EXPECT_EQ(p::reconstructEdgeMap(e, nullptr), 0u);
}

// The ROS-facing helpers other nodes use (coordinator_conversions.h) round-trip the same data.
#include "coop_mapping/ros/coordinator_conversions.h"

TEST(EdgeMap, RosHelpersRoundTrip) {
  const p::GridMap g = room();
  nav_msgs::OccupancyGrid msg;
  msg.header.frame_id = "map";
  msg.info.width = g.width;
  msg.info.height = g.height;
  msg.info.resolution = static_cast<float>(g.resolution);
  msg.info.origin.position.x = g.origin_x;
  msg.info.origin.position.y = g.origin_y;
  msg.info.origin.orientation.w = 1.0;
  msg.data = g.cells;
  geometry_msgs::Pose2D scan;
  scan.x = 3.0;
  scan.y = 4.0;
  const coop_mapping::EdgeMap e = coop_mapping::makeEdgeMap(msg, scan, 8.0);
  EXPECT_EQ(e.header.frame_id, "map");
  EXPECT_FALSE(
      coop_mapping::validatePayload(p::DataKind::MAP, 0, coop_mapping::serializePayload(e)));
  EXPECT_GT(e.obstacles.size(), 400u);
  nav_msgs::OccupancyGrid rec = msg;
  std::fill(rec.data.begin(), rec.data.end(), -1);
  EXPECT_GT(coop_mapping::fuseEdgeMap(e, &rec), 1000u);
  // Nothing invented through the message path either (float32 points, float32 resolution).
  size_t wrong = 0, known = 0;
  for (size_t i = 0; i < rec.data.size(); ++i) {
    if (rec.data[i] < 0) continue;
    ++known;
    wrong += (rec.data[i] == 100) != (msg.data[i] >= 65);
  }
  EXPECT_GT(known, 5000u);
  EXPECT_LE(static_cast<double>(wrong), 0.002 * known);
}
