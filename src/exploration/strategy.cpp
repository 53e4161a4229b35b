// Master strategies of thesis 5.4 (frontier, sub-areas, dynamic).
#include "coop_mapping/exploration/strategy.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace coop_mapping {
namespace exploration {

namespace {
double rectDistance(const Area& a, const Point2D& p) {
  const double dx = std::max({a.min_x - p.x, 0.0, p.x - a.max_x});
  const double dy = std::max({a.min_y - p.y, 0.0, p.y - a.max_y});
  return std::hypot(dx, dy);
}
bool usable(const StrategyInput& in, size_t i) {
  return (*in.regions)[i].reachable &&
         (in.blocked_regions.size() != in.regions->size() || !in.blocked_regions[i]);
}
}  // namespace

// ------------------------------------------------------------------------------------------
void MasterStrategy::reset(const std::vector<TeamMember>& team, const std::string& self) {
  team_.clear();
  for (const auto& m : team) team_[m.name] = m;
  self_ = self;
  area_ = params_.area;
}

void MasterStrategy::updateMember(const TeamMember& member) { team_[member.name] = member; }

Area MasterStrategy::areaFor(const OccupancyGrid& grid) const {
  if (params_.area.valid()) return params_.area;
  // Without a given area: what the robot has seen (the bounding box of the observed cells), not
  // the grid's allocation (which grows by chunks) nor the building's true extent (unknown).
  const auto& g = grid.params();
  const auto& l = grid.logOdds();
  int x0 = g.width, y0 = g.height, x1 = -1, y1 = -1;
  for (int y = 0; y < g.height; ++y) {
    const float* row = l.data() + static_cast<size_t>(y) * g.width;
    int first = -1, last = -1;
    for (int x = 0; x < g.width; ++x)
      if (row[x] != 0.0f) {
        if (first < 0) first = x;
        last = x;
      }
    if (first < 0) continue;
    x0 = std::min(x0, first);
    x1 = std::max(x1, last);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  if (x1 < 0)
    return Area{g.origin_x, g.origin_y, g.origin_x + g.width * g.resolution,
                g.origin_y + g.height * g.resolution};
  return Area{g.origin_x + x0 * g.resolution, g.origin_y + y0 * g.resolution,
              g.origin_x + (x1 + 1) * g.resolution, g.origin_y + (y1 + 1) * g.resolution};
}

StrategyDecision MasterStrategy::decide(const StrategyInput& in) {
  StrategyDecision d;
  if (!in.grid || !in.dt || !in.regions) return d;
  if (!area_.valid()) area_ = areaFor(*in.grid);
  if (self_.empty()) self_ = in.self;
  auto me = team_.find(in.self);
  if (me != team_.end())
    me->second.pose = in.pose;
  else
    team_[in.self] = TeamMember{in.self, in.pose, 0.2, true};
  d.allowed = allowedRegions(in, &d.events);
  d.allowed.resize(in.regions->size(), 0);
  for (size_t i = 0; i < d.allowed.size(); ++i)
    if (!usable(in, i)) d.allowed[i] = 0;
  d.evaluations = evaluateRegions(*in.grid, *in.dt, *in.regions, in.landmarks, in.reservations,
                                  in.self, params_.prospect, &d.allowed);
  d.selection = selectTarget(&d.evaluations, in.reservations, in.self, params_.prospect);
  return d;
}

// ------------------------------------------------------------------------------------------
std::vector<uint8_t> FrontierStrategy::allowedRegions(const StrategyInput& in,
                                                      std::vector<StrategyEvent>*) {
  return std::vector<uint8_t>(in.regions->size(), 1);  // coordination only through E^cor
}

// ------------------------------------------------------------------------------------------
void SubareasStrategy::reset(const std::vector<TeamMember>& team, const std::string& self) {
  MasterStrategy::reset(team, self);
  reserved_by_.clear();
  finished_.clear();
  finished_by_.clear();
  current_ = -1;
}

void SubareasStrategy::ensureLayout(const OccupancyGrid& grid) {
  if (!area_.valid()) area_ = areaFor(grid);
  if (!reserved_by_.empty()) return;
  const int n = std::max(1, params_.subareas) * rows();
  reserved_by_.assign(n, "");
  finished_.assign(n, 0);
  finished_by_.assign(n, "");
}

int SubareasStrategy::rows() const {
  if (params_.subarea_rows >= 1) return params_.subarea_rows;
  if (!area_.valid()) return 1;
  const bool x_axis = area_.longAxis() == 0;
  const double len = x_axis ? area_.max_x - area_.min_x : area_.max_y - area_.min_y;
  const double wid = x_axis ? area_.max_y - area_.min_y : area_.max_x - area_.min_x;
  const double cell = len / std::max(1, params_.subareas);
  return std::max(1, static_cast<int>(std::lround(wid / cell)));
}

// Sub-area i = row * n + column: columns along the longer axis (the thesis' strips), rows
// along the shorter one (1 row unless subarea_rows says otherwise).
Area SubareasStrategy::subarea(int i) const {
  Area a = area_;
  const int total = std::max(1, static_cast<int>(reserved_by_.size()));
  const int k = std::max(1, std::min(rows(), total));
  const int n = std::max(1, total / k);
  const int col = i % n, row = i / n;
  const bool x_axis = area_.longAxis() == 0;
  const double w = (area_.max_x - area_.min_x) / (x_axis ? n : k);
  const double h = (area_.max_y - area_.min_y) / (x_axis ? k : n);
  const int cx = x_axis ? col : row, cy = x_axis ? row : col;
  a.min_x = area_.min_x + cx * w;
  a.max_x = a.min_x + w;
  a.min_y = area_.min_y + cy * h;
  a.max_y = a.min_y + h;
  return a;
}

int SubareasStrategy::subareaOf(const Point2D& p) const {
  const int total = std::max(1, static_cast<int>(reserved_by_.size()));
  const int k = std::max(1, std::min(rows(), total));
  const int n = std::max(1, total / k);
  const bool x_axis = area_.longAxis() == 0;
  auto bin = [](double c, double lo, double hi, int count) {
    const int i = static_cast<int>(std::floor((c - lo) / (hi - lo) * count));
    return std::min(count - 1, std::max(0, i));
  };
  const int col =
      x_axis ? bin(p.x, area_.min_x, area_.max_x, n) : bin(p.y, area_.min_y, area_.max_y, n);
  const int row =
      x_axis ? bin(p.y, area_.min_y, area_.max_y, k) : bin(p.x, area_.min_x, area_.max_x, k);
  return row * n + col;
}

bool SubareasStrategy::touched(const OccupancyGrid& grid, int i) const {
  const Area a = subarea(i);
  const Cell lo = grid.worldToCell(Point2D{a.min_x, a.min_y});
  const Cell hi = grid.worldToCell(Point2D{a.max_x, a.max_y});
  for (int y = std::max(0, lo.y); y <= std::min(grid.height() - 1, hi.y); ++y)
    for (int x = std::max(0, lo.x); x <= std::min(grid.width() - 1, hi.x); ++x)
      if (grid.classify(x, y) == CellClass::OPEN) return true;
  return false;
}

std::map<std::string, int> SubareasStrategy::finishedCounts() const {
  std::map<std::string, int> out;
  for (size_t i = 0; i < finished_.size(); ++i)
    if (finished_[i]) ++out[finished_by_[i]];
  return out;
}

std::vector<Area> SubareasStrategy::ownedAreas(const std::string& robot) const {
  std::vector<Area> out;
  for (size_t i = 0; i < reserved_by_.size(); ++i)
    if (reserved_by_[i] == robot && !finished_[i]) out.push_back(subarea(static_cast<int>(i)));
  return out;
}

std::vector<uint8_t> SubareasStrategy::allowedRegions(const StrategyInput& in,
                                                      std::vector<StrategyEvent>* events) {
  ensureLayout(*in.grid);
  const auto& regions = *in.regions;
  const int n = static_cast<int>(reserved_by_.size());
  // Strips of robots that are down are free again (3.2: the survivor takes over).
  for (int i = 0; i < n; ++i) {
    auto it = team_.find(reserved_by_[i]);
    if (!reserved_by_[i].empty() && reserved_by_[i] != self_ && it != team_.end() && !it->second.up)
      reserved_by_[i].clear();
  }
  std::vector<int> strip_of(regions.size());
  std::vector<std::vector<int>> in_strip(n);
  for (size_t r = 0; r < regions.size(); ++r) {
    strip_of[r] = subareaOf(regions[r].target_world);
    if (usable(in, r)) in_strip[strip_of[r]].push_back(static_cast<int>(r));
  }
  // A finished strip in which new frontiers showed up is open for reservation again.
  for (int i = 0; i < n; ++i)
    if (finished_[i] && reserved_by_[i].empty() && !in_strip[i].empty()) finished_[i] = 0;
  auto othersStrip = [&](int s) {
    return !reserved_by_[s].empty() && reserved_by_[s] != self_ && !finished_[s];
  };
  std::vector<uint8_t> allowed(regions.size(), 0);
  for (int guard = 0; guard <= n; ++guard) {
    if (current_ >= 0 && reserved_by_[current_] != self_) current_ = -1;  // lost a reservation race
    if (current_ >= 0) {
      if (!in_strip[current_].empty()) {
        for (int r : in_strip[current_]) allowed[r] = 1;
        return allowed;
      }
      if (touched(*in.grid, current_)) {
        finished_[current_] = 1;
        finished_by_[current_] = self_;
        reserved_by_[current_].clear();
        events->push_back(StrategyEvent{StrategyEventType::SUBAREA_FINISHED, self_,
                                        Point2D{in.pose.x, in.pose.y}, current_, in.time});
        current_ = -1;
        continue;
      }
      // Not seen yet: head for the frontier nearest to it (outside the others' strips).
      const Area a = subarea(current_);
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (size_t r = 0; r < regions.size(); ++r) {
        if (!usable(in, r) || othersStrip(strip_of[r])) continue;
        const double d = rectDistance(a, regions[r].target_world);
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(r);
        }
      }
      if (best >= 0) {
        allowed[best] = 1;
        return allowed;
      }
      break;  // nothing leads there now: help elsewhere
    }
    // Reserve the cheapest free strip: navigation cost of its best frontier, else distance.
    int pick = -1;
    double pick_cost = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (finished_[i] || !reserved_by_[i].empty()) continue;
      double cost;
      if (!in_strip[i].empty()) {
        cost = std::numeric_limits<double>::infinity();
        for (int r : in_strip[i])
          cost = std::min(cost, in.dt->cost(regions[r].target, in.grid->resolution()));
      } else if (touched(*in.grid, i)) {
        finished_[i] = 1;  // seen completely already (e.g. from a neighbouring strip)
        finished_by_[i] = self_;
        continue;
      } else {
        cost = rectDistance(subarea(i), Point2D{in.pose.x, in.pose.y}) +
               1e3;  // prefer strips with frontiers
      }
      if (cost < pick_cost) {
        pick_cost = cost;
        pick = i;
      }
    }
    if (pick < 0) break;
    reserved_by_[pick] = self_;
    current_ = pick;
    events->push_back(StrategyEvent{StrategyEventType::SUBAREA_RESERVED, self_,
                                    Point2D{in.pose.x, in.pose.y}, pick, in.time});
  }
  // No free strip left: help with every frontier that is not in another robot's strip.
  for (size_t r = 0; r < regions.size(); ++r)
    if (usable(in, r) && !othersStrip(strip_of[r])) allowed[r] = 1;
  return allowed;
}

