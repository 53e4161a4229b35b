#include "coop_mapping/features/types.h"

#include <cmath>
#include <sstream>

namespace coop_mapping {
namespace features {

std::optional<Segmentation> parseSegmentation(const std::string& s) {
  if (s == "region_growing") return Segmentation::kRegionGrowing;
  if (s == "mean_shift") return Segmentation::kMeanShift;
  return std::nullopt;
}

std::optional<FrameLines> parseFrameLines(const std::string& s) {
  if (s == "coverage") return FrameLines::kCoverage;
  if (s == "hough") return FrameLines::kHough;
  return std::nullopt;
}

const char* segmentationName(Segmentation s) {
  return s == Segmentation::kMeanShift ? "mean_shift" : "region_growing";
}

const char* frameLinesName(FrameLines f) { return f == FrameLines::kHough ? "hough" : "coverage"; }

const char* className(FeatureClass c) {
  switch (c) {
    case FeatureClass::DOOR:
      return "door";
    case FeatureClass::EXTINGUISHER:
      return "extinguisher";
    case FeatureClass::DOOR_CORNER:
      return "door_corner";
    default:
      return "unknown";
  }
}

const char* rejectionName(Rejection r) {
  switch (r) {
    case Rejection::NONE:
      return "none";
    case Rejection::NO_CORRESPONDENCE:
      return "no_correspondence";
    case Rejection::PIXEL_RATIO:
      return "pixel_ratio";
    case Rejection::NOT_VISIBLE_ENOUGH:
      return "not_visible_enough";
    case Rejection::WRONG_SIZE:
      return "wrong_size";
    case Rejection::NO_FRAME:
      return "no_frame";
    case Rejection::NO_KNOB:
      return "no_knob";
    case Rejection::NOT_CYLINDER:
      return "not_cylinder";
    case Rejection::FILL_RATIO:
      return "fill_ratio";
    case Rejection::OUT_OF_RANGE:
      return "out_of_range";
  }
  return "?";
}

FeatureConfig FeatureConfig::defaults() {
  FeatureConfig c;
  ClassPrior door;
  door.cls = FeatureClass::DOOR;
  door.name = "door";
  door.colour = {108, 200, 150, 12, 90, 125};  // blue (OpenCV hue 108 = 216 deg)
  door.width = 1.0;
  door.height = 2.0;
  door.size_tolerance = 0.2;
  door.min_fill_ratio = 0.8;
  door.needs_frame = true;
  door.needs_knob = false;   // at 8 m a knob is a few pixels: optional by default
  door.recess_depth = 0.04;  // leaf 4 cm behind the wall face (the worlds' doors)
  ClassPrior ext;
  ext.cls = FeatureClass::EXTINGUISHER;
  ext.name = "extinguisher";
  ext.colour = {0, 200, 150, 10, 90, 125};  // red
  ext.width = 0.15;
  ext.height = 0.40;
  ext.size_tolerance = 0.25;
  ext.min_fill_ratio = 0.6;
  ext.needs_cylinder = true;
  c.classes = {door, ext};
  return c;
}

bool StereoCamera::fromProjection(const double* pl, const double* pr, int width, int height,
                                  StereoCamera* out, std::string* error) {
  std::ostringstream why;
  if (!(pl[0] > 0) || !(pl[5] > 0)) {
    why << "left P has no focal length (P[0]=" << pl[0] << ", P[5]=" << pl[5] << ")";
  } else if (std::fabs(pr[0] - pl[0]) > 1e-6 * pl[0] || std::fabs(pr[2] - pl[2]) > 1e-3 ||
             std::fabs(pr[6] - pl[6]) > 1e-3) {
    why << "left and right P differ in f or principal point: not a rectified pair";
  } else if (!(pr[3] < 0)) {
    why << "right P[3] (Tx = -f*B) must be negative, got " << pr[3];
  } else if (width <= 0 || height <= 0) {
    why << "image size " << width << "x" << height;
  }
  if (!why.str().empty()) {
    if (error) *error = why.str();
    return false;
  }
  out->fx = pl[0];
  out->fy = pl[5];
  out->cx = pl[2];
  out->cy = pl[6];
  out->baseline = -(pr[3] - pl[3]) / pr[0];
  out->width = width;
  out->height = height;
  return true;
}

Eigen::Vector3d StereoCamera::triangulate(double u, double v, double d) const {
  const double z = depth(d);
  return Eigen::Vector3d((u - cx) * z / fx, (v - cy) * z / fy, z);
}

Eigen::Matrix3d StereoCamera::covariance(double u, double v, double d, double sigma_px,
                                         double sigma_d) const {
  const double z = depth(d);
  Eigen::Matrix3d J;
  J << z / fx, 0, -(u - cx) * z / (fx * d), 0, z / fy, -(v - cy) * z / (fy * d), 0, 0, -z / d;
  const Eigen::Vector3d s(sigma_px * sigma_px, sigma_px * sigma_px, sigma_d * sigma_d);
  return J * s.asDiagonal() * J.transpose();
}

Eigen::Vector3d StereoCamera::project(const Eigen::Vector3d& p) const {
  return Eigen::Vector3d(fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy, fx * baseline / p.z());
}

}  // namespace features
}  // namespace coop_mapping
