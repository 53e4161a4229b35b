// Fast discretised OctoMap insertion (see fast_octomap.h for the method).
#include "coop_mapping/fusion/fast_octomap.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <thread>
#include <vector>

namespace coop_mapping {
namespace fusion {

namespace {

// Bit volume over the key bounding box of one scan; falls back to a KeySet when too large.
class KeyVolume {
 public:
  KeyVolume(const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi, size_t max_voxels) {
    for (int i = 0; i < 3; ++i) {
      lo_[i] = lo[i];
      n_[i] = static_cast<size_t>(hi[i]) - lo[i] + 1;
    }
    const size_t total = n_[0] * n_[1] * n_[2];
    dense_ = total <= max_voxels;
    if (dense_) bits_.assign((total + 63) / 64, 0);
  }
  bool dense() const { return dense_; }
  size_t index(const octomap::OcTreeKey& k) const {
    return ((static_cast<size_t>(k[0] - lo_[0]) * n_[1]) + (k[1] - lo_[1])) * n_[2] +
           (k[2] - lo_[2]);
  }
  void set(const octomap::OcTreeKey& k) {
    if (dense_) {
      const size_t i = index(k);
      bits_[i >> 6] |= uint64_t(1) << (i & 63);
    } else {
      set_.insert(k);
    }
  }
  bool test(const octomap::OcTreeKey& k) const {
    if (dense_) {
      const size_t i = index(k);
      return (bits_[i >> 6] >> (i & 63)) & 1u;
    }
    return set_.count(k) != 0;
  }
  void merge(const KeyVolume& o) {
    if (dense_) {
      for (size_t i = 0; i < bits_.size(); ++i) bits_[i] |= o.bits_[i];
    } else {
      set_.insert(o.set_.begin(), o.set_.end());
    }
  }
  template <class F>
  void forEach(F&& f) const {
    if (!dense_) {
      for (const auto& k : set_) f(k);
      return;
    }
    const size_t nyz = n_[1] * n_[2];
    for (size_t w = 0; w < bits_.size(); ++w) {
      uint64_t word = bits_[w];
      while (word) {
        const int b = __builtin_ctzll(word);
        word &= word - 1;
        const size_t i = (w << 6) + b;
        const size_t x = i / nyz, rem = i % nyz;
        f(octomap::OcTreeKey(static_cast<octomap::key_type>(lo_[0] + x),
                             static_cast<octomap::key_type>(lo_[1] + rem / n_[2]),
                             static_cast<octomap::key_type>(lo_[2] + rem % n_[2])));
      }
    }
  }

