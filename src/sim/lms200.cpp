#include "coop_mapping/sim/lms200.h"

#include <cmath>
#include <limits>

namespace coop_mapping {
namespace sim {

int Lms200Config::beams() const {
  return static_cast<int>(std::lround(fov / angular_resolution)) + 1;
}

Lms200Noise::Lms200Noise(const Lms200Config& cfg, uint32_t seed) : cfg_(cfg), rng_(seed) {
  std::uniform_real_distribution<double> u(-cfg.systematic_max, cfg.systematic_max);
  offset_ = cfg.systematic_max > 0.0 ? u(rng_) : 0.0;
}

float Lms200Noise::apply(double ideal) {
  if (!(ideal < cfg_.max_range)) return std::numeric_limits<float>::infinity();
  double r = ideal + offset_ + cfg_.sigma * gauss_(rng_);
  if (cfg_.range_resolution > 0.0)
    r = std::round(r / cfg_.range_resolution) * cfg_.range_resolution;
  if (r < cfg_.min_range) r = cfg_.min_range;
  return static_cast<float>(r);
}

void Lms200::scan(const World& world, const Pose2& s, double z,
                  const std::vector<Primitive>* others, std::vector<float>* ranges,
                  std::vector<float>* intensities) {
  const Lms200Config& c = noise_.config();
  const int n = c.beams();
  ideal_.resize(n);
  mats_.resize(n);
  world.planarScan(s.x, s.y, z, s.theta - 0.5 * c.fov, c.angular_resolution, n, c.max_range, others,
                   ideal_.data(), mats_.data());
  ranges->resize(n);
  if (intensities) intensities->resize(n);
  for (int i = 0; i < n; ++i) {
    (*ranges)[i] = mats_[i] == Material::NONE ? std::numeric_limits<float>::infinity()
                                              : noise_.apply(ideal_[i]);
    if (intensities) (*intensities)[i] = static_cast<float>(remission(mats_[i]));
  }
}

}  // namespace sim
}  // namespace coop_mapping
