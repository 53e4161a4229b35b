// EKF-SLAM with 3D point landmarks (thesis appendix A) and a localization-only mode against a
// known feature map (thesis 3.5.2: slaves localize against the master's map). ROS-free.
//
// Storage: the covariance P (A.2.2) is kept in a capacity-sized matrix of which only the
// LOWER triangle of the active dim x dim block is authoritative. Every operation reads and
// writes that triangle, so P is symmetric by construction (the "symmetrisation" of the issue)
// and the cost stays what the structure allows:
//   predict (A.13-A.14)         O(n): only the robot rows/columns change;
//   update (A.15-A.23)          O(n^2) with a single symmetric rank-3 downdate
//                               P -= W W^T, W = P H^T L^-T (S = L L^T): the sparse H (A.17)
//                               makes P H^T an n x 3 product of two 3-column blocks;
//   augment (A.24-A.27)         O(n);  delete (A.28-A.29) O(n^2).
// Positive semi-definiteness: each update checks the Cholesky factor of S and the touched
// diagonal blocks; a failure is counted in health(), the observation is rejected or P is
// repaired (eigenvalue clipping of the symmetric P), never silently ignored.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "coop_mapping/slam/models.h"

namespace coop_mapping {
namespace slam {

/// One range/bearing/elevation measurement of a landmark (eq. A.10).
struct Observation {
  Eigen::Vector3d z = Eigen::Vector3d::Zero();  ///< range (m), bearing, elevation (rad)
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();  ///< noise (A.19); zero = config default
  uint8_t landmark_class = kClassUnknown;
  uint32_t landmark_id = 0;  ///< 0 = unknown, data association decides
  Eigen::Vector3d sensor_offset = Eigen::Vector3d::Zero();  ///< sensor origin in base frame
};

/// One landmark of the feature-based map (mean and marginal covariance in the map frame).
struct MapLandmark {
  uint32_t id = 0;
  uint8_t landmark_class = kClassUnknown;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  uint32_t times_observed = 0;
};

enum class Mode { kSlam, kLocalization };

struct EkfConfig {
  Mode mode = Mode::kSlam;
  double wheel_distance = 0.50;  ///< D of eq. A.4/A.8 (from the URDF)
  double sigma_v = 0.01;         ///< wheel speed noise (m/s), eq. A.8
  double sigma_range = 0.03;     ///< defaults of R_l (A.19) when an observation has none
  double sigma_bearing = 0.005;
  double sigma_elevation = 0.005;
  double min_range = 0.05;  ///< shorter (or non-finite) measurements are rejected
  double max_range = 30.0;
  double gate_chi2 = 11.345;          ///< association gate, chi-square 3 dof, 99 %
  double new_landmark_chi2 = 21.108;  ///< a new landmark needs d^2 > this to all (99.99 %)
  double ambiguity_margin = 4.0;  ///< 2nd-best d^2 - best d^2 below this inside the gate: ambiguous
  double id_outlier_chi2 = 25.902;  ///< matched by id but d^2 above this (99.999 %): rejected
  // Landmarks that keep failing to be re-observed (SLAM mode only): a landmark predicted inside
  // the sensor's field of view (|bearing| <= visible_bearing, |elevation| <= visible_elevation,
  // range <= visible_range) for a frame without being matched gets a miss; after max_misses
  // consecutive misses it is deleted unless it was observed keep_after_observations times.
  int max_misses = 6;  ///< 0 disables deletion by misses
  int keep_after_observations = 8;
  double visible_range = 6.0;
  double visible_bearing = 0.45;
  double visible_elevation = 0.35;
  /// Lower bound of the bearing noise (rad) of every observation, also one with its own
  /// covariance (0 = none). A frame's stamp is not exactly the pose it saw (a turning robot
  /// whose stereo pair was rendered at the driver's last integration step, up to 0.2 s
  /// before its stamp under load: bearing errors of 0.005-0.02 rad against a claimed 0.005),
  /// and far points' linearisation makes the heading falsely observable (EKF-SLAM
  /// inconsistency); without the floor such frames locked a wrong heading in (doc/slam.md).
  double min_sigma_bearing = 0.0;
};

/// Outcome of one observation in processObservations().
enum class ObsOutcome {
  kMatched,       ///< associated and used in an update
  kNewLandmark,   ///< augmented the state (A.24-A.27)
  kInvalid,       ///< NaN, range out of bounds, not a landmark class
  kNoMatch,       ///< outside every gate (localization mode) or between gate and new threshold
  kAmbiguous,     ///< two or more landmarks inside the gate and too close to decide
  kDuplicate,     ///< its landmark was already matched by another observation of the frame
  kUpdateFailed,  ///< innovation covariance not positive definite
};

struct ObsResult {
  ObsOutcome outcome = ObsOutcome::kInvalid;
  uint32_t landmark_id = 0;  ///< matched / created landmark id (0 when none)
  double mahalanobis2 = -1;  ///< d^2 of the chosen landmark (-1 when none)
  std::string reason;        ///< human-readable reason for a rejection
};

struct BatchResult {
  std::vector<ObsResult> results;  ///< one per input observation, same order
  int matched = 0, added = 0, rejected = 0, deleted = 0;
};

/// Health counters: the filter never diverges silently.
struct FilterHealth {
  uint64_t updates = 0;
  uint64_t innovation_not_pd = 0;   ///< Cholesky of S failed -> observation rejected
  uint64_t covariance_repairs = 0;  ///< P lost PSD -> repaired by eigenvalue clipping
  std::string last_error;
};

class EkfSlam {
 public:
  explicit EkfSlam(const EkfConfig& config = EkfConfig());

