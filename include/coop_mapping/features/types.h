// Plain data types of the stereo feature extractor (thesis 6.2-6.4, 5.3.1). ROS-free:
// OpenCV types in, these structs out. Units SI, image coordinates in pixels with the
// origin at the centre of the top-left pixel (OpenCV convention).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace coop_mapping {
namespace features {

/// Landmark classes (same numbers as LandmarkObservation.CLASS_*).
enum class FeatureClass : uint8_t { UNKNOWN = 0, DOOR = 1, EXTINGUISHER = 2, DOOR_CORNER = 3 };

/// @brief Human-readable name of a class ("door", "extinguisher", ...).
const char* className(FeatureClass c);

/// Reference colour (H_r, S_r, V_r) of a class with its tolerances (6.4.2, O1). OpenCV 8-bit
/// HSV scale: h in [0, 180), s and v in [0, 255]. Hue distance is circular.
struct HsvReference {
  double h = 0, s = 255, v = 255;
  double tol_h = 10, tol_s = 80, tol_v = 200;
};

/// Prior knowledge of one class (6.4.1, Fig. 6.13/6.14).
struct ClassPrior {
  FeatureClass cls = FeatureClass::UNKNOWN;
  std::string name;
  HsvReference colour;
  double width = 1.0;           ///< expected physical width (m)
  double height = 2.0;          ///< expected physical height (m)
  double size_tolerance = 0.2;  ///< accepted relative deviation of an unclipped dimension
  double min_fill_ratio = 0.6;  ///< pixels / bounding-box area (stage 3)
  bool needs_frame = false;     ///< door: left, right and top frame lines
  bool needs_knob = false;      ///< door: a knob-sized hole in the region
  bool needs_cylinder = false;  ///< extinguisher: upright cylinder fit
  /// Doors: depth (m) of the leaf behind the wall face (the frame is flush with the wall).
  /// The DOOR_CORNER landmark is the leaf's upper corner; where the opening's edge on the
  /// wall face hides the leaf's edge, leafCorner() moves the corner seen back by this much.
  double recess_depth = 0.0;
};

/// Segmentation method of stage 2: region growing (6.2, the thesis' choice) or mean shift
/// (6.3, the alternative of the 7.2 comparison); "region_growing" / "mean_shift" as options.
enum class Segmentation { kRegionGrowing, kMeanShift };
/// Border lines of stage 3: "coverage" (edge pixels counted along each candidate line next to
/// the region border) or "hough" (Hough transform of the same edge strip, the line-based
/// alternative of the 7.2 comparison).
enum class FrameLines { kCoverage, kHough };

/// @brief The option strings of the parameters / command lines, parsed once at the boundary;
/// nullopt for any other string.
std::optional<Segmentation> parseSegmentation(const std::string& s);
std::optional<FrameLines> parseFrameLines(const std::string& s);
const char* segmentationName(Segmentation s);
const char* frameLinesName(FrameLines f);

/// Parameters of every stage; defaults are the values of config/stereo_features.yaml.
struct FeatureConfig {
  Segmentation segmentation = Segmentation::kRegionGrowing;
  double meanshift_spatial_radius = 8;  ///< pyrMeanShiftFiltering sp (px)
  double meanshift_colour_radius = 16;  ///< pyrMeanShiftFiltering sr (L*u*v* units)
  // Stage 1: pre-processing.
  double canny_low = 40, canny_high = 120;
  // Stage 2: region growing (Alg. 6.1) and post-processing.
  double grow_epsilon = 40;         ///< max HSV distance between neighbouring pixels
  int min_region_pixels = 60;       ///< smaller regions are merged or rejected (6.2.2 step 3)
  int merge_gap = 3;                ///< same-class regions closer than this (px) are merged
  double reflection_gradient = 30;  ///< gradient (grey levels/px) below which a gap is a reflection
  double reflection_margin = 0.25;  ///< bbox growth (fraction) searched for reflection gaps
  // Stage 3: feature detection.
  double frame_search = 6;  ///< px searched beyond the region border for frame lines
  FrameLines frame_lines = FrameLines::kCoverage;  ///< border lines of stage 3
  double frame_min_coverage = 0.6;                 ///< edge pixels along a frame line / line length
  double frame_outer_min_step =
      4;  ///< grey-level step of the frame's outer edge (light frame on a light wall)
  double cylinder_min_score = 0.7;  ///< fraction of rows with the median width (+-20%)
  // Stage 4: classification.
  double epipolar_tolerance = 3;       ///< max row difference of matched centroids (px)
  double min_pixel_ratio = 0.6;        ///< min(nL, nR) / max(nL, nR) (Fig. 6.15b, step 2)
  double min_visible_fraction = 0.75;  ///< "three quarters visible in both images"
  double min_range = 0.5, max_range = 12.0;
  double visibility_reference_range = 2.0;  ///< vis_j = 1 at and below this range (eq. 4.3)
  // Point features (6.4.3).
  bool detect_corners = true;
  int corner_roi = 14;           ///< half size of the corner search window (px)
  double disparity_sigma = 0.3;  ///< disparity noise (px): covariance and size tests
  double pixel_sigma = 0.3;      ///< image-coordinate noise (px) for the covariance
  // Sojka detector (6.4.3).
  int sojka_radius = 5;
  double sojka_min_gradient = 20;
  double sojka_min_apparency = 40;
  double sojka_min_angle_dev = 0.35;  ///< min deviation of the corner angle from pi (rad)
  // Classes.
  std::vector<ClassPrior> classes;

