// Fast OctoMap scan insertion. OcTree::insertPointCloud casts one ray per point into an
// unordered KeySet and updates every key with the parents' occupancy refreshed on each call
// (with discretize = true it first de-duplicates the end points: ~21,000 points/s on
// bench_fusion's 48,000-point RoSi-like scans at 5 cm, about 4x slower than this). Here:
//  1. end points are discretised to their voxel and de-duplicated (as computeDiscreteUpdate),
//  2. rays are cast with OcTree::computeRayKeys (the same 3D-DDA as OctoMap) into a dense bit
//     volume over the scan's bounding box instead of a hash set (optionally in parallel),
//  3. free-space rays can be bounded (max_free_range), and
//  4. the tree is updated lazily (leaves only) and the inner nodes once at the end.
// The occupied and the free voxels equal those of insertPointCloud(..., discretize = true)
// (bench keys octomap_agreement_occupied / octomap_agreement_free).
#pragma once

#include <octomap/OcTree.h>

#include <cstddef>

#include "coop_mapping/fusion/fast_octomap_options.h"

namespace coop_mapping {
namespace fusion {

struct InsertStats {
  size_t points = 0;  ///< input end points
  size_t unique_endpoints = 0;
  size_t free_updates = 0;
  size_t occupied_updates = 0;
};

/// @brief Inserts a scan (map-frame points, true sensor origin) into `tree` with the fast
/// discretised update described above.
InsertStats insertScanFast(octomap::OcTree& tree, const octomap::Pointcloud& points,
                           const octomap::point3d& origin, const FastInsertOptions& options = {});

/// @brief min(fraction of a's occupied leaves occupied in b, and vice versa), compared at the
/// finest resolution (both trees must share the resolution). 1 when both are empty.
double occupiedAgreement(const octomap::OcTree& a, const octomap::OcTree& b);

/// @brief The same for the free (known, not occupied) voxels.
double freeAgreement(const octomap::OcTree& a, const octomap::OcTree& b);

}  // namespace fusion
}  // namespace coop_mapping
