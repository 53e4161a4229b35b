// Geometric features from range images (thesis 6.5.2, Alg. 6.3, 6.4; region growing Alg. 6.1).
#include "coop_mapping/rosi/geometric_features.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace coop_mapping {
namespace rosi {
namespace {

double hueDistance(double a, double b) {
  double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

struct Hsv {
  float h, s, v;  // degrees, 0-1, 0-1
};

bool matches(const Hsv& p, const FeatureClassSpec& c, double scale) {
  return p.s >= c.min_saturation / scale && p.v >= c.min_value / scale &&
         hueDistance(p.h, c.hue) <= c.hue_tolerance * scale;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

// PCA plane through the points with indices idx: centroid and unit normal.
void fitPlane(const std::vector<Eigen::Vector3d>& pts, const std::vector<size_t>& idx,
              Eigen::Vector3d* centroid, Eigen::Vector3d* normal) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (size_t i : idx) c += pts[i];
  c /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t i : idx) {
    const Eigen::Vector3d d = pts[i] - c;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  *centroid = c;
  *normal = es.eigenvectors().col(0).normalized();
}

}  // namespace

std::vector<FeatureClassSpec> defaultFeatureClasses() {
  FeatureClassSpec door;  // blue door ~1 x 2 m (6.4, Fig. 6.26)
  FeatureClassSpec ext;   // red fire extinguisher ~0.15 x 0.40 m (Fig. 6.27)
  ext.name = "extinguisher";
  ext.landmark_class = 2;
  ext.hue = 0.0;
  ext.hue_tolerance = 15.0;
  ext.min_saturation = 0.45;
  ext.width = 0.15;
  ext.height = 0.40;
  ext.width_tolerance = 0.08;
  ext.height_tolerance = 0.12;
  return {door, ext};
}

std::vector<ImageRegion> growRegions(const cv::Mat& bgr,
                                     const std::vector<FeatureClassSpec>& classes,
                                     const FeatureConfig& config, cv::Mat* labels_out) {
  std::vector<ImageRegion> regions;
  cv::Mat labels(bgr.rows, bgr.cols, CV_32S, cv::Scalar(-1));
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    if (labels_out) *labels_out = labels;
    return regions;
  }
  cv::Mat hsv8;
  cv::cvtColor(bgr, hsv8, cv::COLOR_BGR2HSV_FULL);  // H 0-255 over the full circle
  const int W = bgr.cols, H = bgr.rows;
  std::vector<Hsv> hsv(static_cast<size_t>(W) * H);
  for (int y = 0; y < H; ++y) {
    const cv::Vec3b* row = hsv8.ptr<cv::Vec3b>(y);
    for (int x = 0; x < W; ++x) {
      hsv[static_cast<size_t>(y) * W + x] = {row[x][0] * (360.0f / 256.0f), row[x][1] / 255.0f,
                                             row[x][2] / 255.0f};
    }
  }
  int* lab = labels.ptr<int>(0);
  constexpr int kDiscarded = -2;
  std::vector<int> stack, members;
  for (size_t ci = 0; ci < classes.size(); ++ci) {
    const FeatureClassSpec& cls = classes[ci];
    for (int s = 0; s < W * H; ++s) {
      // Alg. 6.1 line 2: seeds are the pixels with the class' predefined colour.
      if (lab[s] != -1 || !matches(hsv[s], cls, 1.0)) continue;
      members.clear();
      stack.assign(1, s);
      lab[s] = -3;  // in progress
      int x0 = s % W, x1 = x0, y0 = s / W, y1 = y0;
      while (!stack.empty()) {  // RecursiveGrowing of Alg. 6.1, with an explicit stack
        const int c = stack.back();
        stack.pop_back();
        members.push_back(c);
        const int cx = c % W, cy = c / W;
        x0 = std::min(x0, cx), x1 = std::max(x1, cx);
        y0 = std::min(y0, cy), y1 = std::max(y1, cy);
        const Hsv& pc = hsv[c];
        for (int dy = -1; dy <= 1; ++dy) {
          const int qy = cy + dy;
          if (qy < 0 || qy >= H) continue;
          for (int dx = -1; dx <= 1; ++dx) {
            const int qx = cx + dx;
            if ((dx == 0 && dy == 0) || qx < 0 || qx >= W) continue;
            const int q = qy * W + qx;
            if (lab[q] != -1) continue;
            const Hsv& pq = hsv[q];
            // |img(q) - img(c)| < epsilon, and still (loosely) of the class' colour.
            if (hueDistance(pq.h, pc.h) < config.grow_hue_step &&
                std::abs(pq.s - pc.s) < config.grow_sat_step &&
                std::abs(pq.v - pc.v) < config.grow_val_step &&
                matches(pq, cls, config.grow_tolerance_scale)) {
              lab[q] = -3;
              stack.push_back(q);
            }
          }
        }
      }
      // 6.2.2 step 3: insignificant regions are deleted.
      const bool keep = static_cast<int>(members.size()) >= config.min_region_pixels;
      const int id = keep ? static_cast<int>(regions.size()) : kDiscarded;
      for (int m : members) lab[m] = id;
      if (keep) {
        ImageRegion r;
        r.id = id;
        r.class_index = static_cast<int>(ci);
        r.bbox = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
        r.pixels = static_cast<int>(members.size());
        regions.push_back(r);
      }
    }
  }
  for (int s = 0; s < W * H; ++s)
    if (lab[s] < 0) lab[s] = -1;
  if (labels_out) *labels_out = labels;
  return regions;
}

namespace {
// The points within `reach` of the component-wise median of pts.
std::vector<size_t> nearMedian(const std::vector<Eigen::Vector3d>& pts, double reach) {
  Eigen::Vector3d med;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> v(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) v[i] = pts[i][a];
    med[a] = median(v);
  }
  std::vector<size_t> idx;
  for (size_t i = 0; i < pts.size(); ++i)
    if ((pts[i] - med).norm() <= reach) idx.push_back(i);
  return idx;
}

// PCA plane (centroid *c, normal *n) of pts[*idx], refitted three times to the inliers
// (2.5 x MAD of the distances, at least plane_inlier); *idx keeps the inliers.
void fitInlierPlane(const std::vector<Eigen::Vector3d>& pts, const FeatureConfig& config,
                    std::vector<size_t>* idx, Eigen::Vector3d* c, Eigen::Vector3d* n) {
  for (int iter = 0; iter < 3; ++iter) {
    fitPlane(pts, *idx, c, n);
    std::vector<double> dist(idx->size());
    for (size_t j = 0; j < idx->size(); ++j) dist[j] = std::abs((pts[(*idx)[j]] - *c).dot(*n));
    const double thr = std::max(config.plane_inlier, 2.5 * 1.4826 * median(dist));
    std::vector<size_t> in;
    for (size_t j = 0; j < idx->size(); ++j)
      if (dist[j] <= thr) in.push_back((*idx)[j]);
    if (static_cast<int>(in.size()) < config.min_points) break;
    idx->swap(in);
  }
  fitPlane(pts, *idx, c, n);
}
}  // namespace

