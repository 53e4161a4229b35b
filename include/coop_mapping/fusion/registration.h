// Scan registration against the global map (beyond the thesis: 6.5.4 and 8.2 leave it out of
// scope; we refine each new scan with PCL's Generalized-ICP before it is fused). PCL stays in
// the .cpp (pimpl) so this header is cheap to include.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace coop_mapping {
namespace fusion {

enum class RegistrationMethod { kGicp, kPointToPlane, kPointToPoint };
/// @brief "gicp", "point_to_plane" or "point_to_point"; nullopt for anything else.
std::optional<RegistrationMethod> parseRegistrationMethod(const std::string& s);
const char* registrationMethodName(RegistrationMethod m);

struct RegistrationOptions {
  /// Generalized-ICP (default), point-to-plane or point-to-point ICP.
  RegistrationMethod method = RegistrationMethod::kGicp;
  /// Source/target are voxel-downsampled with these leaves (coarse pass, fine pass).
  double coarse_voxel = 0.16;
  double fine_voxel = 0.08;
  /// Correspondence distance of the coarse and fine passes (metres).
  double coarse_max_correspondence = 0.5;
  double fine_max_correspondence = 0.15;
  /// Iteration bounds of each pass.
  int coarse_max_iterations = 20;
  int fine_max_iterations = 30;
  /// Target points farther than this from the source's bounding box are not used.
  double target_margin = 1.0;
  /// A result is accepted only if it moves the sensor origin at most max_translation and
  /// turns it at most max_rotation_rad ...
  double max_translation = 0.5;
  double max_rotation_rad = 0.2;
  /// ... with at least this fraction of source points having a target point within
  /// fine_max_correspondence after alignment ...
  double min_overlap = 0.2;
  /// ... and at least this many downsampled source and target points ...
  int min_points = 100;
  /// ... and only when the overlap constrains every direction: the smallest eigenvalue of the
  /// mean n n^T of the matched target normals (0..1/3) must reach this, so a scan in a
  /// featureless corridor is not slid along it (point-to-plane observability).
  double min_observability = 0.01;
  /// ... and only when the alignment fits clearly better than the scan's own pose: the mean
  /// truncated squared distance (to fine_max_correspondence) to the target, over the source
  /// points within it before or after, must drop by at least this fraction. A scan placed right
  /// gains nothing from a slide along a corridor or a room's repeating structure, so it keeps its
  /// pose (a willow crop: 0.40 m "corrections" at overlap 0.24 put the model error at 8 cm).
  double min_improvement = 0.2;
};

struct RegistrationResult {
  bool accepted = false;
  /// Correction applied on the left of the map-frame source: p' = correction * p.
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  double origin_shift = 0.0;   ///< displacement of the sensor origin by the correction (m)
  double rotation = 0.0;       ///< rotation angle of the correction (rad)
  double overlap = 0.0;        ///< fraction of source points with a close target point
  double rmse = 0.0;           ///< RMS distance of those inlier correspondences (m)
  double observability = 0.0;  ///< smallest eigenvalue of the mean n n^T of matched normals
  double fit_before = 0.0;     ///< mean truncated squared distance at the scan's pose (m^2)
  double fit_after = 0.0;      ///< the same after the correction (m^2)
  int iterations = 0;
  std::string message;  ///< why a result was rejected
};

/// Registers map-frame scans against a target cloud (the global map).
class ScanRegistration {
 public:
  explicit ScanRegistration(const RegistrationOptions& options = {});
  ~ScanRegistration();
  ScanRegistration(const ScanRegistration&) = delete;
  ScanRegistration& operator=(const ScanRegistration&) = delete;

  const RegistrationOptions& options() const;

  /// @brief Aligns `source` (map frame, initial guess already applied) to `target` (map
  /// frame). Bounded iterations; the correction is returned only if the checks above pass.
  /// `sensor_origin` (map frame) is the point whose displacement is bounded.
  RegistrationResult align(const std::vector<Eigen::Vector3f>& source,
                           const std::vector<Eigen::Vector3f>& target,
                           const Eigen::Vector3d& sensor_origin = Eigen::Vector3d::Zero()) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fusion
}  // namespace coop_mapping
