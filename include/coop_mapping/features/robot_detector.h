// Visual robot detector (thesis 5.3.1, Alg. 5.1): a master's stereo camera finds the three
// coloured cubes of a slave (two axle cubes above the wheel axle, one head cube ahead; see
// config/urdf/odete2_slave.urdf cube_* links) and returns the slave's pose (x, y, theta) in
// the master's base frame. Usable range 2.5-6.5 m (5.3.1).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coop_mapping/features/types.h"

namespace coop_mapping {
namespace features {

struct RobotDetectorConfig {
  HsvReference axle_colour{60, 220, 170, 14, 90, 130};  ///< green (URDF cube_axle)
  HsvReference head_colour{27, 230, 190, 8, 80, 120};   ///< yellow (URDF cube_head)
  double cube_size = 0.12;
  /// Cube centres in the slave's base frame (from the URDF; these are its values).
  Eigen::Vector3d cube_left{0, 0.22, 1.10}, cube_right{0, -0.22, 1.10}, cube_head{0.32, 0, 1.10};
  double min_range = 2.5, max_range = 6.5;
  int min_pixels = 10;
  double epipolar_tolerance = 3;
  double pixel_sigma = 0.1;  ///< centroid noise (px) for the covariance
  bool refine = true;        ///< model-based refinement of the Alg. 5.1 estimate
};

/// One cube seen in both images.
struct CubeObservation {
  bool head = false;
  cv::Point2d left, right;  ///< soft (coverage-weighted) silhouette centroids
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< cube centre estimate, master base frame
};

struct RobotDetection {
  double x = 0, y = 0, theta = 0;  ///< slave base_link in the master's base frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  double range = 0;
  std::vector<CubeObservation> cubes;  ///< left axle, right axle, head
};

/// @brief Alg. 5.1 lines 4-19 on three cube centres in the master's base frame: the axle
/// base (two axle cubes), left/right from the head point, position = axle centre minus the
/// axle-cube offset, theta from the slope m with the quadrant chosen by the head direction.
bool poseFromCubes(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& head,
                   const RobotDetectorConfig& cfg, double* x, double* y, double* theta);

class RobotDetector {
 public:
  /// @brief `base_T_camera`: mount of the left optical frame in the master's base frame.
  RobotDetector(RobotDetectorConfig cfg, const Eigen::Isometry3d& base_T_camera);

  /// @brief All slaves whose three cubes are seen in both images and within range. When one
  /// of the cubes is missing there is no detection for that slave (Alg. 5.1: capture again).
  std::vector<RobotDetection> detect(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                                     const StereoCamera& cam, std::string* why = nullptr) const;

  /// @brief Predicted soft centroids of the cube silhouettes (left, right image) for a slave
  /// pose; used by the refinement and the tests.
  void predictCentroids(double x, double y, double theta, const StereoCamera& cam,
                        std::vector<cv::Point2d>* left, std::vector<cv::Point2d>* right) const;

 private:
  RobotDetectorConfig cfg_;
  Eigen::Isometry3d base_T_camera_;
};

}  // namespace features
}  // namespace coop_mapping
