// Prospect values of frontier regions (thesis 4.2) and target selection:
//   eq. 4.2  E^d   navigation cost = distance transform at the region's target
//   eq. 4.3  E^l   localizability = 1 / sum_j vis_j over the features visible from the region
//   eq. 4.4  E^cor coordination = 0 if the region is chosen by a robot or within that robot's
//                  sensor range around its target, 1 otherwise
//   eq. 4.5  E^dl    = (E^d)^a + (E^l)^b                 (one robot)
//   eq. 4.7  E^dlcor = [(E^d)^a + (E^l)^b] * E^cor       (several robots)
//   eq. 4.6  E* = argmin over the regions
// Eq. 4.7 taken literally would make an excluded region (E^cor = 0, product 0) the argmin,
// the opposite of what 4.2.4 and Fig. 4.7 describe ("deletes the target of the other master
// from its own destination list"), so E^cor = 0 is implemented as an exclusion from the argmin.
// Baselines for comparison: nearest frontier (Yamauchi 98; no coordination) and Burgard-style
// utility reduction (Burgard et al. 2005: utility minus beta * cost, utility of targets near
// another robot's target reduced by the probability of being seen from there).
#pragma once

#include <string>
#include <vector>

#include "coop_mapping/exploration/distance_transform.h"
#include "coop_mapping/exploration/frontier.h"
#include "coop_mapping/exploration/occupancy_grid.h"
#include "coop_mapping/exploration/types.h"

namespace coop_mapping {
namespace exploration {

/// Visibility model for eq. 4.3.
struct LocalizabilityParams {
  double visibility_range = 6.0;  ///< stereo range: vis_j = weight_j * (1 - d / range), 0 beyond
  bool line_of_sight = true;      ///< a feature is visible only if no Occupied cell blocks the ray
  double los_tolerance =
      0.3;  ///< the last metres before the feature are not checked (it sits on a wall)
  double no_feature_cost =
      10.0;  ///< E^l of a region without any visible feature (4.2.5: "high value")
};

/// @brief vis_j of one landmark seen from `from` (0 when out of range or occluded), eq. 4.3.
double featureVisibility(const OccupancyGrid& grid, const Point2D& from, const Landmark2D& landmark,
                         const LocalizabilityParams& params);
/// @brief sum_j vis_j over all landmarks visible from `from` (the localization quality).
double localizationQuality(const OccupancyGrid& grid, const Point2D& from,
                           const std::vector<Landmark2D>& landmarks,
                           const LocalizabilityParams& params);
/// @brief E^l = 1 / quality (eq. 4.3); params.no_feature_cost when quality == 0 (4.2.5).
double localizabilityCost(double quality, const LocalizabilityParams& params);

/// @brief E^cor of eq. 4.4 for a region target: 0 if within any reservation's sensor range
/// (the reserved target itself is at distance 0), else 1. Reservations of `self` are ignored.
int coordinationValue(const Point2D& target, const std::vector<Reservation>& reservations,
                      const std::string& self = "");

enum class SelectionMethod {
  PROSPECT,          ///< eq. 4.5 / 4.7 with the E^cor exclusion (thesis)
  NEAREST_FRONTIER,  ///< Yamauchi 98 / explore_lite: lowest E^d, no coordination
  BURGARD,           ///< Burgard et al.: max U - beta * cost, U reduced near others' targets
};
/// @brief "prospect" | "nearest" | "burgard" -> method; false for an unknown name.
bool parseSelectionMethod(const std::string& name, SelectionMethod* method);
const char* selectionMethodName(SelectionMethod method);

struct ProspectParams {
  double a = 1.0;  ///< exponent of E^d (eq. 4.5)
  double b = 1.0;  ///< exponent of E^l (eq. 4.5)
  /// E^d in metres divided by the largest E^d among the reachable regions, so E^d and E^l are of
  /// comparable size and a, b set the priority (the thesis' totals of 0.1..0.5 in 4.4.1 suggest
  /// normalised terms). false: E^d in metres as eq. 4.2 reads.
  bool normalize_distance = true;
  bool use_localizability = true;  ///< false: E^l = 1 for all regions (no feature map: neutral)
  /// l_min of 4.2.3 on the localization quality sum(vis_j): if the best region's quality is
  /// below it, the evaluation is "not validated" and the nearest region is chosen instead.
  double l_min = 0.0;
  bool use_coordination = true;  ///< eq. 4.7 (true) or eq. 4.5 (false)
  SelectionMethod method = SelectionMethod::PROSPECT;
  double burgard_beta = 1.0;  ///< weight of the normalised cost against utility 1
  LocalizabilityParams localizability;
};

/// All prospect values of one region for one robot.
struct RegionEvaluation {
  int region = -1;  ///< index into the region list
  Point2D target;   ///< the region's target point
  bool reachable = false;
  bool allowed = true;      ///< false when a strategy or a blacklist removed the region
  double distance_m = 0.0;  ///< E_{x,y} * resolution at the target (metres), eq. 4.2
  double e_d = 0.0;         ///< E^d as used in eq. 4.5 (normalised when normalize_distance)
  double quality = 0.0;     ///< sum vis_j
  bool localizability_evaluated = false;  ///< false: no feature map, e_l neutral
  double e_l = 1.0;                       ///< eq. 4.3
  int e_cor = 1;                          ///< eq. 4.4
  double total = 0.0;                     ///< eq. 4.5 or 4.7 (before the exclusion)
  double utility = 0.0;                   ///< Burgard baseline only: U - beta * cost
};

/// @brief Evaluates every region for one robot (eq. 4.2-4.5, 4.7). `landmarks` may be null
/// (no feature map: E^l neutral = 1). `allowed` (optional, one flag per region) comes from the
/// strategy; disallowed regions are still evaluated but never selected.
std::vector<RegionEvaluation> evaluateRegions(const OccupancyGrid& grid,
                                              const DistanceTransform& dt,
                                              const std::vector<FrontierRegion>& regions,
                                              const std::vector<Landmark2D>* landmarks,
                                              const std::vector<Reservation>& reservations,
                                              const std::string& self, const ProspectParams& params,
                                              const std::vector<uint8_t>* allowed = nullptr);

/// Outcome of a selection.
struct Selection {
  int index = -1;                 ///< index into the evaluations (== region index), -1: none left
  bool fallback_nearest = false;  ///< l_min fallback of 4.2.3 was applied
  std::vector<int> ranking;       ///< selectable regions, best first (next best on failure)
};

/// @brief Eq. 4.6 (or the baseline of params.method) over the selectable regions (reachable,
/// allowed, and for PROSPECT with coordination E^cor = 1), with the l_min fallback.
/// For BURGARD, `reservations` reduce utilities by P(seen) = max(0, 1 - d / sensor_range).
Selection selectTarget(std::vector<RegionEvaluation>* evaluations,
                       const std::vector<Reservation>& reservations, const std::string& self,
                       const ProspectParams& params);

}  // namespace exploration
}  // namespace coop_mapping
