// Floor plans shared by the simulator's unit tests.
#pragma once

#include <opencv2/core.hpp>

#include "coop_mapping/sim/world.h"

namespace coop_test {

// A 20 x 10 m box at 5 cm: free x in [0.2, 19.8], y in [0.2, 9.8], everything known.
inline coop_mapping::sim::FloorPlan box20() {
  coop_mapping::sim::FloorPlan p;
  p.resolution = 0.05;
  p.width = 400;
  p.height = 200;
  p.solid = cv::Mat::ones(p.height, p.width, CV_8U);
  p.solid(cv::Rect(4, 4, 392, 192)).setTo(0);
  p.known = cv::Mat::ones(p.height, p.width, CV_8U);
  return p;
}

}  // namespace coop_test
