#include "coop_mapping/features/robot_detector.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "coop_mapping/features/segmentation.h"

namespace coop_mapping {
namespace features {

namespace {

/// Soft silhouette centroid of a cube blob: interior pixels weigh 1, the anti-aliased fringe
/// by its chroma relative to the blob's and the background's (a mixed pixel's chroma is
/// linear in the covered fraction when the background is grey).
cv::Point2d softCentroid(const cv::Mat& bgr, const Region& r) {
  const cv::Rect img(0, 0, bgr.cols, bgr.rows);
  const cv::Rect box =
      cv::Rect(r.bbox.x - 2, r.bbox.y - 2, r.bbox.width + 4, r.bbox.height + 4) & img;
  cv::Mat mask = cv::Mat::zeros(box.size(), CV_8U);
  for (const cv::Point& p : r.points) mask.at<uint8_t>(p.y - box.y, p.x - box.x) = 255;
  cv::Mat interior, ring;
  cv::erode(mask, interior, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
  cv::Mat dil;
  cv::dilate(mask, dil, cv::Mat(), cv::Point(-1, -1), 2);
  ring = dil & ~mask;
  auto chroma = [&](int x, int y) {
    const cv::Vec3b& p = bgr.at<cv::Vec3b>(y + box.y, x + box.x);
    return double(std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}));
  };
  std::vector<double> in, out;
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) {
      if (interior.at<uint8_t>(y, x))
        in.push_back(chroma(x, y));
      else if (!dil.at<uint8_t>(y, x))
        out.push_back(chroma(x, y));
    }
  auto pct = [](std::vector<double>& v, double q) {
    if (v.empty()) return 0.0;
    const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * v.size()));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
  };
  const double c_ref = in.empty() ? 255.0 : pct(in, 0.5);
  const double c_bg = pct(out, 0.5);
  double sw = 0, sx = 0, sy = 0;
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) {
      double a;
      if (interior.at<uint8_t>(y, x))
        a = 1;
      else if (dil.at<uint8_t>(y, x))
        a = std::min(1.0, std::max(0.0, (chroma(x, y) - c_bg) / std::max(1.0, c_ref - c_bg)));
      else
        continue;
      sw += a;
      sx += a * (x + box.x);
      sy += a * (y + box.y);
    }
  if (sw <= 0) return r.centroid;
  return cv::Point2d(sx / sw, sy / sw);
}

/// Area centroid of the convex hull of points (Andrew's monotone chain in double precision:
/// the refinement differentiates this numerically).
double polygonCentroid(std::vector<cv::Point2d> pts, cv::Point2d* c) {
  std::sort(pts.begin(), pts.end(), [](const cv::Point2d& a, const cv::Point2d& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  auto cross = [](const cv::Point2d& o, const cv::Point2d& a, const cv::Point2d& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<cv::Point2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k > 1 ? k - 1 : k);
  double a = 0, cx = 0, cy = 0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const cv::Point2d p = hull[i], q = hull[(i + 1) % hull.size()];
    const double cr = p.x * q.y - q.x * p.y;
    a += cr;
    cx += (p.x + q.x) * cr;
    cy += (p.y + q.y) * cr;
  }
  if (std::fabs(a) < 1e-12) {
    *c = pts.empty() ? cv::Point2d() : pts[0];
    return 0;
  }
  *c = cv::Point2d(cx / (3 * a), cy / (3 * a));
  return 0.5 * std::fabs(a);
}

}  // namespace

bool poseFromCubes(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& head,
                   const RobotDetectorConfig& cfg, double* x, double* y, double* theta) {
  // Line 5-6: the axle base is a-b; the left side is the one to the left of the head
  // direction (seen from above).
  const Eigen::Vector2d mid = 0.5 * (a.head<2>() + b.head<2>());
  const Eigen::Vector2d h = head.head<2>() - mid;
  const Eigen::Vector2d pa = a.head<2>() - mid;
  const bool a_is_left = h.x() * pa.y() - h.y() * pa.x() > 0;
  const Eigen::Vector2d left = a_is_left ? a.head<2>() : b.head<2>();
  const Eigen::Vector2d right = a_is_left ? b.head<2>() : a.head<2>();
  const Eigen::Vector2d axle = left - right;
  if (axle.norm() < 1e-6 || h.norm() < 1e-6) return false;
  // Line 9: slope m of the heading line (perpendicular to the axle base, pointing ahead).
  const Eigen::Vector2d dir(axle.y(), -axle.x());
  double th;
  if (std::fabs(dir.x()) < 1e-12) {
    th = dir.y() > 0 ? M_PI / 2 : -M_PI / 2;
  } else {
    const double m = dir.y() / dir.x();
    // Lines 10-19: the head point on the detector's own forward side (the initialised
    // reference direction, +x of the master) gives theta = atan(m); otherwise the quadrant
    // follows from the sign of m.
    if (h.x() >= 0)
      th = std::atan(m);
    else if (m < 0)
      th = M_PI + std::atan(m);
    else
      th = -M_PI + std::atan(m);
  }
  // Lines 7-8: position of the axle-base centre; the URDF puts the axle cubes at x = 0 of
  // the slave's base_link, so the base origin is that centre minus their mean offset.
  const Eigen::Vector2d off = 0.5 * (cfg.cube_left.head<2>() + cfg.cube_right.head<2>());
  const Eigen::Rotation2Dd R(th);
  const Eigen::Vector2d base = mid - R * off;
  *x = base.x();
  *y = base.y();
  *theta = th;
  return true;
}

