#include "coop_mapping/eval/model_eval.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace coop_mapping {
namespace eval {
namespace {

// Distance from a point to a solid yawed box or vertical cylinder (0 inside).
double primitiveDistance(const sim::Primitive& p, const Eigen::Vector3d& q) {
  const double dz = std::max({0.0, p.z0 - q.z(), q.z() - p.z1});
  const Eigen::Vector2d d = q.head<2>() - p.centre;
  double dxy = 0.0;
  if (p.kind == sim::Primitive::CYLINDER) {
    dxy = std::max(0.0, d.norm() - p.radius);
  } else {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    const double lx = std::abs(c * d.x() + s * d.y()) - p.half_x;
    const double ly = std::abs(-s * d.x() + c * d.y()) - p.half_y;
    dxy = std::hypot(std::max(0.0, lx), std::max(0.0, ly));
  }
  return std::hypot(dxy, dz);
}

// Distance from a point to a planar rectangle given by corners bl, br, tr, tl.
double rectangleDistance(const std::array<Eigen::Vector3d, 4>& r, const Eigen::Vector3d& q) {
  const Eigen::Vector3d u = r[1] - r[0], v = r[3] - r[0], w = q - r[0];
  const double uu = u.squaredNorm(), vv = v.squaredNorm();
  const double a = uu > 0 ? std::clamp(w.dot(u) / uu, 0.0, 1.0) : 0.0;
  const double b = vv > 0 ? std::clamp(w.dot(v) / vv, 0.0, 1.0) : 0.0;
  return (q - (r[0] + a * u + b * v)).norm();
}

// Distance from (x, y) to the square of cell (cx, cy) of a grid with origin o and resolution.
double squareDistance(double x, double y, int cx, int cy, const Eigen::Vector2d& o, double res) {
  const double x0 = o.x() + cx * res, y0 = o.y() + cy * res;
  const double dx = std::max({0.0, x0 - x, x - (x0 + res)});
  const double dy = std::max({0.0, y0 - y, y - (y0 + res)});
  return std::hypot(dx, dy);
}

}  // namespace

sim::Pose2 compose(const sim::Pose2& a, const sim::Pose2& b) {
  sim::Pose2 r;
  r.x = a.x + std::cos(a.theta) * b.x - std::sin(a.theta) * b.y;
  r.y = a.y + std::sin(a.theta) * b.x + std::cos(a.theta) * b.y;
  r.theta = a.theta + b.theta;
  return r;
}

sim::Pose2 inverse(const sim::Pose2& a) {
  sim::Pose2 r;
  r.theta = -a.theta;
  r.x = -(std::cos(a.theta) * a.x + std::sin(a.theta) * a.y);
  r.y = -(-std::sin(a.theta) * a.x + std::cos(a.theta) * a.y);
  return r;
}

std::vector<sim::Pose2> worldStarts(const sim::World& world) {
  std::vector<sim::Pose2> out;
  for (const auto& kv : world.explicitStarts()) out.push_back(kv.second);
  for (const char* n : {"master1", "master2", "slave1", "slave2", "slave3", "slave4"}) {
    const auto p = world.startPose(n);
    if (p) out.push_back(*p);
  }
  return out;
}

cv::Mat connectedFreeCells(const sim::FloorPlan& plan, const std::vector<sim::Pose2>& starts) {
  cv::Mat f = (plan.solid == 0) / 255;  // 1 = free
  for (const auto& sp : starts) {
    const int cx = static_cast<int>(std::floor((sp.x - plan.origin.x()) / plan.resolution));
    const int cy = static_cast<int>(std::floor((sp.y - plan.origin.y()) / plan.resolution));
    if (cx < 0 || cy < 0 || cx >= f.cols || cy >= f.rows || f.at<uint8_t>(cy, cx) != 1) continue;
    cv::floodFill(f, cv::Point(cx, cy), cv::Scalar(2), nullptr, cv::Scalar(0), cv::Scalar(0), 4);
  }
  return (f == 2) / 255;
}

double overlapRatio(const std::vector<cv::Mat>& masks) {
  if (masks.size() < 2 || masks[0].empty()) return 0.0;
  cv::Mat uni = cv::Mat::zeros(masks[0].size(), CV_8U);
  size_t sum = 0;
  for (const auto& m : masks) {
    if (m.size() != uni.size()) continue;
    sum += static_cast<size_t>(cv::countNonZero(m));
    uni |= (m != 0);
  }
  const int n = cv::countNonZero(uni);
  return n == 0 ? 0.0 : double(sum) / double(n) - 1.0;
}

ModelEvaluator::ModelEvaluator(const sim::FloorPlan& plan, double wall_height,
                               const std::vector<sim::Pose2>& starts,
                               const std::vector<sim::Landmark>& landmarks,
                               const EvalParams& params)
    : plan_(plan), wall_height_(wall_height), params_(params) {
  build(starts, landmarks);
}

ModelEvaluator::ModelEvaluator(const sim::World& world, const EvalParams& params)
    : plan_(world.plan()), wall_height_(world.wallHeight()), params_(params) {
  build(worldStarts(world), world.landmarks());
}

ModelEvaluator::~ModelEvaluator() = default;
ModelEvaluator::ModelEvaluator(ModelEvaluator&&) noexcept = default;
ModelEvaluator& ModelEvaluator::operator=(ModelEvaluator&&) noexcept = default;

double ModelEvaluator::reachableAreaM2() const {
  return double(reachable_cells_) * plan_.resolution * plan_.resolution;
}

std::string ModelEvaluator::inputError() const {
  if (plan_.width <= 0 || plan_.height <= 0 || plan_.solid.empty() ||
      plan_.solid.cols != plan_.width || plan_.solid.rows != plan_.height ||
      !(plan_.resolution > 0)) {
    return "empty floor plan";
  }
  if (!(wall_height_ > 0) || !std::isfinite(wall_height_)) return "wall height must be > 0";
  if (!(params_.footprint_radius >= 0) || !(params_.sample_spacing > 0) ||
      !(params_.match_radius > 0)) {
    return "footprint radius, sample spacing and match radius must be > 0";
  }
  return "";
}

void ModelEvaluator::buildLabelMaps(const cv::Mat& padded_free) {
  // Nearest solid / free cell of every cell: label maps of the distance transforms over the
  // plan padded by one solid cell (outside the image is solid, as in sim::World).
  cv::Mat dist;
  cv::distanceTransform(padded_free, dist, label_solid_, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_PIXEL);
  cv::Mat padded_solid = (padded_free == 0) / 255;
  if (cv::countNonZero(padded_free) > 0) {
    cv::distanceTransform(padded_solid, dist, label_free_, cv::DIST_L2, cv::DIST_MASK_5,
                          cv::DIST_LABEL_PIXEL);
  }
  double max_label = 0;
  cv::minMaxLoc(label_solid_, nullptr, &max_label);
  solid_of_label_.assign(static_cast<size_t>(max_label) + 1, cv::Point(-1, -1));
  if (!label_free_.empty()) {
    cv::minMaxLoc(label_free_, nullptr, &max_label);
    free_of_label_.assign(static_cast<size_t>(max_label) + 1, cv::Point(-1, -1));
  }
  for (int r = 0; r < padded_free.rows; ++r) {
    for (int c = 0; c < padded_free.cols; ++c) {
      if (padded_free.at<uint8_t>(r, c) == 0) {
        solid_of_label_[static_cast<size_t>(label_solid_.at<int>(r, c))] = cv::Point(c, r);
      } else if (!label_free_.empty()) {
        free_of_label_[static_cast<size_t>(label_free_.at<int>(r, c))] = cv::Point(c, r);
      }
    }
  }
}

cv::Mat ModelEvaluator::centrePositions(const cv::Mat& padded_free) const {
  // Centre positions: free cells whose centre has clearance >= the footprint radius (distance
  // to the nearest solid cell's border, the cell-centre distance minus half a cell).
  const double res = plan_.resolution;
  const int w = plan_.width, h = plan_.height;
  cv::Mat clearance;
  cv::distanceTransform(padded_free, clearance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  clearance = clearance(cv::Rect(1, 1, w, h)).clone();
  cv::Mat centres = cv::Mat::zeros(h, w, CV_8U);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      if (free_.at<uint8_t>(r, c) &&
          (clearance.at<float>(r, c) - 0.5) * res >= params_.footprint_radius - 1e-9)
        centres.at<uint8_t>(r, c) = 1;
  return centres;
}

int ModelEvaluator::seedCentres(const std::vector<sim::Pose2>& starts, cv::Mat* centres) const {
  // Seeds: for each start the nearest centre position within one footprint radius.
  const double res = plan_.resolution;
  const int w = plan_.width, h = plan_.height;
  int seeds = 0;
  const int win = static_cast<int>(std::ceil(params_.footprint_radius / res)) + 1;
  for (const auto& sp : starts) {
    if (!std::isfinite(sp.x) || !std::isfinite(sp.y)) continue;
    const double fx = (sp.x - plan_.origin.x()) / res, fy = (sp.y - plan_.origin.y()) / res;
    const int sx = static_cast<int>(std::floor(fx)), sy = static_cast<int>(std::floor(fy));
    double best = std::numeric_limits<double>::infinity();
    cv::Point seed(-1, -1);
    for (int y = sy - win; y <= sy + win; ++y) {
      for (int x = sx - win; x <= sx + win; ++x) {
        if (x < 0 || y < 0 || x >= w || y >= h || centres->at<uint8_t>(y, x) == 0) continue;
        const double d = std::hypot(x + 0.5 - fx, y + 0.5 - fy) * res;
        if (d <= params_.footprint_radius + 0.5 * res && d < best) {
          best = d;
          seed = cv::Point(x, y);
        }
      }
    }
    if (seed.x < 0) continue;
    if (centres->at<uint8_t>(seed) == 1)
      cv::floodFill(*centres, seed, cv::Scalar(2), nullptr, cv::Scalar(0), cv::Scalar(0), 8);
    ++seeds;
  }
  return seeds;
}

void ModelEvaluator::buildReachable(const cv::Mat& centres) {
  // Union of the footprints at the connected centre positions.
  const double res = plan_.resolution;
  const int w = plan_.width, h = plan_.height;
  cv::Mat dist;
  cv::Mat not_centre = (centres != 2) / 255;
  cv::distanceTransform(not_centre, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  reachable_ = cv::Mat::zeros(h, w, CV_8U);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      if (free_.at<uint8_t>(r, c) && dist.at<float>(r, c) * res <= params_.footprint_radius + 1e-9)
        reachable_.at<uint8_t>(r, c) = 1;
  reachable_cells_ = static_cast<size_t>(cv::countNonZero(reachable_));
}

void ModelEvaluator::sampleWallFaces() {
  // Wall faces: cell faces between a solid cell (or the image border) and a free cell of
  // the wall zone = the reachable cells grown by one footprint radius through free cells
  // (the room corners the disc cannot reach but a scanner sees; not through a wall nor
  // into a room behind a door too narrow for the robot). Faces are grouped in straight runs
  // and sampled every sample_spacing along the run.
  const double res = plan_.resolution;
  const int w = plan_.width, h = plan_.height;
  cv::Mat zone = reachable_.clone();
  const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  for (int i = 0; i < static_cast<int>(std::lround(params_.footprint_radius / res)); ++i) {
    cv::dilate(zone, zone, k3);
    zone &= free_;
  }
  auto solidAt = [&](int c, int r) {
    return c < 0 || r < 0 || c >= w || r >= h || free_.at<uint8_t>(r, c) == 0;
  };
  auto sampleRun = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double len = (b - a).norm();
    wall_length_ += len;
    const int n = std::max(1, static_cast<int>(std::lround(len / params_.sample_spacing)));
    for (int i = 0; i < n; ++i) samples_.push_back(a + (b - a) * ((i + 0.5) / n));
  };
  const Eigen::Vector2d o = plan_.origin;
  for (int dir : {-1, 1}) {
    // Faces normal to y (solid neighbour at row r + dir).
    for (int r = 0; r < h; ++r) {
      const double y = o.y() + (r + (dir > 0 ? 1 : 0)) * res;
      int start = -1;
      for (int c = 0; c <= w; ++c) {
        const bool face = c < w && zone.at<uint8_t>(r, c) && solidAt(c, r + dir);
        if (face && start < 0) start = c;
        if (!face && start >= 0) {
          sampleRun({o.x() + start * res, y}, {o.x() + c * res, y});
          start = -1;
        }
      }
    }
    // Faces normal to x (solid neighbour at column c + dir).
    for (int c = 0; c < w; ++c) {
      const double x = o.x() + (c + (dir > 0 ? 1 : 0)) * res;
      int start = -1;
      for (int r = 0; r <= h; ++r) {
        const bool face = r < h && zone.at<uint8_t>(r, c) && solidAt(c + dir, r);
        if (face && start < 0) start = r;
        if (!face && start >= 0) {
          sampleRun({x, o.y() + start * res}, {x, o.y() + r * res});
          start = -1;
        }
      }
    }
  }
}

void ModelEvaluator::build(const std::vector<sim::Pose2>& starts,
                           const std::vector<sim::Landmark>& landmarks) {
  error_ = inputError();
  if (!error_.empty()) return;
  free_ = (plan_.solid == 0) / 255;
  cv::Mat padded_free;
  cv::copyMakeBorder(free_, padded_free, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  buildLabelMaps(padded_free);
  cv::Mat centres = centrePositions(padded_free);
  if (seedCentres(starts, &centres) == 0) {
    error_ = "no start pose has room for the footprint (radius " +
             std::to_string(params_.footprint_radius) + " m) in the free space";
    return;
  }
  buildReachable(centres);
  sampleWallFaces();
  const double zmax = std::min(params_.sample_z_max, wall_height_);
  for (double z = params_.sample_z_min; z <= zmax + 1e-9; z += params_.sample_spacing)
    heights_.push_back(z);

  for (const auto& l : landmarks) {
    for (const auto& p : sim::landmarkToPrimitives(l)) prims_.push_back(p);
    if (l.type == sim::LandmarkType::DOOR) leaves_.push_back(l.corners());
  }
}

double ModelEvaluator::distanceToClass(double x, double y, bool to_solid) const {
  const cv::Mat& labels = to_solid ? label_solid_ : label_free_;
  const auto& cells = to_solid ? solid_of_label_ : free_of_label_;
  if (labels.empty()) return std::numeric_limits<double>::infinity();
  const double res = plan_.resolution;
  // Padded cell of the point (clamped: far outside the image is the nearest border cell).
  const int pc = std::clamp(static_cast<int>(std::floor((x - plan_.origin.x()) / res)) + 1, 0,
                            labels.cols - 1);
  const int pr = std::clamp(static_cast<int>(std::floor((y - plan_.origin.y()) / res)) + 1, 0,
                            labels.rows - 1);
  double best = std::numeric_limits<double>::infinity();
  for (int r = std::max(0, pr - 1); r <= std::min(labels.rows - 1, pr + 1); ++r) {
    for (int c = std::max(0, pc - 1); c <= std::min(labels.cols - 1, pc + 1); ++c) {
      const int l = labels.at<int>(r, c);
      if (l < 0 || static_cast<size_t>(l) >= cells.size() || cells[l].x < 0) continue;
      best =
          std::min(best, squareDistance(x, y, cells[l].x - 1, cells[l].y - 1, plan_.origin, res));
    }
  }
  return best;
}

double ModelEvaluator::wallDistance2d(double x, double y) const {
  const int c = static_cast<int>(std::floor((x - plan_.origin.x()) / plan_.resolution));
  const int r = static_cast<int>(std::floor((y - plan_.origin.y()) / plan_.resolution));
  const bool free =
      c >= 0 && r >= 0 && c < plan_.width && r < plan_.height && free_.at<uint8_t>(r, c);
  return distanceToClass(x, y, free);
}

bool ModelEvaluator::isFloorOrCeiling(double z) const {
  return std::abs(z) <= params_.floor_band || std::abs(z - wall_height_) <= params_.floor_band;
}

double ModelEvaluator::surfaceDistance(const Eigen::Vector3d& p) const {
  const int c = static_cast<int>(std::floor((p.x() - plan_.origin.x()) / plan_.resolution));
  const int r = static_cast<int>(std::floor((p.y() - plan_.origin.y()) / plan_.resolution));
  const bool free =
      c >= 0 && r >= 0 && c < plan_.width && r < plan_.height && free_.at<uint8_t>(r, c);
  const double z = p.z(), h = wall_height_;
  double d;
  if (free) {
    // Inside the free volume: the nearest wall, the floor or the ceiling; above / below it
    // the point straight down / up on the ceiling / floor.
    d = (z >= 0 && z <= h) ? std::min({distanceToClass(p.x(), p.y(), true), z, h - z})
                           : (z < 0 ? -z : z - h);
  } else {
    const double dz = std::max({0.0, -z, z - h});
    d = std::hypot(distanceToClass(p.x(), p.y(), false), dz);
  }
  for (const auto& pr : prims_) d = std::min(d, primitiveDistance(pr, p));
  for (const auto& l : leaves_) d = std::min(d, rectangleDistance(l, p));
  return d;
}

bool ModelEvaluator::cellHoldsSolid(double x0, double y0, double size,
                                    const sim::Pose2& map_in_world) const {
  // Points inside the square [x0, x0 + size)^2 (map frame), spaced at most half a plan
  // cell, none on its border: a wall along the border belongs to the neighbour cell.
  const double res = plan_.resolution;
  const int n = std::max(2, static_cast<int>(std::ceil(2.0 * size / res)));
  const double cs = std::cos(map_in_world.theta), sn = std::sin(map_in_world.theta);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double mx = x0 + (i + 0.5) * size / n, my = y0 + (j + 0.5) * size / n;
      const double wx = map_in_world.x + cs * mx - sn * my, wy = map_in_world.y + sn * mx + cs * my;
      const int c = static_cast<int>(std::floor((wx - plan_.origin.x()) / res));
      const int r = static_cast<int>(std::floor((wy - plan_.origin.y()) / res));
      if (c < 0 || r < 0 || c >= plan_.width || r >= plan_.height) return true;
      if (plan_.solid.at<uint8_t>(r, c)) return true;
    }
  return false;
}

cv::Mat ModelEvaluator::exploredMask(const fusion::OccupancyGrid2D& grid,
                                     const sim::Pose2& map_in_world, bool mixed_cells) const {
  const cv::Mat l = exploredLabels(grid, map_in_world, mixed_cells);
  return mixed_cells ? (l > 0) / 255 : (l == 1) / 255;
}

cv::Mat ModelEvaluator::exploredLabels(const fusion::OccupancyGrid2D& grid,
                                       const sim::Pose2& map_in_world, bool mixed_cells) const {
  cv::Mat m = cv::Mat::zeros(plan_.height, plan_.width, CV_8U);
  if (!valid() || !grid.valid()) return m;
  const sim::Pose2 to_map = inverse(map_in_world);
  const double cs = std::cos(to_map.theta), sn = std::sin(to_map.theta);
  const double res = plan_.resolution, inv = 1.0 / grid.resolution;
  // Free as map_server's trinary mode reads the saved grid (p <= free_thresh): the figure of
  // an in-memory grid equals that of its grid.yaml / pgm.
  const int free_max = static_cast<int>(std::lround(fusion::MapServerThresholds{}.free * 100));
  const int occ_min =
      static_cast<int>(std::ceil(fusion::MapServerThresholds{}.occupied * 100 - 1e-9));
  for (int r = 0; r < plan_.height; ++r) {
    const uint8_t* reach = reachable_.ptr<uint8_t>(r);
    const double wy = plan_.origin.y() + (r + 0.5) * res;
    for (int c = 0; c < plan_.width; ++c) {
      if (!reach[c]) continue;
      const double wx = plan_.origin.x() + (c + 0.5) * res;
      const double mx = to_map.x + cs * wx - sn * wy, my = to_map.y + sn * wx + cs * wy;
      const double gx = std::floor((mx - grid.origin_x) * inv),
                   gy = std::floor((my - grid.origin_y) * inv);
      if (gx < 0 || gy < 0 || gx >= grid.width || gy >= grid.height) continue;
      const int8_t v = grid.at(static_cast<uint32_t>(gx), static_cast<uint32_t>(gy));
      if (v >= 0 && v <= free_max) {
        m.at<uint8_t>(r, c) = 1;
      } else if (v >= occ_min && mixed_cells &&
                 cellHoldsSolid(grid.origin_x + gx * grid.resolution,
                                grid.origin_y + gy * grid.resolution, grid.resolution,
                                map_in_world)) {
        // An Occupied grid cell that a true wall passes through is right: the free part of
        // it is as explored as a grid of that resolution can say (a 10 cm map of a 5 cm
        // plan would otherwise lose a rim along every wall). A free cell marked Occupied
        // (no wall in its square) stays unexplored.
        m.at<uint8_t>(r, c) = 2;
      }
    }
  }
  return m;
}

CoverageStats ModelEvaluator::coverage(const std::vector<fusion::OccupancyGrid2D>& grids,
                                       const std::vector<fusion::OccupancyGrid2D>& per_master,
                                       const sim::Pose2& map_in_world) const {
  CoverageStats s;
  s.reachable_cells = reachable_cells_;
  if (!valid()) return s;
  cv::Mat uni = cv::Mat::zeros(plan_.height, plan_.width, CV_8U);
  // One labelling per grid (1 free, 2 an Occupied cell a wall passes through) gives both
  // the coverage and the free-cells-only figure.
  cv::Mat strict = cv::Mat::zeros(plan_.height, plan_.width, CV_8U);
  for (const auto& g : grids) {
    const cv::Mat l = exploredLabels(g, map_in_world, true);
    uni |= (l > 0) / 255;
    strict |= (l == 1) / 255;
  }
  std::vector<cv::Mat> masks;
  for (const auto& g : per_master) {
    const cv::Mat l = exploredLabels(g, map_in_world, true);
    masks.push_back((l > 0) / 255);
    strict |= (l == 1) / 255;
    s.per_grid.push_back(static_cast<size_t>(cv::countNonZero(masks.back())));
    uni |= masks.back();
  }
  s.explored_cells = static_cast<size_t>(cv::countNonZero(uni));
  s.coverage = reachable_cells_ ? double(s.explored_cells) / double(reachable_cells_) : 0.0;
  s.explored_free_cells = static_cast<size_t>(cv::countNonZero(strict));
  s.coverage_free_only =
      reachable_cells_ ? double(s.explored_free_cells) / double(reachable_cells_) : 0.0;
  s.overlap = overlapRatio(masks);
  return s;
}

ModelStats ModelEvaluator::evaluateCloud(const std::vector<Eigen::Vector3f>& points_world) const {
  ModelStats s;
  s.wall_samples = samples_.size() * heights_.size();
  s.wall_area_m2 = wall_length_ * wall_height_;
  if (!valid()) return s;
  std::vector<double> errors;
  errors.reserve(points_world.size());
  pcl::PointCloud<pcl::PointXYZ>::Ptr near_wall(new pcl::PointCloud<pcl::PointXYZ>);
  const double zlo = params_.sample_z_min - params_.match_radius;
  const double zhi =
      (heights_.empty() ? params_.sample_z_min : heights_.back()) + params_.match_radius;
  for (const auto& pf : points_world) {
    if (!pf.allFinite()) {
      ++s.nonfinite_points;
      continue;
    }
    ++s.points;
    const Eigen::Vector3d p = pf.cast<double>();
    if (isFloorOrCeiling(p.z())) continue;
    const double e = surfaceDistance(p);
    errors.push_back(e);
    if (p.z() >= 0 && p.z() <= wall_height_ &&
        wallDistance2d(p.x(), p.y()) <= params_.match_radius) {
      ++s.wall_points;
      if (p.z() >= zlo && p.z() <= zhi) near_wall->push_back(pcl::PointXYZ(pf.x(), pf.y(), pf.z()));
    }
  }
  s.error_points = errors.size();
  if (!errors.empty()) {
    double sum = 0.0;
    for (double e : errors) sum += e;
    s.error_mean_m = sum / errors.size();
    const size_t k =
        std::min(errors.size() - 1, static_cast<size_t>(std::ceil(0.95 * errors.size())) - 1);
    std::nth_element(errors.begin(), errors.begin() + k, errors.end());
    s.error_p95_m = errors[k];
    s.error_max_m = *std::max_element(errors.begin(), errors.end());
  }
  s.wall_points_per_m2 = s.wall_area_m2 > 0 ? s.wall_points / s.wall_area_m2 : 0.0;
  if (!near_wall->empty() && s.wall_samples > 0) {
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setInputCloud(near_wall);
    std::vector<int> idx;
    std::vector<float> d2;
    const double r = params_.match_radius;
    s.sample_covered_fraction.assign(samples_.size(), 0.0f);
    for (size_t k = 0; k < samples_.size(); ++k) {
      const auto& q = samples_[k];
      int covered = 0;
      for (double z : heights_) {
        const pcl::PointXYZ sp(static_cast<float>(q.x()), static_cast<float>(q.y()),
                               static_cast<float>(z));
        if (tree.radiusSearch(sp, r, idx, d2, 1) > 0) ++covered;
      }
      s.wall_samples_covered += covered;
      if (!heights_.empty())
        s.sample_covered_fraction[k] = static_cast<float>(covered) / heights_.size();
    }
  } else {
    s.sample_covered_fraction.assign(samples_.size(), 0.0f);
  }
  s.wall_completeness =
      s.wall_samples ? double(s.wall_samples_covered) / double(s.wall_samples) : 0.0;
  return s;
}

namespace {
std::vector<Eigen::Vector3d> referencePoints(const sim::Landmark& l) {
  std::vector<Eigen::Vector3d> pts;
  pts.push_back(l.centre());
  for (const auto& c : l.corners()) pts.push_back(c);
  pts.emplace_back(l.position.x(), l.position.y(), l.z_min + 0.5 * l.height);
  return pts;
}
}  // namespace

LandmarkMatch matchLandmarks(const std::vector<sim::Landmark>& truth,
                             const std::vector<MappedLandmark>& mapped, double radius) {
  LandmarkMatch m;
  double se = 0.0;
  for (const auto& l : truth) {
    if (l.isDistractor()) continue;
    ++m.true_landmarks;
    const MappedLandmark::Family fam =
        l.type == sim::LandmarkType::DOOR ? MappedLandmark::DOOR : MappedLandmark::EXTINGUISHER;
    double best = radius;
    bool hit = false;
    for (const auto& ml : mapped) {
      if (ml.family != fam || !ml.position.allFinite()) continue;
      for (const auto& r : referencePoints(l)) {
        const double d = (ml.position - r).norm();
        if (d < best) {
          best = d;
          hit = true;
        }
      }
    }
    if (hit) {
      ++m.matched;
      se += best * best;
    }
  }
  m.rmse_m = m.matched ? std::sqrt(se / m.matched) : 0.0;
  return m;
}

cv::Mat rayCastCoverage(const sim::World& world, const std::vector<Eigen::Vector2d>& path_world,
                        double range) {
  const auto& plan = world.plan();
  cv::Mat mask = cv::Mat::zeros(plan.height, plan.width, CV_8U);
  const cv::Mat truth_free = world.freeCells();
  Eigen::Vector2d last(1e18, 1e18);
  for (const auto& p : path_world) {
    if (!p.allFinite() || (p - last).norm() < 0.5) continue;
    last = p;
    for (int k = 0; k < 180; ++k) {
      const double a = k * 2.0 * M_PI / 180.0;
      const double d = world.castRay(p.x(), p.y(), a, range);
      for (double s = 0.0; s < d; s += 0.5 * plan.resolution) {
        const Eigen::Vector2i c = world.cellOf(p.x() + s * std::cos(a), p.y() + s * std::sin(a));
        if (c.x() >= 0 && c.y() >= 0 && c.x() < plan.width && c.y() < plan.height &&
            truth_free.at<uint8_t>(c.y(), c.x()))
          mask.at<uint8_t>(c.y(), c.x()) = 1;
      }
    }
  }
  return mask;
}

}  // namespace eval
}  // namespace coop_mapping