void SubareasStrategy::onEvent(const StrategyEvent& e) {
  if (e.type == StrategyEventType::ROBOT_DOWN) {
    team_[e.robot].up = false;
    team_[e.robot].name = e.robot;
    for (auto& r : reserved_by_)
      if (r == e.robot) r.clear();
    return;
  }
  if (e.robot == self_ || e.subarea < 0) return;
  if (reserved_by_.empty()) {
    const int n = std::max(1, params_.subareas) * rows();
    reserved_by_.assign(n, "");
    finished_.assign(n, 0);
    finished_by_.assign(n, "");
  }
  if (e.subarea >= static_cast<int>(reserved_by_.size())) return;
  if (e.type == StrategyEventType::SUBAREA_RESERVED) {
    std::string& holder = reserved_by_[e.subarea];
    // Both reserved the same strip at once: the lexicographically smaller name keeps it.
    if (holder.empty() || holder == e.robot || e.robot < holder) {
      holder = e.robot;
      if (current_ == e.subarea) current_ = -1;
    }
  } else if (e.type == StrategyEventType::SUBAREA_FINISHED) {
    finished_[e.subarea] = 1;
    finished_by_[e.subarea] = e.robot;
    if (reserved_by_[e.subarea] == e.robot) reserved_by_[e.subarea].clear();
  }
}