RobotDetector::RobotDetector(RobotDetectorConfig cfg, const Eigen::Isometry3d& base_T_camera)
    : cfg_(std::move(cfg)), base_T_camera_(base_T_camera) {}

void RobotDetector::predictCentroids(double x, double y, double theta, const StereoCamera& cam,
                                     std::vector<cv::Point2d>* left,
                                     std::vector<cv::Point2d>* right) const {
  Eigen::Isometry3d base_T_slave = Eigen::Isometry3d::Identity();
  base_T_slave.translation() = Eigen::Vector3d(x, y, 0);
  base_T_slave.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Isometry3d cam_T_slave = base_T_camera_.inverse() * base_T_slave;
  left->clear();
  right->clear();
  const double s = 0.5 * cfg_.cube_size;
  for (const Eigen::Vector3d& c : {cfg_.cube_left, cfg_.cube_right, cfg_.cube_head}) {
    std::vector<cv::Point2d> pl, pr;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner =
          c + Eigen::Vector3d((k & 1) ? s : -s, (k & 2) ? s : -s, (k & 4) ? s : -s);
      const Eigen::Vector3d p = cam_T_slave * corner;
      const double z = std::max(1e-3, p.z());
      pl.emplace_back(cam.fx * p.x() / z + cam.cx, cam.fy * p.y() / z + cam.cy);
      pr.emplace_back(cam.fx * (p.x() - cam.baseline) / z + cam.cx, cam.fy * p.y() / z + cam.cy);
    }
    cv::Point2d cl, cr;
    polygonCentroid(pl, &cl);
    polygonCentroid(pr, &cr);
    left->push_back(cl);
    right->push_back(cr);
  }
}

