// The Sojka gradient-based corner detector (thesis 6.4.3, [Sojka 03]), run only inside a
// region of interest of a classified feature.
//
// For a candidate pixel Q, every point X of the neighbourhood Omega(Q) gets the probability
// P_sg(X) that X lies on the straight segment through Q of the isoline of brightness: the
// isoline b(Q) must pass near X (distance (b(X) - b(Q)) / |g(X)| along the gradient) and its
// tangent at X must pass near Q (distance n(X).(X - Q)); both are Gaussian likelihoods whose
// spread grows with the distance |X - Q| (the direction of a noisy gradient is uncertain).
// With weights w(X) = P_sg(X) |g(X)| w_r(|X - Q|), the weighted mean mu and variance
// sigma_phi^2 of the gradient directions phi(X) give the corner angle (a straight edge has
// sigma_phi = 0; two arms of an angle alpha have sigma_phi = (pi - alpha) / 2).
//   corner response  Corr(Q) = |g(Q)| sigma_phi^2(Q)          (angle and contrast)
//   apparency        A(Q)    = sum_X P_sg(X) |g(X)| w_r(X)    (relevant area x gradient)
// Q is a corner when A(Q) exceeds the apparency threshold, the angle differs from pi by more
// than `min_angle_dev` and by more than three times the expected precision of the angle
// measurement (from the gradient noise), and Corr(Q) is a local maximum. The location is
// refined to subpixel by a quadratic fit of Corr around the maximum.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace coop_mapping {
namespace features {

struct SojkaParams {
  int radius = 5;               ///< radius of Omega(Q) (px)
  double smoothing = 1.0;       ///< Gaussian sigma applied before the gradient
  double min_gradient = 20;     ///< |g| of candidates (grey levels per pixel)
  double min_apparency = 40;    ///< apparency threshold
  double min_angle_dev = 0.35;  ///< min |pi - alpha| (rad)
  double noise = 2.0;           ///< brightness noise (grey levels) for the angle precision
  int candidate_window = 0;     ///< > 0: candidates only within this many px of the ROI centre
};

struct SojkaCorner {
  cv::Point2d position;  ///< full-image pixel coordinates (subpixel)
  double response = 0;   ///< Corr(Q)
  double apparency = 0;  ///< A(Q)
  double angle = 0;      ///< estimated corner angle alpha (rad)
  double direction = 0;  ///< mean gradient direction mu (rad)
};

/// @brief Sojka corners (6.4.3) inside `roi` of a grey image (CV_8U), strongest first.
std::vector<SojkaCorner> detectSojkaCorners(const cv::Mat& gray, const cv::Rect& roi,
                                            const SojkaParams& params);

}  // namespace features
}  // namespace coop_mapping
