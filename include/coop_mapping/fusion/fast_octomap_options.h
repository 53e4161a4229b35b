// Options of the fast OctoMap insertion (fast_octomap.h), without OctoMap includes.
#pragma once

#include <cstddef>

namespace coop_mapping {
namespace fusion {

struct FastInsertOptions {
  /// Points farther than this from the origin only clear space up to max_range (< 0: none).
  double max_range = -1.0;
  /// Free space is cleared at most this far along each ray (< 0: up to the end point).
  double max_free_range = -1.0;
  /// Threads used for ray casting (1 = the caller's thread only).
  int threads = 1;
  /// Dense bit volume limit in voxels; larger scans fall back to a hash set.
  size_t max_dense_voxels = size_t(1) << 28;
};

}  // namespace fusion
}  // namespace coop_mapping
