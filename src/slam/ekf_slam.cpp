#include "coop_mapping/slam/ekf_slam.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace coop_mapping {
namespace slam {
namespace {

constexpr size_t kRobotDim = 3;

inline size_t offsetOf(size_t index) { return kRobotDim + 3 * index; }

// Minimum eigenvalue test of a (small) symmetric block, tolerant to round-off.
bool blockIsPsd(const Eigen::Matrix3d& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(m, Eigen::EigenvaluesOnly);
  const double scale = std::max(1e-12, es.eigenvalues().cwiseAbs().maxCoeff());
  return es.eigenvalues().minCoeff() >= -1e-9 * scale;
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

bool validNoise(const Eigen::Matrix3d& R) {
  if (!R.allFinite() || (R - R.transpose()).cwiseAbs().maxCoeff() > 1e-9 * R.cwiseAbs().maxCoeff())
    return false;
  Eigen::LLT<Eigen::Matrix3d> llt(R);
  return llt.info() == Eigen::Success;
}

}  // namespace

EkfSlam::EkfSlam(const EkfConfig& config) : config_(config) { reset(Eigen::Vector3d::Zero()); }

void EkfSlam::reset(const Eigen::Vector3d& start_pose, const Eigen::Matrix3d& P0) {
  dim_ = kRobotDim;
  x_ = Eigen::VectorXd::Zero(64);
  P_ = Eigen::MatrixXd::Zero(64, 64);
  x_.head<3>() = start_pose;
  x_(2) = wrapAngle(x_(2));
  P_.topLeftCorner<3, 3>() = 0.5 * (P0 + P0.transpose());
  meta_.clear();
  id_index_.clear();
  next_id_ = 1;
  if (config_.mode == Mode::kSlam)
    known_.clear();
  else
    rebuildIdIndex();
  health_ = FilterHealth();
}

Eigen::Matrix3d EkfSlam::poseCovariance() const {
  return P_.topLeftCorner<3, 3>().selfadjointView<Eigen::Lower>();
}

void EkfSlam::setPose(const Eigen::Vector3d& pose, const Eigen::Matrix3d* cov) {
  x_.head<3>() = pose;
  x_(2) = wrapAngle(x_(2));
  if (cov) {
    // The robot-landmark correlation no longer holds for an externally set pose.
    P_.topLeftCorner<3, 3>() = 0.5 * (*cov + cov->transpose());
    if (dim_ > kRobotDim) P_.block(kRobotDim, 0, dim_ - kRobotDim, 3).setZero();
  }
}

size_t EkfSlam::numLandmarks() const {
  return config_.mode == Mode::kSlam ? meta_.size() : known_.size();
}

Eigen::Vector3d EkfSlam::landmarkMean(size_t index) const {
  if (config_.mode == Mode::kSlam) return x_.segment<3>(offsetOf(index));
  return known_[index].position;
}

MapLandmark EkfSlam::landmark(size_t index) const {
  if (config_.mode != Mode::kSlam) return known_[index];
  MapLandmark l;
  const size_t li = offsetOf(index);
  l.id = meta_[index].id;
  l.landmark_class = meta_[index].cls;
  l.position = x_.segment<3>(li);
  l.covariance = P_.block<3, 3>(li, li).selfadjointView<Eigen::Lower>();
  l.times_observed = meta_[index].times_observed;
  return l;
}

std::vector<MapLandmark> EkfSlam::landmarks() const {
  std::vector<MapLandmark> out;
  out.reserve(numLandmarks());
  for (size_t i = 0; i < numLandmarks(); ++i) out.push_back(landmark(i));
  return out;
}

long EkfSlam::indexOfId(uint32_t id) const {
  const auto it = id_index_.find(id);
  return it == id_index_.end() ? -1 : static_cast<long>(it->second);
}

Eigen::MatrixXd EkfSlam::covariance() const {
  return P_.topLeftCorner(dim_, dim_).selfadjointView<Eigen::Lower>();
}

Eigen::MatrixX3d EkfSlam::robotColumns() const {
  Eigen::MatrixX3d c(dim_, 3);
  c.topRows<3>() = poseCovariance();
  if (dim_ > kRobotDim)
    c.bottomRows(dim_ - kRobotDim) = P_.block(kRobotDim, 0, dim_ - kRobotDim, 3);
  return c;
}

void EkfSlam::ensureCapacity(size_t dim) {
  if (static_cast<size_t>(P_.rows()) >= dim) return;
  const size_t cap = std::max<size_t>({dim, 2 * static_cast<size_t>(P_.rows()), 64});
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(cap, cap);
  P.topLeftCorner(dim_, dim_) = P_.topLeftCorner(dim_, dim_);
  P_.swap(P);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(cap);
  x.head(dim_) = x_.head(dim_);
  x_.swap(x);
}

void EkfSlam::rebuildIdIndex() {
  id_index_.clear();
  uint32_t max_id = 0;
  if (config_.mode == Mode::kSlam) {
    for (size_t i = 0; i < meta_.size(); ++i) {
      id_index_[meta_[i].id] = i;
      max_id = std::max(max_id, meta_[i].id);
    }
  } else {
    for (size_t i = 0; i < known_.size(); ++i) {
      id_index_[known_[i].id] = i;
      max_id = std::max(max_id, known_[i].id);
    }
  }
  next_id_ = std::max(next_id_, max_id + 1);
}

Eigen::Matrix3d EkfSlam::noiseOf(const Observation& obs) const {
  Eigen::Matrix3d R;
  if (obs.R.allFinite() && obs.R != Eigen::Matrix3d::Zero()) {
    R = 0.5 * (obs.R + obs.R.transpose());
  } else {
    // eq. A.19
    R = Eigen::Vector3d(config_.sigma_range * config_.sigma_range,
                        config_.sigma_bearing * config_.sigma_bearing,
                        config_.sigma_elevation * config_.sigma_elevation)
            .asDiagonal();
  }
  // Noise floor on the bearing: raising a diagonal entry keeps R symmetric positive definite.
  const double fb = config_.min_sigma_bearing * config_.min_sigma_bearing;
  if (R(1, 1) < fb) R(1, 1) = fb;
  return R;
}

// ---------------------------------------------------------------------------------------
// Prediction, eq. A.5 / A.13 / A.14: only the robot rows and columns change.
// ---------------------------------------------------------------------------------------
void EkfSlam::predict(double ds, double dtheta, double dt) {
  if (!std::isfinite(ds) || !std::isfinite(dtheta) || !std::isfinite(dt)) {
    health_.last_error = "predict: non-finite odometry increment ignored";
    return;
  }
  const Eigen::Vector3d pose = x_.head<3>();
  Eigen::Matrix3d F;
  x_.head<3>() = motionModel(pose, ds, dtheta, &F);
  const Eigen::Matrix3d Q =
      processNoise(pose, ds, dtheta, dt, config_.sigma_v, config_.wheel_distance);
  const Eigen::Matrix3d Pvv = poseCovariance();
  P_.topLeftCorner<3, 3>() = F * Pvv * F.transpose() + Q;
  if (dim_ > kRobotDim) {
    // P_fv <- P_fv F^T. F = [I2 | f; 0 0 1]: column 0 += F02 * column 2, column 1 += F12 * col 2.
    auto Pfv = P_.block(kRobotDim, 0, dim_ - kRobotDim, 3);
    Pfv.col(0) += F(0, 2) * Pfv.col(2);
    Pfv.col(1) += F(1, 2) * Pfv.col(2);
  }
}

// ---------------------------------------------------------------------------------------
// Innovation and Mahalanobis distance (A.15, A.16, A.18).
// ---------------------------------------------------------------------------------------
double EkfSlam::mahalanobis2(size_t index, const Observation& obs,
                             Eigen::Vector3d* innovation) const {
  const Eigen::Vector3d pose = x_.head<3>();
  const Eigen::Vector3d f = landmarkMean(index);
  Eigen::Matrix3d Hv, Hf;
  const Eigen::Vector3d zhat = observe(pose, f, obs.sensor_offset, &Hv, &Hf);
  if (!zhat.allFinite() || !Hv.allFinite() || !Hf.allFinite()) return -1;
  Eigen::Vector3d nu = obs.z - zhat;
  nu(1) = wrapAngle(nu(1));
  const Eigen::Matrix3d Pvv = poseCovariance();
  Eigen::Matrix3d S;
  if (config_.mode == Mode::kSlam) {
    const size_t li = offsetOf(index);
    const Eigen::Matrix3d Pfv = P_.block<3, 3>(li, 0);
    const Eigen::Matrix3d Pff = P_.block<3, 3>(li, li).selfadjointView<Eigen::Lower>();
    const Eigen::Matrix3d cross = Hf * Pfv * Hv.transpose();
    // eq. A.18 (the "2 H_v P_vf H_f^T" of the thesis is the symmetric sum of the two terms)
    S = Hv * Pvv * Hv.transpose() + cross + cross.transpose() + Hf * Pff * Hf.transpose();
  } else {
    S = Hv * Pvv * Hv.transpose() + Hf * known_[index].covariance * Hf.transpose();
  }
  S += noiseOf(obs);
  Eigen::LLT<Eigen::Matrix3d> llt(0.5 * (S + S.transpose()));
  if (llt.info() != Eigen::Success || !S.allFinite()) return -1;
  if (innovation) *innovation = nu;
  return nu.dot(llt.solve(nu));
}

bool EkfSlam::innovationOf(const Eigen::Vector3d& landmark, const Observation& obs,
                           Eigen::Matrix3d* Hv, Eigen::Matrix3d* Hf, Eigen::Vector3d* nu) {
  const Eigen::Vector3d zhat = observe(x_.head<3>(), landmark, obs.sensor_offset, Hv, Hf);
  if (!zhat.allFinite() || !Hv->allFinite() || !Hf->allFinite()) {
    ++health_.innovation_not_pd;
    health_.last_error = "update: degenerate observation geometry (landmark above the sensor)";
    return false;
  }
  *nu = obs.z - zhat;
  (*nu)(1) = wrapAngle((*nu)(1));
  return true;
}

EkfSlam::Factor EkfSlam::factorInnovation(Eigen::Matrix3d* S, Eigen::LLT<Eigen::Matrix3d>* llt) {
  *S = 0.5 * (*S + S->transpose());
  llt->compute(*S);
  if (llt->info() == Eigen::Success && S->allFinite()) return Factor::kOk;
  ++health_.innovation_not_pd;
  health_.last_error = "update: innovation covariance S not positive definite";
  // Recovery: a non-PSD P is the usual cause; repair it and let the caller retry once (the
  // caller clears retrying_ after the retry).
  if (!retrying_ && !checkCovariance(true)) {
    retrying_ = true;
    return Factor::kRetry;
  }
  return Factor::kFail;
}

// ---------------------------------------------------------------------------------------
// Joint 3D update (A.15-A.23) with the sparse Jacobian of A.17.
// ---------------------------------------------------------------------------------------
bool EkfSlam::update(size_t index, const Observation& obs, double* d2) {
  if (config_.mode != Mode::kSlam) return updateLocalization(index, obs, d2);
  ++health_.updates;
  const size_t li = offsetOf(index);
  Eigen::Matrix3d Hv, Hf;
  Eigen::Vector3d nu;
  if (!innovationOf(x_.segment<3>(li), obs, &Hv, &Hf, &nu)) return false;

  // P H^T (dim x 3) = P(:, v) Hv^T + P(:, f) Hf^T, read from the lower triangle.
  auto P = P_.topLeftCorner(dim_, dim_);
  const Eigen::Matrix3d HvT = Hv.transpose(), HfT = Hf.transpose();
  Eigen::MatrixX3d PHt = robotColumns() * HvT;
  PHt.topRows(li).noalias() += P.block(li, 0, 3, li).transpose() * HfT;
  PHt.middleRows<3>(li).noalias() +=
      Eigen::Matrix3d(P.block<3, 3>(li, li).selfadjointView<Eigen::Lower>()) * HfT;
  const size_t below = dim_ - li - 3;
  if (below > 0) PHt.bottomRows(below).noalias() += P.block(li + 3, li, below, 3) * HfT;

  // S = H P H^T + R (A.16/A.18)
  Eigen::Matrix3d S = Hv * PHt.topRows<3>() + Hf * PHt.middleRows<3>(li) + noiseOf(obs);
  Eigen::LLT<Eigen::Matrix3d> llt;
  switch (factorInnovation(&S, &llt)) {
    case Factor::kOk:
      break;
    case Factor::kRetry: {
      const bool ok = update(index, obs, d2);
      retrying_ = false;
      return ok;
    }
    case Factor::kFail:
      return false;
  }
  if (d2) *d2 = nu.dot(llt.solve(nu));

  // x+ = x- + W nu with W = P H^T S^-1 (A.20-A.22)
  x_.head(dim_).noalias() += PHt * llt.solve(nu);
  x_(2) = wrapAngle(x_(2));

  // P+ = P- - W S W^T = P- - (P H^T L^-T)(P H^T L^-T)^T (A.23) as a symmetric rank-3 downdate
  // of the lower triangle only.
  const Eigen::Matrix<double, 3, Eigen::Dynamic> Lt =
      llt.matrixL().solve(PHt.transpose());  // L^-1 H P  (3 x dim)
  P.selfadjointView<Eigen::Lower>().rankUpdate(Lt.transpose(), -1.0);

  // Cheap PSD watch on the touched diagonal blocks; repair when violated.
  if (!blockIsPsd(poseCovariance()) ||
      !blockIsPsd(P_.block<3, 3>(li, li).selfadjointView<Eigen::Lower>())) {
    health_.last_error = "update: covariance lost positive semi-definiteness (repaired)";
    repairCovariance();
  }
  return true;
}

bool EkfSlam::updateLocalization(size_t index, const Observation& obs, double* d2) {
  ++health_.updates;
  const MapLandmark& lm = known_[index];
  Eigen::Matrix3d Hv, Hf;
  Eigen::Vector3d nu;
  if (!innovationOf(lm.position, obs, &Hv, &Hf, &nu)) return false;
  const Eigen::Matrix3d Pvv = poseCovariance();
  // The map landmark's own uncertainty enters as extra measurement noise (it is not estimated).
  const Eigen::Matrix3d Reff = noiseOf(obs) + Hf * lm.covariance * Hf.transpose();
  Eigen::Matrix3d S = Hv * Pvv * Hv.transpose() + Reff;
  Eigen::LLT<Eigen::Matrix3d> llt;
  switch (factorInnovation(&S, &llt)) {
    case Factor::kOk:
      break;
    case Factor::kRetry: {
      const bool ok = updateLocalization(index, obs, d2);
      retrying_ = false;
      return ok;
    }
    case Factor::kFail:
      return false;
  }
  if (d2) *d2 = nu.dot(llt.solve(nu));
  const Eigen::Matrix3d K = (llt.solve(Hv * Pvv)).transpose();  // Pvv Hv^T S^-1
  x_.head<3>() += K * nu;
  x_(2) = wrapAngle(x_(2));
  // Joseph form: P = (I - K H) P (I - K H)^T + K R K^T keeps P symmetric PSD.
  const Eigen::Matrix3d IKH = Eigen::Matrix3d::Identity() - K * Hv;
  const Eigen::Matrix3d Pn = IKH * Pvv * IKH.transpose() + K * Reff * K.transpose();
  P_.topLeftCorner<3, 3>() = 0.5 * (Pn + Pn.transpose());
  return true;
}

// ---------------------------------------------------------------------------------------
// Feature initialisation (A.24-A.27) and deletion (A.28-A.29).
// ---------------------------------------------------------------------------------------
size_t EkfSlam::addLandmark(const Observation& obs, uint32_t id) {
  Eigen::Matrix3d Gv, Gz;
  const Eigen::Vector3d f = inverseObserve(x_.head<3>(), obs.z, obs.sensor_offset, &Gv, &Gz);
  const Eigen::MatrixX3d Cv = robotColumns();  // P(:, v) before augmentation
  ensureCapacity(dim_ + 3);
  // P_{f_new, *} = (df/dx_v) P_{v, *}; P_{f_new f_new} = Gv Pvv Gv^T + Gz R Gz^T.
  P_.block(dim_, 0, 3, dim_) = Gv * Cv.transpose();
  P_.block<3, 3>(dim_, dim_) =
      Gv * Cv.topRows<3>() * Gv.transpose() + Gz * noiseOf(obs) * Gz.transpose();
  x_.segment<3>(dim_) = f;
  if (id == 0 || id_index_.count(id)) id = next_id_;
  next_id_ = std::max(next_id_, id + 1);
  meta_.push_back(LandmarkMeta{id, obs.landmark_class, 1, 0});
  id_index_[id] = meta_.size() - 1;
  dim_ += 3;
  return meta_.size() - 1;
}

void EkfSlam::deleteLandmark(size_t index) {
  if (config_.mode != Mode::kSlam) {
    if (index < known_.size()) known_.erase(known_.begin() + static_cast<long>(index));
    rebuildIdIndex();
    return;
  }
  if (index >= meta_.size()) return;
  // A.28-A.29 on the lower triangle: rows/columns after the landmark move up by 3.
  const size_t li = offsetOf(index);
  const size_t tail = dim_ - li - 3;
  if (tail > 0) {
    P_.block(li, 0, tail, li) = P_.block(li + 3, 0, tail, li).eval();
    P_.block(li, li, tail, tail) = P_.block(li + 3, li + 3, tail, tail).eval();
    x_.segment(li, tail) = x_.segment(li + 3, tail).eval();
  }
  dim_ -= 3;
  meta_.erase(meta_.begin() + static_cast<long>(index));
  rebuildIdIndex();
}

void EkfSlam::setKnownMap(const std::vector<MapLandmark>& map) {
  known_.clear();
  for (const auto& l : map) {
    if (!finite(l.position) || !l.covariance.allFinite()) continue;
    MapLandmark c = l;
    c.covariance = 0.5 * (l.covariance + l.covariance.transpose());
    if (!blockIsPsd(c.covariance)) c.covariance = c.covariance.diagonal().cwiseAbs().asDiagonal();
    known_.push_back(c);
  }
  rebuildIdIndex();
}

void EkfSlam::loadMapIntoState(const std::vector<MapLandmark>& map) {
  const Eigen::Matrix3d Pvv = poseCovariance();
  dim_ = kRobotDim;
  meta_.clear();
  id_index_.clear();
  P_.topLeftCorner<3, 3>() = Pvv;
  for (const auto& l : map) {
    if (!finite(l.position) || !l.covariance.allFinite()) continue;
    ensureCapacity(dim_ + 3);
    P_.block(dim_, 0, 3, dim_).setZero();
    P_.block<3, 3>(dim_, dim_) = 0.5 * (l.covariance + l.covariance.transpose());
    x_.segment<3>(dim_) = l.position;
    meta_.push_back(LandmarkMeta{l.id, l.landmark_class, l.times_observed, 0});
    dim_ += 3;
  }
  // Duplicate ids in the file: renumber the later ones.
  std::unordered_map<uint32_t, bool> seen;
  uint32_t max_id = 0;
  for (auto& m : meta_) max_id = std::max(max_id, m.id);
  for (auto& m : meta_) {
    if (m.id == 0 || seen.count(m.id)) m.id = ++max_id;
    seen[m.id] = true;
  }
  rebuildIdIndex();
}

// ---------------------------------------------------------------------------------------
// PSD check and repair.
// ---------------------------------------------------------------------------------------
void EkfSlam::repairCovariance() {
  ++health_.covariance_repairs;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(covariance());
  Eigen::VectorXd ev = es.eigenvalues().cwiseMax(0.0);
  const Eigen::MatrixXd fixed = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
  P_.topLeftCorner(dim_, dim_) = 0.5 * (fixed + fixed.transpose());
}

bool EkfSlam::checkCovariance(bool repair) {
  const Eigen::MatrixXd full = covariance();
  bool ok = full.allFinite();
  if (ok) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(full, Eigen::EigenvaluesOnly);
    const double scale = std::max(1e-12, es.eigenvalues().cwiseAbs().maxCoeff());
    ok = es.info() == Eigen::Success && es.eigenvalues().minCoeff() >= -1e-9 * scale;
  }
  if (!ok) {
    health_.last_error = "covariance is not positive semi-definite";
    if (repair && full.allFinite()) repairCovariance();
  }
  return ok;
}

// ---------------------------------------------------------------------------------------
// One sensor frame: validation, data association, updates, augmentation, deletion.
// ---------------------------------------------------------------------------------------
namespace {
// Why an observation is refused at the boundary ("" when it is valid).
std::string invalidReason(const Observation& o, const EkfConfig& config) {
  if (!o.z.allFinite() || !o.sensor_offset.allFinite() || !o.R.allFinite())
    return "non-finite measurement";
  if (o.z(0) < config.min_range || o.z(0) > config.max_range) {
    return "range " + std::to_string(o.z(0)) + " m outside [" + std::to_string(config.min_range) +
           ", " + std::to_string(config.max_range) + "]";
  }
  if (std::abs(o.z(2)) >= M_PI / 2) return "elevation outside (-pi/2, pi/2)";
  if (o.R != Eigen::Matrix3d::Zero() && !validNoise(o.R))
    return "measurement covariance not symmetric positive definite";
  if (!isLandmarkClass(o.landmark_class))
    return "unknown landmark class " + std::to_string(o.landmark_class);
  return "";
}
}  // namespace

// The association state of one frame.
struct EkfSlam::Frame {
  std::vector<bool> used;                          // per landmark: matched in this frame
  std::vector<std::pair<size_t, size_t>> matches;  // (observation, landmark index)
  std::vector<size_t> new_obs;
  bool tried_repair = false;
};

// S not positive definite during association: report, check/repair P once per frame, retry.
double EkfSlam::associationD2(size_t k, const Observation& o, Frame* f) {
  double d2 = mahalanobis2(k, o);
  if (d2 < 0 && !f->tried_repair) {
    f->tried_repair = true;
    ++health_.innovation_not_pd;
    health_.last_error = "association: innovation covariance S not positive definite";
    if (!checkCovariance(true)) d2 = mahalanobis2(k, o);
  }
  return d2;
}

// Known id: the observer already solved the association; only gross outliers are refused.
void EkfSlam::associateById(size_t i, size_t idx, const Observation& o, Frame* f, ObsResult* r) {
  const double d2 = associationD2(idx, o, f);
  r->mahalanobis2 = d2;
  r->landmark_id = o.landmark_id;
  if (d2 < 0) {
    r->outcome = ObsOutcome::kUpdateFailed;
    r->reason = "innovation covariance not positive definite";
  } else if (d2 > config_.id_outlier_chi2) {
    r->outcome = ObsOutcome::kNoMatch;
    r->reason = "matched by id but Mahalanobis d^2 = " + std::to_string(d2) + " (outlier)";
  } else if (f->used[idx]) {
    r->outcome = ObsOutcome::kDuplicate;
    r->reason = "landmark already observed in this frame";
  } else {
    f->used[idx] = true;
    f->matches.emplace_back(i, idx);
    r->outcome = ObsOutcome::kMatched;
  }
}

// Nearest neighbour among landmarks of the same class, Mahalanobis gate (chi^2, 3 dof).
void EkfSlam::associateNearest(size_t i, const Observation& o, Frame* f, ObsResult* r) {
  const size_t n = f->used.size();
  double best = std::numeric_limits<double>::infinity(), second = best;
  long best_idx = -1;
  for (size_t k = 0; k < n; ++k) {
    const uint8_t cls = config_.mode == Mode::kSlam ? meta_[k].cls : known_[k].landmark_class;
    if (cls != o.landmark_class) continue;
    const double d2 = associationD2(k, o, f);
    if (d2 < 0) continue;
    if (d2 < best) {
      second = best;
      best = d2;
      best_idx = static_cast<long>(k);
    } else if (d2 < second) {
      second = d2;
    }
  }
  r->mahalanobis2 = best_idx >= 0 ? best : -1;
  if (best_idx >= 0 && best <= config_.gate_chi2) {
    const size_t idx = static_cast<size_t>(best_idx);
    r->landmark_id = landmark(idx).id;
    if (second <= config_.gate_chi2 && second - best < config_.ambiguity_margin) {
      r->outcome = ObsOutcome::kAmbiguous;
      r->reason = "ambiguous: two landmarks inside the gate (d^2 = " + std::to_string(best) + ", " +
                  std::to_string(second) + ")";
    } else if (f->used[idx]) {
      r->outcome = ObsOutcome::kDuplicate;
      r->reason = "landmark already observed in this frame";
    } else {
      f->used[idx] = true;
      f->matches.emplace_back(i, idx);
      r->outcome = ObsOutcome::kMatched;
    }
  } else if (config_.mode == Mode::kSlam && (best_idx < 0 || best > config_.new_landmark_chi2)) {
    f->new_obs.push_back(i);
    r->outcome = ObsOutcome::kNewLandmark;
  } else {
    r->outcome = ObsOutcome::kNoMatch;
    r->reason = config_.mode == Mode::kSlam
                    ? "between the association gate and the new-landmark threshold"
                    : "no map landmark of this class inside the gate";
  }
}

// Sequential joint updates, each re-linearised at the current estimate.
void EkfSlam::applyMatches(const std::vector<Observation>& observations, Frame* f,
                           BatchResult* out) {
  for (const auto& m : f->matches) {
    ObsResult& r = out->results[m.first];
    double d2 = -1;
    if (update(m.second, observations[m.first], &d2)) {
      ++out->matched;
      if (config_.mode == Mode::kSlam) {
        ++meta_[m.second].times_observed;
        meta_[m.second].misses = 0;
      } else {
        ++known_[m.second].times_observed;
      }
    } else {
      f->used[m.second] = false;
      r.outcome = ObsOutcome::kUpdateFailed;
      r.reason = health_.last_error;
    }
  }
}

BatchResult EkfSlam::processObservations(const std::vector<Observation>& observations) {
  BatchResult out;
  out.results.resize(observations.size());
  Frame f;
  f.used.assign(numLandmarks(), false);
  for (size_t i = 0; i < observations.size(); ++i) {
    const Observation& o = observations[i];
    ObsResult& r = out.results[i];
    // Validation at the boundary.
    if (std::string why = invalidReason(o, config_); !why.empty()) {
      r.outcome = ObsOutcome::kInvalid;
      r.reason = std::move(why);
      continue;
    }
    const long by_id = o.landmark_id ? indexOfId(o.landmark_id) : -1;
    if (by_id >= 0 && landmark(static_cast<size_t>(by_id)).landmark_class == o.landmark_class) {
      associateById(i, static_cast<size_t>(by_id), o, &f, &r);
    } else {
      associateNearest(i, o, &f, &r);
    }
  }
  applyMatches(observations, &f, &out);
  // Misses of landmarks that should have been seen (before augmenting: the new ones were seen).
  if (config_.mode == Mode::kSlam && config_.max_misses > 0 && !observations.empty()) {
    std::vector<Eigen::Vector3d> offsets;
    for (const auto& o : observations)
      if (o.sensor_offset.allFinite()) offsets.push_back(o.sensor_offset);
    countMisses(f.used, offsets, &out);
  }
  for (size_t i : f.new_obs) {
    const size_t idx = addLandmark(observations[i], observations[i].landmark_id);
    out.results[i].landmark_id = meta_[idx].id;
    ++out.added;
  }
  for (const auto& r : out.results)
    if (r.outcome != ObsOutcome::kMatched && r.outcome != ObsOutcome::kNewLandmark) ++out.rejected;
  return out;
}

void EkfSlam::countMisses(const std::vector<bool>& matched,
                          const std::vector<Eigen::Vector3d>& offsets, BatchResult* out) {
  if (offsets.empty()) return;
  const Eigen::Vector3d so = offsets.front();
  const Eigen::Vector3d pose = x_.head<3>();
  std::vector<size_t> to_delete;
  for (size_t k = 0; k < matched.size() && k < meta_.size(); ++k) {
    if (matched[k]) continue;
    const Eigen::Vector3d z = observe(pose, x_.segment<3>(offsetOf(k)), so);
    const bool visible = z(0) <= config_.visible_range &&
                         std::abs(z(1)) <= config_.visible_bearing &&
                         std::abs(z(2)) <= config_.visible_elevation;
    if (!visible) continue;
    if (++meta_[k].misses >= config_.max_misses &&
        meta_[k].times_observed < static_cast<uint32_t>(config_.keep_after_observations))
      to_delete.push_back(k);
  }
  for (auto it = to_delete.rbegin(); it != to_delete.rend(); ++it) {
    deleteLandmark(*it);
    ++out->deleted;
  }
}

double poseNees(const Eigen::Vector3d& truth, const Eigen::Vector3d& estimate,
                const Eigen::Matrix3d& covariance) {
  Eigen::Vector3d e = truth - estimate;
  e(2) = wrapAngle(e(2));
  Eigen::LDLT<Eigen::Matrix3d> ldlt(covariance);
  if (ldlt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return e.dot(ldlt.solve(e));
}

}  // namespace slam
}  // namespace coop_mapping
