// SICK LMS200 planar laser scanner model (Table B.3), ROS-free.
#pragma once

#include <random>
#include <vector>

#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace sim {

/// LMS200 settings (Table B.3 defaults).
struct Lms200Config {
  double fov = M_PI;                       ///< 180 deg (100 deg for RoSi)
  double angular_resolution = M_PI / 360;  ///< 1, 0.5 or 0.25 deg
  double max_range = 80.0;                 ///< m
  double min_range = 0.05;
  double sigma = 0.005;            ///< statistical error (1 sigma), 5 mm
  double systematic_max = 0.015;   ///< systematic error bound, +-15 mm
  double range_resolution = 0.01;  ///< output resolution 10 mm (0 = none)
  /// @brief Beams per scan: fov / resolution + 1 (361 at 0.5 deg, 401 for 100 deg at 0.25).
  int beams() const;
};

/// Range noise of one scanner: a systematic offset drawn once per scanner from
/// U(-systematic_max, +systematic_max), plus N(0, sigma^2) per measurement, then rounded to
/// range_resolution. Readings beyond max_range are +inf (REP-117 "no return").
class Lms200Noise {
 public:
  Lms200Noise(const Lms200Config& cfg, uint32_t seed);
  /// @brief Applies the noise model to an ideal range.
  float apply(double ideal);
  double systematicOffset() const { return offset_; }
  const Lms200Config& config() const { return cfg_; }

 private:
  Lms200Config cfg_;
  std::mt19937 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  double offset_ = 0.0;
};

/// A planar LMS200 on a robot.
class Lms200 {
 public:
  Lms200(const Lms200Config& cfg, uint32_t seed) : noise_(cfg, seed) {}
  /// @brief One scan from the sensor pose (world frame, scan plane at height z), beams
  /// counter-clockwise from -fov/2 to +fov/2; ranges with noise, intensities = remission.
  void scan(const World& world, const Pose2& sensor, double z, const std::vector<Primitive>* others,
            std::vector<float>* ranges, std::vector<float>* intensities);
  const Lms200Config& config() const { return noise_.config(); }
  Lms200Noise& noise() { return noise_; }

 private:
  Lms200Noise noise_;
  std::vector<float> ideal_;
  std::vector<Material> mats_;
};

}  // namespace sim
}  // namespace coop_mapping