// ------------------------------------------------------------------------------------------
void DynamicStrategy::reset(const std::vector<TeamMember>& team, const std::string& self) {
  MasterStrategy::reset(team, self);
  laid_out_ = false;
  progress_.clear();
  low_.clear();
  high_.clear();
  updates_ = 0;
}

void DynamicStrategy::ensureLayout(const OccupancyGrid& grid) {
  if (laid_out_) return;
  if (!area_.valid()) area_ = areaFor(grid);
  axis_ = area_.longAxis();
  std::vector<std::pair<double, std::string>> order;
  for (const auto& kv : team_)
    order.emplace_back(coord(Point2D{kv.second.pose.x, kv.second.pose.y}), kv.first);
  std::sort(order.begin(), order.end());
  if (order.empty()) return;
  low_ = order.front().second;
  high_ = order.back().second;
  for (const auto& o : order) progress_[o.second] = Progress{o.first, o.first, 0, false};
  laid_out_ = true;
  recomputeSplit();
  updates_ = 0;
}

double DynamicStrategy::timePerMetre(const std::string& robot) const {
  const auto t = team_.find(robot);
  const double v = (t != team_.end() && t->second.speed > 0.0) ? t->second.speed : 0.2;
  const auto p = progress_.find(robot);
  if (p == progress_.end()) return 1.0 / v;
  const double progress = std::max(1.0, std::fabs(p->second.reached - p->second.start));
  return 1.0 / v + params_.t_task * p->second.features / progress;
}