  /// @brief Filter initialisation (A.12): no landmarks, pose = start, P = P0 (default 0).
  void reset(const Eigen::Vector3d& start_pose,
             const Eigen::Matrix3d& P0 = Eigen::Matrix3d::Zero());

  const EkfConfig& config() const { return config_; }
  void setConfig(const EkfConfig& config) { config_ = config; }
  Mode mode() const { return config_.mode; }

  /// @brief Prediction eq. A.5, A.13, A.14 from an odometry increment (ds, dtheta) over dt
  /// seconds (Q of A.6-A.8 needs dt); touches only the robot rows/columns: O(n).
  void predict(double ds, double dtheta, double dt);

  /// @brief Data association + sequential 3D updates (A.15-A.23) + augmentation (A.24-A.27)
  /// + deletion of landmarks that keep failing to be re-observed, for one sensor frame.
  BatchResult processObservations(const std::vector<Observation>& observations);

  /// @brief Joint 3D update (A.15-A.23) of landmark at state index `index` with observation
  /// `obs`; when S is not positive definite this is counted, P is checked and repaired and
  /// the update retried once; returns false when it still fails (observation dropped).
  bool update(size_t index, const Observation& obs, double* mahalanobis2 = nullptr);

  /// @brief Augments the state with a new landmark (A.24-A.27); returns its index.
  size_t addLandmark(const Observation& obs, uint32_t id = 0);

  /// @brief Removes landmark `index` from state and covariance (A.28-A.29).
  void deleteLandmark(size_t index);

  /// @brief Localization mode: the known map (landmarks stay fixed, used with their
  /// covariance in S; no augmentation, no deletion). The pose estimate is kept.
  void setKnownMap(const std::vector<MapLandmark>& map);

  /// @brief SLAM mode: replaces the landmark state with `map` (block-diagonal covariance,
  /// no robot-landmark correlation), keeping the current robot estimate.
  void loadMapIntoState(const std::vector<MapLandmark>& map);

  /// @brief Robot pose estimate (x, y, theta).
  Eigen::Vector3d pose() const { return x_.head<3>(); }
  /// @brief Robot pose covariance P_vv.
  Eigen::Matrix3d poseCovariance() const;
  /// @brief Overwrites the robot pose (and optionally its covariance), e.g. re-initialisation.
  void setPose(const Eigen::Vector3d& pose, const Eigen::Matrix3d* cov = nullptr);