namespace {

// A cube's silhouette in one image.
struct Blob {
  int cls;
  cv::Point2d c;
  int pixels;
  cv::Rect bbox;
  bool touching;
};

// A cube seen in both images: its centroids and its centre in the master's base frame.
struct Cube {
  int cls;
  cv::Point2d l, r;
  Eigen::Vector3d p;
  bool touching;
};

std::vector<Blob> cubeBlobs(const cv::Mat& bgr, const std::vector<ClassPrior>& classes,
                            const FeatureConfig& fc) {
  const Preprocessed pre = preprocess(bgr);
  const cv::Mat o1 = colourSegmentation(pre.hsv, classes);
  cv::Mat labels;
  // Flat-coloured targets: connectivity alone (no colour-step criterion), so that the
  // partly covered border pixels stay with their cube.
  std::vector<Region> rs = postProcessRegions(growRegions(o1, pre.hsv, 1e9, &labels), fc);
  std::vector<Blob> b;
  for (const Region& r : rs)
    b.push_back({r.class_index, softCentroid(bgr, r), r.pixels, r.bbox, false});
  // Cubes whose silhouettes touch occlude each other: their centroids are unusable.
  for (size_t i = 0; i < b.size(); ++i)
    for (size_t j = i + 1; j < b.size(); ++j) {
      const cv::Rect gi(b[i].bbox.x - 2, b[i].bbox.y - 2, b[i].bbox.width + 4,
                        b[i].bbox.height + 4);
      if ((gi & b[j].bbox).area() > 0) b[i].touching = b[j].touching = true;
    }
  return b;
}

// Stereo correspondence of the cubes of colour `cls`: the blobs with plausible disparity
// [d_min, d_max] and size on the same rows, matched in left-to-right order (ordering
// constraint; all cubes sit at one height, so the epipolar line alone is ambiguous).
void matchCubes(int cls, const std::vector<Blob>& bl, const std::vector<Blob>& br,
                const StereoCamera& cam, const RobotDetectorConfig& cfg,
                const Eigen::Isometry3d& base_T_camera, double d_min, double d_max,
                std::vector<Cube>* cubes) {
  std::vector<const Blob*> L, Rb;
  for (const Blob& a : bl)
    if (a.cls == cls) L.push_back(&a);
  for (const Blob& a : br)
    if (a.cls == cls) Rb.push_back(&a);
  auto byX = [](const Blob* a, const Blob* b) { return a->c.x < b->c.x; };
  std::sort(L.begin(), L.end(), byX);
  std::sort(Rb.begin(), Rb.end(), byX);
  // Dynamic programming over the two ordered lists (monotone matching, max pairs, then
  // min total row difference).
  const size_t n = L.size(), m = Rb.size();
  auto ok = [&](size_t i, size_t j) {
    const double d = L[i]->c.x - Rb[j]->c.x, dy = std::fabs(L[i]->c.y - Rb[j]->c.y);
    return d >= d_min && d <= d_max && dy <= cfg.epipolar_tolerance &&
           std::min(L[i]->pixels, Rb[j]->pixels) >= 0.5 * std::max(L[i]->pixels, Rb[j]->pixels);
  };
  std::vector<std::vector<std::pair<int, double>>> best(
      n + 1, std::vector<std::pair<int, double>>(m + 1, {0, 0.0}));
  auto better = [](const std::pair<int, double>& a, const std::pair<int, double>& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  };
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      best[i][j] = better(best[i - 1][j], best[i][j - 1]) ? best[i - 1][j] : best[i][j - 1];
      if (ok(i - 1, j - 1)) {
        std::pair<int, double> c = best[i - 1][j - 1];
        c.first += 1;
        c.second += std::fabs(L[i - 1]->c.y - Rb[j - 1]->c.y);
        if (better(c, best[i][j])) best[i][j] = c;
      }
    }
  for (size_t i = n, j = m; i > 0 && j > 0;) {
    std::pair<int, double> diag = best[i - 1][j - 1];
    if (ok(i - 1, j - 1)) {
      diag.first += 1;
      diag.second += std::fabs(L[i - 1]->c.y - Rb[j - 1]->c.y);
    }
    if (ok(i - 1, j - 1) && diag == best[i][j]) {
      const Blob& a = *L[i - 1];
      const Blob& b = *Rb[j - 1];
      Eigen::Vector3d pc = cam.triangulate(a.c.x, 0.5 * (a.c.y + b.c.y), a.c.x - b.c.x);
      // The silhouette centroid lies on the visible faces: move half a cube along the ray.
      pc += 0.5 * cfg.cube_size * pc.normalized();
      cubes->push_back({cls, a.c, b.c, base_T_camera * pc, a.touching || b.touching});
      --i;
      --j;
    } else if (best[i - 1][j] == best[i][j]) {
      --i;
    } else {
      --j;
    }
  }
}

// The two axle cubes that fit head cube h best at the URDF distances; false when none fits
// within 0.3 m.
bool axleCubesOf(const std::vector<Cube>& cubes, const Cube& h, const RobotDetectorConfig& cfg,
                 int* ia, int* ib) {
  const double d_axle = (cfg.cube_left - cfg.cube_right).norm();
  const double d_lh = (cfg.cube_left - cfg.cube_head).norm(),
               d_rh = (cfg.cube_right - cfg.cube_head).norm();
  *ia = -1;
  *ib = -1;
  double best = 1e9;
  for (size_t i = 0; i < cubes.size(); ++i)
    for (size_t j = i + 1; j < cubes.size(); ++j) {
      if (cubes[i].cls != 0 || cubes[j].cls != 0) continue;
      const double e = std::fabs((cubes[i].p - cubes[j].p).norm() - d_axle) +
                       std::min(std::fabs((cubes[i].p - h.p).norm() - d_lh) +
                                    std::fabs((cubes[j].p - h.p).norm() - d_rh),
                                std::fabs((cubes[i].p - h.p).norm() - d_rh) +
                                    std::fabs((cubes[j].p - h.p).norm() - d_lh));
      if (e < best) {
        best = e;
        *ia = static_cast<int>(i);
        *ib = static_cast<int>(j);
      }
    }
  return !(*ia < 0 || best > 0.3);
}

