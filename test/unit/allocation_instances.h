// Instances shared by the allocation gtests and benchmark: a thesis-like corridor (Fig. 5.15)
// and random "explored" rooms where detection time grows with the distance from the
// exploration start, as when a master sweeps outwards.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "coop_mapping/allocation/allocation.h"

namespace coop_mapping {
namespace allocation {
namespace testing {

/// @brief 20 places along a 30 m corridor, 1.5 m apart, found 3 per exploration step;
/// three slaves waiting behind the exploration start (0, 0).
inline void corridorInstance(std::vector<AllocTask>* tasks, std::vector<AllocSlave>* slaves) {
  tasks->clear();
  slaves->clear();
  for (uint32_t k = 0; k < 20; ++k) {
    AllocTask t;
    t.id = 100 + k;
    t.place = {1.5 * k, (k % 2) ? 0.8 : -0.8};
    t.group = k / 3;
    t.detection_time = 10.0 * k;
    tasks->push_back(t);
  }
  const char* names[] = {"slave1", "slave2", "slave3"};
  for (int i = 0; i < 3; ++i) {
    AllocSlave s;
    s.name = names[i];
    s.position = {-1.0 - i, 0.0};
    slaves->push_back(s);
  }
}

/// @brief Random instance in a w x h room explored from (0.5, 0.5).
inline void randomInstance(std::mt19937* rng, size_t n_tasks, size_t n_slaves, double w, double h,
                           std::vector<AllocTask>* tasks, std::vector<AllocSlave>* slaves) {
  std::uniform_real_distribution<double> ux(0.0, w), uy(0.0, h), noise(0.0, 2.0), near(0.0, 2.0);
  tasks->clear();
  slaves->clear();
  for (size_t k = 0; k < n_tasks; ++k) {
    AllocTask t;
    t.id = static_cast<uint32_t>(1 + 7 * k);  // sparse, unordered w.r.t. time
    t.place = {ux(*rng), uy(*rng)};
    t.detection_time = euclidean({0.5, 0.5}, t.place) + noise(*rng);
    t.group = static_cast<uint32_t>(t.detection_time / 4.0);  // one exploration step per 4 m
    tasks->push_back(t);
  }
  for (size_t i = 0; i < n_slaves; ++i) {
    AllocSlave s;
    s.name = "slave" + std::to_string(i + 1);
    s.position = {near(*rng), near(*rng)};
    slaves->push_back(s);
  }
}

}  // namespace testing
}  // namespace allocation
}  // namespace coop_mapping