 private:
  size_t lo_[3];
  size_t n_[3];
  bool dense_;
  std::vector<uint64_t> bits_;
  octomap::KeySet set_;
};

struct RaySpec {
  octomap::point3d from, to;
};

}  // namespace

InsertStats insertScanFast(octomap::OcTree& tree, const octomap::Pointcloud& points,
                           const octomap::point3d& origin, const FastInsertOptions& options) {
  InsertStats stats;
  stats.points = points.size();
  octomap::OcTreeKey origin_key;
  if (!tree.coordToKeyChecked(origin, origin_key)) return stats;

  // 1. Discretise and de-duplicate the end points (computeDiscreteUpdate's idea).
  octomap::KeySet occupied_set, far_set;
  std::vector<octomap::OcTreeKey> occupied;
  std::vector<octomap::point3d> far_ends;
  occupied.reserve(points.size() / 2);
  for (size_t i = 0; i < points.size(); ++i) {
    const octomap::point3d& p = points[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) continue;
    const octomap::point3d d = p - origin;
    const double len = d.norm();
    octomap::OcTreeKey k;
    if (options.max_range < 0 || len <= options.max_range) {
      if (tree.coordToKeyChecked(p, k) && occupied_set.insert(k).second) occupied.push_back(k);
    } else {
      const octomap::point3d end = origin + d * static_cast<float>(options.max_range / len);
      if (tree.coordToKeyChecked(end, k) && far_set.insert(k).second)
        far_ends.push_back(tree.keyToCoord(k));
    }
  }
  stats.unique_endpoints = occupied.size() + far_ends.size();

  // Rays go to voxel centres; each is cut to its last max_free_range metres when bounded.
  std::vector<RaySpec> rays;
  rays.reserve(stats.unique_endpoints);
  auto addRay = [&](const octomap::point3d& end) {
    octomap::point3d from = origin;
    if (options.max_free_range > 0) {
      const octomap::point3d d = end - origin;
      const double len = d.norm();
      if (len > options.max_free_range)
        from = end - d * static_cast<float>(options.max_free_range / len);
    }
    rays.push_back({from, end});
  };
  for (const auto& k : occupied) addRay(tree.keyToCoord(k));
  for (const auto& e : far_ends) addRay(e);

  // Key bounding box of origin and all end points: DDA rays stay inside it (convexity).
  octomap::OcTreeKey lo = origin_key, hi = origin_key;
  auto grow = [&](const octomap::OcTreeKey& k) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], k[i]);
      hi[i] = std::max(hi[i], k[i]);
    }
  };
  for (const auto& k : occupied) grow(k);
  for (const auto& k : far_set) grow(k);

  // 2. Ray casting (OctoMap's own 3D-DDA) into per-thread bit volumes, then OR-ed.
  const int threads = std::max(1, std::min(options.threads, 8));
  std::vector<KeyVolume> vols;
  vols.reserve(threads);
  for (int t = 0; t < threads; ++t) vols.emplace_back(lo, hi, options.max_dense_voxels);
  auto work = [&](int t) {
    octomap::KeyRay ray;
    KeyVolume& v = vols[t];
    for (size_t i = t; i < rays.size(); i += threads) {
      if (!tree.computeRayKeys(rays[i].from, rays[i].to, ray)) continue;
      for (const auto& k : ray) v.set(k);
    }
  };
  if (threads == 1) {
    work(0);
  } else {
    // A bounded parallel section (joined before returning); computeRayKeys is const.
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
    for (int t = 1; t < threads; ++t) vols[0].merge(vols[t]);
  }

  // 3. Leaf updates (free first, occupied wins within a scan, as insertPointCloud), lazily;
  // inner nodes are refreshed once afterwards.
  vols[0].forEach([&](const octomap::OcTreeKey& k) {
    if (occupied_set.count(k)) return;
    tree.updateNode(k, false, true);
    ++stats.free_updates;
  });
  for (const auto& k : occupied) {
    tree.updateNode(k, true, true);
    ++stats.occupied_updates;
  }
  tree.updateInnerOccupancy();
  return stats;
}

namespace {
// Calls f(key) for every finest-resolution key covered by the occupied (or the free) leaves of
// `tree`.
template <class F>
void forEachKey(const octomap::OcTree& tree, bool occupied, F&& f) {
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it) != occupied) continue;
    const unsigned span = 1u << (depth - it.getDepth());
    const octomap::OcTreeKey base = it.getIndexKey();
    for (unsigned x = 0; x < span; ++x)
      for (unsigned y = 0; y < span; ++y)
        for (unsigned z = 0; z < span; ++z)
          f(octomap::OcTreeKey(static_cast<octomap::key_type>(base[0] + x),
                               static_cast<octomap::key_type>(base[1] + y),
                               static_cast<octomap::key_type>(base[2] + z)));
  }
}

double containedFraction(const octomap::OcTree& a, const octomap::OcTree& b, bool occupied) {
  size_t total = 0, hit = 0;
  forEachKey(a, occupied, [&](const octomap::OcTreeKey& k) {
    ++total;
    const auto* n = b.search(k);
    if (n && b.isNodeOccupied(n) == occupied) ++hit;
  });
  return total == 0 ? 1.0 : static_cast<double>(hit) / total;
}
}  // namespace

double occupiedAgreement(const octomap::OcTree& a, const octomap::OcTree& b) {
  return std::min(containedFraction(a, b, true), containedFraction(b, a, true));
}

double freeAgreement(const octomap::OcTree& a, const octomap::OcTree& b) {
  return std::min(containedFraction(a, b, false), containedFraction(b, a, false));
}

}  // namespace fusion
}  // namespace coop_mapping