  /// @brief The built-in defaults: blue door 1 x 2 m with frame (and optional knob), red
  /// extinguisher 0.15 x 0.40 m cylinder.
  static FeatureConfig defaults();
};

/// Stereo camera of a rectified pair (from the camera_info P matrices).
struct StereoCamera {
  double fx = 500, fy = 500, cx = 319.5, cy = 239.5;
  double baseline = 0.12;  ///< m; right P: Tx = -fx * baseline
  int width = 640, height = 480;

  /// @brief Camera from the row-major 3x4 projection matrices of the left and right
  /// camera_info; returns false (and a reason) when they do not describe a rectified pair.
  static bool fromProjection(const double* p_left, const double* p_right, int width, int height,
                             StereoCamera* out, std::string* error);
  /// @brief Depth of a disparity (Z = f B / d).
  double depth(double disparity) const { return fx * baseline / disparity; }
  /// @brief 3D point in the left optical frame of pixel (u, v) with disparity d.
  Eigen::Vector3d triangulate(double u, double v, double d) const;
  /// @brief Covariance of triangulate() for pixel noise sigma_px and disparity noise sigma_d.
  Eigen::Matrix3d covariance(double u, double v, double d, double sigma_px, double sigma_d) const;
  /// @brief Pixel (u, v) and disparity of a 3D point in the left optical frame.
  Eigen::Vector3d project(const Eigen::Vector3d& p) const;
};

/// A connected region of one class colour (output of stage 2).
struct Region {
  int class_index = -1;  ///< index into FeatureConfig::classes
  cv::Rect bbox;
  int pixels = 0;             ///< colour pixels of the region
  int reflection_pixels = 0;  ///< pixels added by the reflection elimination
  cv::Point2d centroid;
  std::vector<cv::Point> points;  ///< all pixels (colour + reflection)
  double fill_ratio() const {
    return bbox.area() > 0 ? static_cast<double>(pixels + reflection_pixels) / bbox.area() : 0;
  }
  double aspect() const { return bbox.height > 0 ? double(bbox.width) / bbox.height : 0; }
};

/// A frame line found next to a region in the edge image (stage 3).
struct FrameLine {
  bool found = false;
  double position = 0;  ///< x (vertical line) or y (horizontal line), subpixel
  double coverage = 0;  ///< fraction of the line supported by edge pixels
  bool outer = false;   ///< a parallel outer edge (frame / wall) was found as well
  double outer_position = 0;
  /// Horizontal lines (top, bottom) may be slanted (a door on a side wall seen obliquely;
  /// verticals stay vertical for the level camera): y(x) = position + slope * (x - ref).
  double slope = 0, ref = 0;
  double at(double x) const { return position + slope * (x - ref); }
};

/// A feature hypothesis of one image (stage 3 output).
struct Hypothesis {
  Region region;       ///< statistics of the region (bbox, counts, centroid); `points` stays empty
  int edge_plane = 3;  ///< image plane with the best border contrast (0-2 B,G,R; 3 grey)
  FrameLine left, right, top, bottom;
  bool has_knob = false;  ///< a knob-sized hole (looked for only when the class needs_knob)
  double fill = 0;        ///< fill ratio with the region's enclosed holes (noise, knob) counted in
  double cylinder_score = 0;
  bool clipped_left = false, clipped_right = false, clipped_top = false,
       clipped_bottom = false;  ///< the region touches the image border
  /// @brief Subpixel left/right/top/bottom borders (frame lines where found, else bbox).
  double x0() const { return left.found ? left.position : region.bbox.x - 0.5; }
  double x1() const {
    return right.found ? right.position : region.bbox.x + region.bbox.width - 0.5;
  }
  /// @brief Top / bottom border at column x (frame line where found, else the bbox).
  double topAt(double x) const { return top.found ? top.at(x) : region.bbox.y - 0.5; }
  double bottomAt(double x) const {
    return bottom.found ? bottom.at(x) : region.bbox.y + region.bbox.height - 0.5;
  }
  double y0() const { return topAt(0.5 * (x0() + x1())); }
  double y1() const { return bottomAt(0.5 * (x0() + x1())); }
};

/// One upper door corner (6.4.3), in the left image, with its stereo match and 3D point.
struct Corner {
  cv::Point2d left, right;
  double disparity = 0;
  double response = 0;
  /// The landmark: the door leaf's upper corner (left optical frame), a fixed 3D point
  /// whatever the view (leafCorner(): the seen corner with the recess model applied).
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  /// The corner the images show, triangulated as it is (before the recess model): on the
  /// side where the opening's edge hides the leaf's edge it lies on that edge, in front of
  /// the leaf, and moves with the view point; diagnostics only.
  Eigen::Vector3d seen = Eigen::Vector3d::Zero();
};

/// Why a hypothesis was not classified (Fig. 6.15b), for the debug output and tests.
enum class Rejection {
  NONE = 0,
  NO_CORRESPONDENCE,
  PIXEL_RATIO,
  NOT_VISIBLE_ENOUGH,
  WRONG_SIZE,
  NO_FRAME,
  NO_KNOB,
  NOT_CYLINDER,
  FILL_RATIO,
  OUT_OF_RANGE
};
/// @brief Name of a rejection reason.
const char* rejectionName(Rejection r);

/// A classified stereo feature (stage 4 output) = one landmark observation.
struct StereoFeature {
  FeatureClass cls = FeatureClass::UNKNOWN;
  int class_index = -1;
  Hypothesis left, right;
  double disparity = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< centre, left optical frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double width = 0, height = 0;  ///< physical size of the visible part (m)
  double visible_fraction = 1;   ///< min over both images and both dimensions
  double visibility = 0;         ///< vis_j of eq. 4.3
  std::vector<Corner> corners;   ///< door: upper-left, upper-right (when found)
};

/// A hypothesis that stage 4 rejected, with the reason.
struct RejectedFeature {
  int class_index = -1;
  cv::Rect bbox;
  Rejection reason = Rejection::NONE;
  double width = 0, height = 0;
};

/// Everything one stereo pair produced.
struct ExtractionResult {
  std::vector<StereoFeature> features;
  std::vector<RejectedFeature> rejected;
  std::vector<Hypothesis> left_hypotheses, right_hypotheses;
};

}  // namespace features
}  // namespace coop_mapping