bool classifyRegion(const std::vector<Eigen::Vector3d>& pts, const ImageRegion& region,
                    const FeatureClassSpec& spec, const FeatureConfig& config,
                    GeometricFeature* feature, RegionDecision* decision) {
  RegionDecision d;
  d.region_id = region.id;
  d.class_index = region.class_index;
  auto reject = [&](const std::string& why) {
    d.accepted = false;
    d.reason = why;
    if (decision) *decision = d;
    return false;
  };
  if (static_cast<int>(pts.size()) < config.min_points) {
    return reject("only " + std::to_string(pts.size()) + " range points in the region");
  }
  // Surface of the region: PCA plane, then the inliers (robust: 2.5 x MAD of the distances).
  // Mixed pixels at silhouettes can carry far background points into a region: keep the
  // points within the model's size of the component-wise median first.
  std::vector<size_t> idx = nearMedian(pts, 0.75 * std::hypot(spec.width, spec.height) + 0.1);
  if (static_cast<int>(idx.size()) < config.min_points) {
    return reject("only " + std::to_string(idx.size()) + " range points near the region's centre");
  }
  Eigen::Vector3d c, n;
  fitInlierPlane(pts, config, &idx, &c, &n);
  if (n.dot(c) > 0.0) n = -n;  // normal faces the scanner
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d to_sensor(-c.x(), -c.y(), 0.0);
  if (to_sensor.norm() < 1e-6) return reject("region centred on the rotation axis' vertical");
  to_sensor.normalize();

  // Alg. 6.4 lines 3-6: side view -> view angle theta, virtual rotation to the front view.
  const double ratio =
      (static_cast<double>(region.bbox.width) / region.bbox.height) / (spec.width / spec.height);
  double theta = 0.0;
  const bool side = ratio < spec.ratio_threshold;
  if (side) {
    Eigen::Vector3d nh(n.x(), n.y(), 0.0);
    if (nh.norm() > 0.2) {  // a vertical enough surface has a defined view angle
      nh.normalize();
      theta = std::atan2(nh.cross(to_sensor).dot(up), nh.dot(to_sensor));
    }
  }
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(theta, up).toRotationMatrix();
  const Eigen::Vector3d lateral = up.cross(to_sensor);  // across the line of sight
  double lmin = 1e30, lmax = -1e30, zmin = 1e30, zmax = -1e30;
  for (size_t i : idx) {
    const Eigen::Vector3d q = rot * (pts[i] - c);  // front view about the centroid
    const double l = q.dot(lateral);
    lmin = std::min(lmin, l), lmax = std::max(lmax, l);
    zmin = std::min(zmin, q.z()), zmax = std::max(zmax, q.z());
  }
  // Alg. 6.4 lines 7-8: distance and 3D dimensions.
  const double w = lmax - lmin, h = zmax - zmin;
  const Eigen::Matrix3d back = rot.transpose();
  auto toRosi = [&](double l, double z) {
    return Eigen::Vector3d(c + back * (l * lateral + z * up));
  };
  const Eigen::Vector3d centre = toRosi(0.5 * (lmin + lmax), 0.5 * (zmin + zmax));
  const double dist = std::hypot(centre.x(), centre.y());
  d.width = w;
  d.height = h;
  d.distance = dist;
  d.view_angle = theta;
  std::ostringstream dims;
  dims.precision(3);
  dims << w << " x " << h << " m at " << dist << " m (model " << spec.width << " x " << spec.height
       << ")";
  if (dist < config.min_distance || dist > config.max_distance) {
    return reject("distance outside [" + std::to_string(config.min_distance) + ", " +
                  std::to_string(config.max_distance) + "] m: " + dims.str());
  }
  // Alg. 6.4 lines 9-12.
  if (std::abs(w - spec.width) > spec.width_tolerance ||
      std::abs(h - spec.height) > spec.height_tolerance) {
    return reject("size does not match " + spec.name + ": " + dims.str());
  }
  if (feature) {
    GeometricFeature& f = *feature;
    f.region_id = region.id;
    f.class_index = region.class_index;
    f.name = spec.name;
    f.landmark_class = spec.landmark_class;
    f.centre = centre;
    f.normal = n;
    f.corners = {toRosi(lmin, zmax), toRosi(lmax, zmax), toRosi(lmax, zmin), toRosi(lmin, zmin)};
    f.width = w;
    f.height = h;
    f.distance = dist;
    f.view_angle = theta;
    f.side_view = side;
    f.bbox = region.bbox;
    f.points = static_cast<int>(idx.size());
  }
  d.accepted = true;
  d.reason = spec.name + ": " + dims.str();
  if (decision) *decision = d;
  return true;
}