  /// @brief Number of landmarks in the map (state in SLAM mode, known map in localization).
  size_t numLandmarks() const;
  /// @brief The feature-based map (means, marginal covariances, ids, classes).
  std::vector<MapLandmark> landmarks() const;
  /// @brief Landmark `index` of landmarks().
  MapLandmark landmark(size_t index) const;
  /// @brief Index of the landmark with id, or -1.
  long indexOfId(uint32_t id) const;

  /// @brief Full symmetric covariance of the state (copy, O(n^2)); for tests and diagnostics.
  Eigen::MatrixXd covariance() const;
  /// @brief State vector (robot + landmarks).
  Eigen::VectorXd state() const { return x_.head(dim_); }
  size_t stateDim() const { return dim_; }

  /// @brief Checks P for positive semi-definiteness (LDLT); with repair, clips negative
  /// eigenvalues. Returns true when P was PSD.
  bool checkCovariance(bool repair = true);

  const FilterHealth& health() const { return health_; }

  /// @brief Squared Mahalanobis distance of obs to landmark `index` (map index); sets the
  /// innovation when given. Returns -1 when S is not positive definite.
  double mahalanobis2(size_t index, const Observation& obs,
                      Eigen::Vector3d* innovation = nullptr) const;

 private:
  struct LandmarkMeta {
    uint32_t id;
    uint8_t cls;
    uint32_t times_observed;
    int misses;
  };
  Eigen::Matrix3d noiseOf(const Observation& obs) const;
  Eigen::Vector3d landmarkMean(size_t index) const;
  /// Robot column block of the full P (dim x 3).
  Eigen::MatrixX3d robotColumns() const;
  void ensureCapacity(size_t dim);
  void rebuildIdIndex();
  bool updateLocalization(size_t index, const Observation& obs, double* d2);
  /// Shared by both updates: predicted observation of `landmark`, Jacobians and innovation
  /// (bearing wrapped); false (counted in health) for a degenerate geometry.
  bool innovationOf(const Eigen::Vector3d& landmark, const Observation& obs, Eigen::Matrix3d* Hv,
                    Eigen::Matrix3d* Hf, Eigen::Vector3d* nu);
  enum class Factor { kOk, kRetry, kFail };
  /// Symmetrises S and factors it; on failure counts it, repairs P once (kRetry: call the
  /// update again) or gives up (kFail).
  Factor factorInnovation(Eigen::Matrix3d* S, Eigen::LLT<Eigen::Matrix3d>* llt);
  void repairCovariance();
  void countMisses(const std::vector<bool>& matched_this_frame,
                   const std::vector<Eigen::Vector3d>& offsets, BatchResult* out);
  // Steps of processObservations() (ekf_slam.cpp): d^2 with the once-per-frame repair,
  // association by id and by nearest neighbour, the sequential updates.
  struct Frame;
  double associationD2(size_t k, const Observation& o, Frame* f);
  void associateById(size_t i, size_t idx, const Observation& o, Frame* f, ObsResult* r);
  void associateNearest(size_t i, const Observation& o, Frame* f, ObsResult* r);
  void applyMatches(const std::vector<Observation>& observations, Frame* f, BatchResult* out);

  EkfConfig config_;
  Eigen::VectorXd x_;  ///< capacity-sized state
  Eigen::MatrixXd P_;  ///< capacity-sized, lower triangle of the active block is valid
  size_t dim_ = 3;
  std::vector<LandmarkMeta> meta_;  ///< SLAM: per state landmark
  std::vector<MapLandmark> known_;  ///< localization: known map
  std::unordered_map<uint32_t, size_t> id_index_;
  uint32_t next_id_ = 1;
  FilterHealth health_;
  bool retrying_ = false;
};

/// @brief Normalised estimation error squared of the pose (3 dof), for consistency tests.
double poseNees(const Eigen::Vector3d& truth, const Eigen::Vector3d& estimate,
                const Eigen::Matrix3d& covariance);

}  // namespace slam
}  // namespace coop_mapping
