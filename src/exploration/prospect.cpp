// Prospect values eq. 4.2-4.7 and the baseline selectors (thesis 4.2).
#include "coop_mapping/exploration/prospect.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace coop_mapping {
namespace exploration {

namespace {
// True if an Occupied cell lies on the ray from `a` to `b`, ignoring the last `skip_m` metres.
bool occluded(const OccupancyGrid& grid, const Point2D& a, const Point2D& b, double skip_m) {
  const double len = distance(a, b);
  const double check = len - skip_m;
  if (check <= 0.0) return false;
  const double step = 0.5 * grid.resolution();
  const int n = static_cast<int>(std::ceil(check / step));
  for (int i = 1; i <= n; ++i) {
    const double t = std::min(check, i * step) / len;
    const Cell c = grid.worldToCell(Point2D{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
    if (grid.inBounds(c) && grid.classify(c.x, c.y) == CellClass::OCCUPIED) return true;
  }
  return false;
}
}  // namespace

double featureVisibility(const OccupancyGrid& grid, const Point2D& from, const Landmark2D& landmark,
                         const LocalizabilityParams& params) {
  const Point2D p{landmark.x, landmark.y};
  const double d = distance(from, p);
  if (!(params.visibility_range > 0.0) || d >= params.visibility_range) return 0.0;
  if (params.line_of_sight && occluded(grid, from, p, params.los_tolerance)) return 0.0;
  // Nearer features are more visible (4.2.3): linear fall-off to 0 at the stereo range.
  return std::max(0.0, landmark.weight) * (1.0 - d / params.visibility_range);
}

double localizationQuality(const OccupancyGrid& grid, const Point2D& from,
                           const std::vector<Landmark2D>& landmarks,
                           const LocalizabilityParams& params) {
  double sum = 0.0;
  for (const auto& lm : landmarks) sum += featureVisibility(grid, from, lm, params);
  return sum;
}

double localizabilityCost(double quality, const LocalizabilityParams& params) {
  return quality > 0.0 ? 1.0 / quality : params.no_feature_cost;  // eq. 4.3, 4.2.5
}

int coordinationValue(const Point2D& target, const std::vector<Reservation>& reservations,
                      const std::string& self) {
  for (const auto& r : reservations) {
    if (!self.empty() && r.robot == self) continue;
    if (distance(target, r.target) <= std::max(0.0, r.sensor_range)) return 0;  // eq. 4.4
  }
  return 1;
}

bool parseSelectionMethod(const std::string& name, SelectionMethod* method) {
  if (name == "prospect")
    *method = SelectionMethod::PROSPECT;
  else if (name == "nearest")
    *method = SelectionMethod::NEAREST_FRONTIER;
  else if (name == "burgard")
    *method = SelectionMethod::BURGARD;
  else
    return false;
  return true;
}

const char* selectionMethodName(SelectionMethod method) {
  switch (method) {
    case SelectionMethod::PROSPECT:
      return "prospect";
    case SelectionMethod::NEAREST_FRONTIER:
      return "nearest";
    case SelectionMethod::BURGARD:
      return "burgard";
  }
  return "?";
}

std::vector<RegionEvaluation> evaluateRegions(const OccupancyGrid& grid,
                                              const DistanceTransform& dt,
                                              const std::vector<FrontierRegion>& regions,
                                              const std::vector<Landmark2D>* landmarks,
                                              const std::vector<Reservation>& reservations,
                                              const std::string& self, const ProspectParams& params,
                                              const std::vector<uint8_t>* allowed) {
  std::vector<RegionEvaluation> out(regions.size());
  double max_d = 0.0;
  for (size_t i = 0; i < regions.size(); ++i) {
    RegionEvaluation& e = out[i];
    const FrontierRegion& r = regions[i];
    e.region = static_cast<int>(i);
    e.target = r.target_world;
    e.reachable = r.reachable && dt.reachable(r.target);
    e.allowed = !allowed || (i < allowed->size() && (*allowed)[i] != 0);
    e.distance_m = e.reachable ? dt.cost(r.target, grid.resolution()) : 0.0;  // eq. 4.2
    if (e.reachable) max_d = std::max(max_d, e.distance_m);
    if (params.use_localizability && landmarks) {
      e.quality = localizationQuality(grid, r.target_world, *landmarks, params.localizability);
      e.e_l = localizabilityCost(e.quality, params.localizability);  // eq. 4.3
      e.localizability_evaluated = true;
    } else {
      e.quality = 0.0;
      e.e_l = 1.0;  // no feature map: neutral, every region alike
    }
    e.e_cor = coordinationValue(r.target_world, reservations, self);  // eq. 4.4
  }
  for (auto& e : out) {
    e.e_d = params.normalize_distance ? (max_d > 0.0 ? e.distance_m / max_d : 0.0) : e.distance_m;
    const double base = std::pow(e.e_d, params.a) + std::pow(e.e_l, params.b);  // eq. 4.5
    e.total = params.use_coordination ? base * e.e_cor : base;                  // eq. 4.7
  }
  return out;
}

Selection selectTarget(std::vector<RegionEvaluation>* evaluations,
                       const std::vector<Reservation>& reservations, const std::string& self,
                       const ProspectParams& params) {
  Selection sel;
  if (!evaluations) return sel;
  auto& ev = *evaluations;
  std::vector<int> cand;
  for (size_t i = 0; i < ev.size(); ++i) {
    const auto& e = ev[i];
    if (!e.reachable || !e.allowed) continue;
    // E^cor = 0 excludes the region (see header): never "min of a product with 0".
    if (params.method == SelectionMethod::PROSPECT && params.use_coordination && e.e_cor == 0)
      continue;
    cand.push_back(static_cast<int>(i));
  }
  if (cand.empty()) return sel;
  auto by = [&](auto key) {
    std::stable_sort(cand.begin(), cand.end(),
                     [&](int a, int b) { return key(ev[a]) < key(ev[b]); });
  };
  switch (params.method) {
    case SelectionMethod::NEAREST_FRONTIER:
      by([](const RegionEvaluation& e) { return e.distance_m; });
      break;
    case SelectionMethod::BURGARD: {
      double max_d = 0.0;
      for (int i : cand) max_d = std::max(max_d, ev[i].distance_m);
      for (int i : cand) {
        double u = 1.0;
        for (const auto& r : reservations) {
          if (!self.empty() && r.robot == self) continue;
          const double d = distance(ev[i].target, r.target);
          const double p = r.sensor_range > 0.0 ? std::max(0.0, 1.0 - d / r.sensor_range) : 0.0;
          u -= p;  // utility reduction by the probability of being covered from r's target
        }
        const double cost = max_d > 0.0 ? ev[i].distance_m / max_d : 0.0;
        ev[i].utility = u - params.burgard_beta * cost;
      }
      by([](const RegionEvaluation& e) { return -e.utility; });
      break;
    }
    case SelectionMethod::PROSPECT:
    default:
      by([](const RegionEvaluation& e) { return e.total; });  // eq. 4.6
      const auto& best = ev[cand.front()];
      if (best.localizability_evaluated && params.l_min > 0.0 && best.quality < params.l_min) {
        // 4.2.3: evaluation not validated -> go to the nearest region to find features.
        by([](const RegionEvaluation& e) { return e.distance_m; });
        sel.fallback_nearest = true;
      }
      break;
  }
  sel.ranking = cand;
  sel.index = cand.front();
  return sel;
}

}  // namespace exploration
}  // namespace coop_mapping