std::vector<GeometricFeature> extractGeometricFeatures(const cv::Mat& bgr,
                                                       const std::vector<FeatureClassSpec>& classes,
                                                       const FeatureConfig& config,
                                                       RangeImage* image,
                                                       std::vector<RegionDecision>* decisions) {
  std::vector<GeometricFeature> features;
  if (decisions) decisions->clear();
  cv::Mat labels;
  // Alg. 6.3 line 2.
  const std::vector<ImageRegion> regions = growRegions(bgr, classes, config, &labels);
  std::vector<char> candidate(regions.size(), 0);
  for (const ImageRegion& r : regions) {
    RegionDecision d;
    d.region_id = r.id;
    d.class_index = r.class_index;
    const bool border = r.bbox.x <= 0 || r.bbox.y <= 0 || r.bbox.x + r.bbox.width >= bgr.cols ||
                        r.bbox.y + r.bbox.height >= bgr.rows;
    if (config.reject_border_regions && border) {
      d.reason = "region touches the image border (feature not wholly in view)";
    } else if (r.bbox.width > r.bbox.height) {  // Alg. 6.3 lines 4-5
      d.reason = "region wider than tall in the image";
    } else {
      candidate[r.id] = 1;
      continue;
    }
    if (decisions) decisions->push_back(d);
  }
  // Alg. 6.3 line 7 "Fuse": the visible range points of each candidate region.
  std::vector<std::vector<size_t>> members(regions.size());
  RangeImage& img = *image;
  for (size_t k = 0; k < img.size(); ++k) {
    if (!img.coloured[k] || img.pixel_u[k] < 0.0f) continue;
    const int u = static_cast<int>(img.pixel_u[k]), v = static_cast<int>(img.pixel_v[k]);
    if (u >= labels.cols || v >= labels.rows) continue;
    const int id = labels.at<int>(v, u);
    if (id >= 0 && candidate[id]) {
      members[id].push_back(k);
      img.label[k] = id;
    }
  }
  // Alg. 6.3 line 8: classify.
  for (const ImageRegion& r : regions) {
    if (!candidate[r.id]) continue;
    std::vector<Eigen::Vector3d> pts;
    pts.reserve(members[r.id].size());
    for (size_t k : members[r.id]) pts.push_back(img.points[k].cast<double>());
    GeometricFeature f;
    RegionDecision d;
    if (classifyRegion(pts, r, classes[r.class_index], config, &f, &d)) features.push_back(f);
    if (decisions) decisions->push_back(d);
  }
  return features;
}

}  // namespace rosi
}  // namespace coop_mapping
