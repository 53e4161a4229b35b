// Scan-to-map registration with PCL (Generalized-ICP by default), coarse-to-fine with
// bounded iterations and acceptance checks (see registration.h). Beyond the thesis (6.5.4).
#include "coop_mapping/fusion/registration.h"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

namespace coop_mapping {
namespace fusion {

std::optional<RegistrationMethod> parseRegistrationMethod(const std::string& s) {
  if (s == "gicp") return RegistrationMethod::kGicp;
  if (s == "point_to_plane") return RegistrationMethod::kPointToPlane;
  if (s == "point_to_point") return RegistrationMethod::kPointToPoint;
  return std::nullopt;
}

const char* registrationMethodName(RegistrationMethod m) {
  switch (m) {
    case RegistrationMethod::kPointToPlane:
      return "point_to_plane";
    case RegistrationMethod::kPointToPoint:
      return "point_to_point";
    case RegistrationMethod::kGicp:
      break;
  }
  return "gicp";
}

namespace {
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using NCloud = pcl::PointCloud<pcl::PointNormal>;

Cloud::Ptr voxelDown(const Cloud::ConstPtr& in, double leaf) {
  Cloud::Ptr out(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(in);
  vg.setLeafSize(static_cast<float>(leaf), static_cast<float>(leaf), static_cast<float>(leaf));
  vg.filter(*out);
  return out;
}

NCloud::Ptr withNormals(const Cloud::ConstPtr& in) {
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  pcl::PointCloud<pcl::Normal> normals;
  ne.setInputCloud(in);
  ne.setKSearch(15);
  ne.compute(normals);
  NCloud::Ptr out(new NCloud);
  pcl::concatenateFields(*in, normals, *out);
  // Points without a normal (degenerate neighbourhoods) would poison point-to-plane ICP.
  NCloud::Ptr clean(new NCloud);
  for (const auto& p : out->points)
    if (std::isfinite(p.normal_x) && std::isfinite(p.normal_y) && std::isfinite(p.normal_z))
      clean->push_back(p);
  return clean;
}

// One bounded registration pass from `guess`; returns the final transformation.
Eigen::Matrix4f pass(RegistrationMethod method, const Cloud::Ptr& src, const Cloud::Ptr& tgt,
                     double max_corr, int max_it, const Eigen::Matrix4f& guess, bool* converged) {
  if (method == RegistrationMethod::kPointToPlane) {
    pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
    auto s = withNormals(src), t = withNormals(tgt);
    icp.setInputSource(s);
    icp.setInputTarget(t);
    icp.setMaxCorrespondenceDistance(max_corr);
    icp.setMaximumIterations(max_it);
    icp.setTransformationEpsilon(1e-8);
    NCloud out;
    icp.align(out, guess);
    *converged = icp.hasConverged();
    return icp.getFinalTransformation();
  }
  if (method == RegistrationMethod::kPointToPoint) {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setInputSource(src);
    icp.setInputTarget(tgt);
    icp.setMaxCorrespondenceDistance(max_corr);
    icp.setMaximumIterations(max_it);
    icp.setTransformationEpsilon(1e-8);
    Cloud out;
    icp.align(out, guess);
    *converged = icp.hasConverged();
    return icp.getFinalTransformation();
  }
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
  gicp.setInputSource(src);
  gicp.setInputTarget(tgt);
  gicp.setMaxCorrespondenceDistance(max_corr);
  gicp.setMaximumIterations(max_it);
  gicp.setTransformationEpsilon(1e-7);
  gicp.setRotationEpsilon(1e-5);
  Cloud out;
  gicp.align(out, guess);
  *converged = gicp.hasConverged();
  return gicp.getFinalTransformation();
}
}  // namespace

struct ScanRegistration::Impl {
  RegistrationOptions o;
};

ScanRegistration::ScanRegistration(const RegistrationOptions& options) : impl_(new Impl{options}) {}
ScanRegistration::~ScanRegistration() = default;
const RegistrationOptions& ScanRegistration::options() const { return impl_->o; }

namespace {
// The finite source points, and the finite target points inside the source's bounding box
// grown by `margin`.
void cropClouds(const std::vector<Eigen::Vector3f>& source,
                const std::vector<Eigen::Vector3f>& target, double margin, Cloud* src_raw,
                Cloud* tgt_raw) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f hi = -lo;
  for (const auto& p : source) {
    if (!p.allFinite()) continue;
    src_raw->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3f m = Eigen::Vector3f::Constant(static_cast<float>(margin));
  lo -= m;
  hi += m;
  for (const auto& p : target) {
    if (!p.allFinite()) continue;
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())
      tgt_raw->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
}

// Overlap and RMS error of the aligned source against the target, and how well the matched
// surface normals constrain the three translation directions.
void scoreAlignment(const Cloud::Ptr& src, const Cloud::Ptr& tgt, const Eigen::Matrix4f& T,
                    double max_correspondence, RegistrationResult* res) {
  pcl::KdTreeFLANN<pcl::PointXYZ> kd;
  kd.setInputCloud(tgt);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  pcl::PointCloud<pcl::Normal> tn;
  ne.setInputCloud(tgt);
  ne.setKSearch(12);
  ne.compute(tn);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  size_t inl = 0, with_normal = 0;
  double se = 0, fit_before = 0, fit_after = 0;
  Eigen::Matrix3d nnt = Eigen::Matrix3d::Zero();
  const double max_d2 = max_correspondence * max_correspondence;
  size_t fit_points = 0;
  for (const auto& p : src->points) {
    // The fit before and after, over the points close to the target in either pose (the
    // rest sees what the map does not hold yet and says nothing about the pose).
    // Point-to-plane where the target has a normal (the voxel spacing would dominate a
    // point-to-point distance).
    const auto fit = [&](const Eigen::Vector3f& x) {
      if (kd.nearestKSearch(pcl::PointXYZ(x.x(), x.y(), x.z()), 1, idx, d2) != 1 || d2[0] >= max_d2)
        return max_d2;
      const Eigen::Vector3f n = tn[idx[0]].getNormalVector3fMap();
      if (!n.allFinite()) return static_cast<double>(d2[0]);
      const double e = n.dot(x - tgt->points[idx[0]].getVector3fMap());
      return std::min(e * e, max_d2);
    };
    const double b = fit(p.getVector3fMap());
    const Eigen::Vector3f q = T.block<3, 3>(0, 0) * p.getVector3fMap() + T.block<3, 1>(0, 3);
    const double a = fit(q);
    const bool found = kd.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, idx, d2) == 1;
    if (std::min(a, b) < max_d2) {
      fit_before += b;
      fit_after += a;
      ++fit_points;
    }
    if (found && d2[0] < max_d2) {
      ++inl;
      se += d2[0];
      const Eigen::Vector3d n = tn[idx[0]].getNormalVector3fMap().cast<double>();
      if (n.allFinite()) {
        nnt += n * n.transpose();
        ++with_normal;
      }
    }
  }
  if (with_normal > 0) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(nnt / static_cast<double>(with_normal));
    res->observability = es.eigenvalues()(0);
  }
  res->overlap = static_cast<double>(inl) / src->size();
  res->fit_before = fit_points ? fit_before / fit_points : 0.0;
  res->fit_after = fit_points ? fit_after / fit_points : 0.0;
  res->rmse = inl ? std::sqrt(se / inl) : 0.0;
}

// The acceptance checks on the correction: "" when accepted, else the reason.
std::string rejection(const RegistrationOptions& o, const RegistrationResult& res) {
  std::ostringstream why;
  const double dt = res.origin_shift, da = res.rotation;
  if (dt > o.max_translation)
    why << "correction " << dt << " m exceeds " << o.max_translation;
  else if (da > o.max_rotation_rad)
    why << "rotation " << da << " rad exceeds " << o.max_rotation_rad;
  else if (res.overlap < o.min_overlap)
    why << "overlap " << res.overlap << " below " << o.min_overlap;
  else if (res.observability < o.min_observability)
    why << "ill-conditioned: observability " << res.observability << " below "
        << o.min_observability << " (a direction is unconstrained)";
  else if (res.fit_after > (1.0 - o.min_improvement) * res.fit_before)
    why << "no clear improvement: fit " << res.fit_after << " m^2 against " << res.fit_before
        << " m^2 at the scan's pose (needs " << o.min_improvement * 100 << " % less)";
  return why.str();
}
}  // namespace

RegistrationResult ScanRegistration::align(const std::vector<Eigen::Vector3f>& source,
                                           const std::vector<Eigen::Vector3f>& target,
                                           const Eigen::Vector3d& sensor_origin) const {
  const RegistrationOptions& o = impl_->o;
  RegistrationResult res;
  Cloud::Ptr src_raw(new Cloud), tgt_raw(new Cloud);
  cropClouds(source, target, o.target_margin, src_raw.get(), tgt_raw.get());
  if (src_raw->size() < static_cast<size_t>(o.min_points) ||
      tgt_raw->size() < static_cast<size_t>(o.min_points)) {
    res.message = "too few points to register";
    return res;
  }
  const Cloud::Ptr src = voxelDown(src_raw, o.fine_voxel), tgt = voxelDown(tgt_raw, o.fine_voxel);
  if (src->size() < static_cast<size_t>(o.min_points) ||
      tgt->size() < static_cast<size_t>(o.min_points)) {
    res.message = "too few points to register after downsampling";
    return res;
  }
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  bool conv = false;
  if (o.coarse_max_iterations > 0) {
    const Cloud::Ptr sc = voxelDown(src, o.coarse_voxel), tc = voxelDown(tgt, o.coarse_voxel);
    if (sc->size() >= static_cast<size_t>(o.min_points) &&
        tc->size() >= static_cast<size_t>(o.min_points))
      T = pass(o.method, sc, tc, o.coarse_max_correspondence, o.coarse_max_iterations, T, &conv);
    res.iterations += o.coarse_max_iterations;
  }
  T = pass(o.method, src, tgt, o.fine_max_correspondence, o.fine_max_iterations, T, &conv);
  res.iterations += o.fine_max_iterations;
  if (!T.allFinite()) {
    res.message = "registration diverged";
    return res;
  }
  scoreAlignment(src, tgt, T, o.fine_max_correspondence, &res);
  res.correction.matrix() = T.cast<double>();
  // The correction rotates about the map origin: bound what it does to the sensor pose.
  res.origin_shift = (res.correction * sensor_origin - sensor_origin).norm();
  res.rotation = Eigen::AngleAxisd(res.correction.linear()).angle();
  res.message = rejection(o, res);
  res.accepted = res.message.empty();
  if (!res.accepted) res.correction = Eigen::Isometry3d::Identity();
  return res;
}

}  // namespace fusion
}  // namespace coop_mapping
