// The scene of the rosi_capture rostest, shared by its scanner stand-in and its checks: a
// 6 m wide corridor, two blue doors on the end wall 7 m ahead, a red bin (distractor) and a
// master robot with its three beacons, all in the slave's rosi frame (URDF: 0.2 m ahead of
// and 0.8 m above the slave's base_link).
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "coop_mapping/rosi/synthetic_scene.h"

namespace rosi_test {

namespace r = coop_mapping::rosi;

constexpr double kRosiX = 0.2, kRosiZ = 0.8;    // base_link -> rosi (URDF)
const Eigen::Vector3d kDoorA(6.98, -1.5, 0.2);  // visible leaf centres, rosi frame
const Eigen::Vector3d kDoorB(6.98, 1.5, 0.2);
constexpr double kMasterX = 3.0, kMasterY = -2.0, kMasterTheta = 0.5;  // in slave base_link
constexpr int kCameraWidth = 1280, kCameraHeight = 960;
constexpr double kCameraHfov = 70.0 * M_PI / 180.0;

inline r::SyntheticScene makeScene() {
  r::SyntheticScene s;
  const cv::Vec3b wall(190, 185, 180), blue(190, 60, 30), red(25, 25, 200);  // bgr
  s.addRoom({-6, -3, -kRosiZ}, {7, 3, 2.5 - kRosiZ}, wall, 0.55f);
  s.addDoor(kDoorA, M_PI, 1.0, 2.0, blue, 0.25f);
  s.addDoor(kDoorB, M_PI, 1.0, 2.0, blue, 0.25f);
  s.addCylinder({4.0, -0.3, -kRosiZ}, 0.2, 0.6, red, 0.35f);  // the red bin
  // The master: body box and beacons (odete2_master.urdf), in the slave's base frame.
  Eigen::Isometry3d rosi_from_base = Eigen::Isometry3d::Identity();
  rosi_from_base.translation() = Eigen::Vector3d(-kRosiX, 0.0, -kRosiZ);
  Eigen::Isometry3d master = Eigen::Isometry3d::Identity();
  master.translation() = Eigen::Vector3d(kMasterX, kMasterY, 0.0);
  master.linear() = Eigen::AngleAxisd(kMasterTheta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.translation() = Eigen::Vector3d(0.05, 0, 0.25);
  s.addBox(rosi_from_base * master * body, {0.70, 0.55, 0.40}, {150, 150, 150}, 0.45f);
  const Eigen::Vector3d beacons[3] = {{0, 0.22, 0.75}, {0, -0.22, 0.75}, {0.32, 0, 0.75}};
  for (const auto& b : beacons) {
    s.addCylinder(rosi_from_base * master * b - Eigen::Vector3d(0, 0, 0.1), 0.03, 0.2,
                  {240, 240, 240}, 0.98f);
  }
  return s;
}

}  // namespace rosi_test