void DynamicStrategy::advance(const std::string& robot, const Point2D& p) {
  auto it = progress_.find(robot);
  if (it == progress_.end()) return;
  const double c = coord(p);
  if (robot == low_)
    it->second.reached = std::max(it->second.reached, c);
  else if (robot == high_)
    it->second.reached = std::min(it->second.reached, c);
}

void DynamicStrategy::recomputeSplit() {
  const double lo = axis_ == 0 ? area_.min_x : area_.min_y;
  const double hi = axis_ == 0 ? area_.max_x : area_.max_y;
  const bool low_up = team_.count(low_) && team_.at(low_).up;
  const bool high_up = team_.count(high_) && team_.at(high_).up;
  ++updates_;
  if (low_ == high_ || !high_up) {
    split_ = std::numeric_limits<double>::infinity();  // the low robot owns everything
    return;
  }
  if (!low_up) {
    split_ = -std::numeric_limits<double>::infinity();
    return;
  }
  double pa = progress_[low_].reached, pb = progress_[high_].reached;
  pa = std::max(pa, lo);
  pb = std::min(pb, hi);
  if (pb <= pa) {
    split_ = 0.5 * (pa + pb);
    return;
  }
  const double ta = timePerMetre(low_), tb = timePerMetre(high_);
  // Equal remaining times: (s - pa) * ta == (pb - s) * tb.
  split_ = pa + (pb - pa) * tb / (ta + tb);
}