// Gauss-Newton on (x, y, theta): predicted silhouette centroids of the cube model against
// the measured ones ml / mr (left, right, head) in both images (12 residuals). Returns
// J^T J of the last iteration.
Eigen::Matrix3d refinePose(const RobotDetector& detector, const StereoCamera& cam,
                           const std::vector<cv::Point2d>& ml, const std::vector<cv::Point2d>& mr,
                           RobotDetection* det) {
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Identity() * 1e6;
  Eigen::Vector3d p(det->x, det->y, det->theta);
  auto residual = [&](const Eigen::Vector3d& q) {
    std::vector<cv::Point2d> pl, pr;
    detector.predictCentroids(q.x(), q.y(), q.z(), cam, &pl, &pr);
    Eigen::VectorXd r(12);
    for (int k = 0; k < 3; ++k) {
      r(4 * k + 0) = pl[k].x - ml[k].x;
      r(4 * k + 1) = pl[k].y - ml[k].y;
      r(4 * k + 2) = pr[k].x - mr[k].x;
      r(4 * k + 3) = pr[k].y - mr[k].y;
    }
    return r;
  };
  for (int it = 0; it < 20; ++it) {
    const Eigen::VectorXd r0 = residual(p);
    Eigen::MatrixXd J(12, 3);
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d q = p;
      const double hstep = 1e-5;
      q(c) += hstep;
      J.col(c) = (residual(q) - r0) / hstep;
    }
    JtJ = J.transpose() * J;
    const Eigen::Vector3d step = JtJ.ldlt().solve(-J.transpose() * r0);
    if (!step.allFinite()) break;
    p += step;
    if (step.head<2>().norm() < 1e-7 && std::fabs(step.z()) < 1e-8) break;
  }
  if (p.allFinite() && (p.head<2>() - Eigen::Vector2d(det->x, det->y)).norm() < 0.5) {
    det->x = p.x();
    det->y = p.y();
    det->theta = std::atan2(std::sin(p.z()), std::cos(p.z()));
  }
  return JtJ;
}

}  // namespace

std::vector<RobotDetection> RobotDetector::detect(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                                                  const StereoCamera& cam, std::string* why) const {
  std::vector<RobotDetection> out;
  if (left_bgr.empty() || left_bgr.type() != CV_8UC3 || left_bgr.size() != right_bgr.size() ||
      right_bgr.type() != CV_8UC3) {
    if (why) *why = "invalid stereo pair";
    return out;
  }
  ClassPrior axle, head;
  axle.colour = cfg_.axle_colour;
  head.colour = cfg_.head_colour;
  const std::vector<ClassPrior> classes = {axle, head};
  FeatureConfig fc;
  fc.min_region_pixels = cfg_.min_pixels;
  const std::vector<Blob> bl = cubeBlobs(left_bgr, classes, fc),
                          br = cubeBlobs(right_bgr, classes, fc);
  const double d_min = cam.fx * cam.baseline / (1.5 * cfg_.max_range + 1.0);
  const double d_max = cam.fx * cam.baseline / std::max(0.3, cfg_.min_range - 1.0);
  std::vector<Cube> cubes;
  for (int cls = 0; cls < 2; ++cls)
    matchCubes(cls, bl, br, cam, cfg_, base_T_camera_, d_min, d_max, &cubes);
  // Group: one head cube with the two axle cubes at the URDF distances.
  for (const Cube& h : cubes) {
    if (h.cls != 1) continue;
    int ia, ib;
    if (!axleCubesOf(cubes, h, cfg_, &ia, &ib)) continue;
    if (h.touching || cubes[ia].touching || cubes[ib].touching) {
      if (why) *why = "the slave's cubes overlap in the image (occlusion)";
      continue;
    }
    RobotDetection det;
    if (!poseFromCubes(cubes[ia].p, cubes[ib].p, h.p, cfg_, &det.x, &det.y, &det.theta)) continue;
    // Order the observations as (left, right, head) of the slave.
    const Eigen::Vector2d dir(std::cos(det.theta), std::sin(det.theta));
    const Eigen::Vector2d pa = cubes[ia].p.head<2>() - Eigen::Vector2d(det.x, det.y);
    const bool a_left = dir.x() * pa.y() - dir.y() * pa.x() > 0;
    const Cube& cl = a_left ? cubes[ia] : cubes[ib];
    const Cube& cr = a_left ? cubes[ib] : cubes[ia];
    const std::vector<cv::Point2d> ml = {cl.l, cr.l, h.l}, mr = {cl.r, cr.r, h.r};
    const Eigen::Matrix3d JtJ =
        cfg_.refine ? refinePose(*this, cam, ml, mr, &det) : Eigen::Matrix3d::Identity() * 1e6;
    det.covariance = cfg_.pixel_sigma * cfg_.pixel_sigma * JtJ.inverse();
    // Range master base -> slave base (the 2.5-6.5 m of 5.3.1).
    det.range = std::hypot(det.x, det.y);
    if (det.range < cfg_.min_range || det.range > cfg_.max_range) {
      if (why) *why = "slave at " + std::to_string(det.range) + " m is outside the detector range";
      continue;
    }
    for (const Cube* c : {&cl, &cr, &h}) det.cubes.push_back({c->cls == 1, c->l, c->r, c->p});
    out.push_back(det);
  }
  if (out.empty() && why && why->empty()) *why = "three cubes of a slave not seen in both images";
  return out;
}

}  // namespace features
}  // namespace coop_mapping