void DynamicStrategy::updateMember(const TeamMember& member) {
  MasterStrategy::updateMember(member);
  advance(member.name, Point2D{member.pose.x, member.pose.y});
}

void DynamicStrategy::onEvent(const StrategyEvent& e) {
  switch (e.type) {
    case StrategyEventType::ROBOT_DOWN:
      team_[e.robot].name = e.robot;
      team_[e.robot].up = false;
      break;
    case StrategyEventType::FEATURE_EXTRACTED:
      if (progress_.count(e.robot)) ++progress_[e.robot].features;
      advance(e.robot, e.position);
      break;
    case StrategyEventType::SUBAREA_FINISHED:
      advance(e.robot, e.position);
      if (progress_.count(e.robot)) progress_[e.robot].finished = true;
      break;
    case StrategyEventType::SUBAREA_RESERVED:
      return;
  }
  if (laid_out_) recomputeSplit();
}

std::vector<Area> DynamicStrategy::ownedAreas(const std::string& robot) const {
  Area a = area_;
  const double s = std::max(axis_ == 0 ? area_.min_x : area_.min_y,
                            std::min(axis_ == 0 ? area_.max_x : area_.max_y, split_));
  if (robot == low_)
    (axis_ == 0 ? a.max_x : a.max_y) = s;
  else if (robot == high_)
    (axis_ == 0 ? a.min_x : a.min_y) = s;
  else
    return {};
  return {a};
}

std::vector<uint8_t> DynamicStrategy::allowedRegions(const StrategyInput& in,
                                                     std::vector<StrategyEvent>* events) {
  // Without a given area the split runs over what has been seen so far: the clamp of the split
  // follows it as the map grows (the axis stays the one chosen at the layout).
  if (!params_.area.valid()) area_ = areaFor(*in.grid);
  ensureLayout(*in.grid);
  const auto& regions = *in.regions;
  advance(in.self, Point2D{in.pose.x, in.pose.y});
  auto side = [&](std::vector<uint8_t>* allowed) {
    int count = 0;
    for (size_t r = 0; r < regions.size(); ++r) {
      const double c = coord(regions[r].target_world);
      const bool mine = in.self == low_ ? c <= split_ : (in.self == high_ ? c >= split_ : true);
      (*allowed)[r] = (mine && usable(in, r)) ? 1 : 0;
      count += (*allowed)[r];
    }
    return count;
  };
  std::vector<uint8_t> allowed(regions.size(), 0);
  if (side(&allowed) > 0) return allowed;
  bool any = false;
  for (size_t r = 0; r < regions.size(); ++r) any = any || usable(in, r);
  if (!any) return allowed;
  // Own part finished while the other still has frontiers: event -> new partition.
  StrategyEvent e{StrategyEventType::SUBAREA_FINISHED, in.self, Point2D{in.pose.x, in.pose.y}, -1,
                  in.time};
  onEvent(e);
  events->push_back(e);
  if (side(&allowed) > 0) return allowed;
  // Still nothing on this side (e.g. frontiers behind the other robot): help anywhere; the
  // other's acknowledged target stays excluded by E^cor.
  for (size_t r = 0; r < regions.size(); ++r) allowed[r] = usable(in, r) ? 1 : 0;
  return allowed;
}

// ------------------------------------------------------------------------------------------
std::unique_ptr<MasterStrategy> makeStrategy(const StrategyParams& params, std::string* error) {
  if (params.name == "frontier") return std::make_unique<FrontierStrategy>(params);
  if (params.name == "subareas") return std::make_unique<SubareasStrategy>(params);
  if (params.name == "dynamic") return std::make_unique<DynamicStrategy>(params);
  if (error)
    *error = "unknown master strategy '" + params.name + "' (frontier | subareas | dynamic)";
  return nullptr;
}

}  // namespace exploration
}  // namespace coop_mapping
