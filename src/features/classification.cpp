#include "coop_mapping/features/classification.h"

#include <algorithm>
#include <cmath>

#include "coop_mapping/features/detection.h"
#include "coop_mapping/features/sojka.h"

namespace coop_mapping {
namespace features {

namespace {

bool clippedX(const Hypothesis& h) { return h.clipped_left || h.clipped_right; }
bool clippedY(const Hypothesis& h) { return h.clipped_top || h.clipped_bottom; }

/// Disparity of a pair from the borders that neither image cuts (frame lines where found).
bool borderDisparity(const Hypothesis& l, const Hypothesis& r, double* dl, double* dr) {
  bool ok = false;
  *dl = *dr = std::nan("");
  if (!l.clipped_left && !r.clipped_left) {
    *dl = l.x0() - r.x0();
    ok = true;
  }
  if (!l.clipped_right && !r.clipped_right) {
    *dr = l.x1() - r.x1();
    ok = true;
  }
  return ok;
}

}  // namespace

std::vector<Correspondence> matchHypotheses(const std::vector<Hypothesis>& left,
                                            const std::vector<Hypothesis>& right,
                                            const StereoCamera& cam, const FeatureConfig& cfg) {
  const double d_min = cam.fx * cam.baseline / cfg.max_range;
  const double d_max = cam.fx * cam.baseline / cfg.min_range;
  std::vector<Correspondence> cands;
  for (size_t i = 0; i < left.size(); ++i) {
    const Hypothesis& l = left[i];
    for (size_t j = 0; j < right.size(); ++j) {
      const Hypothesis& r = right[j];
      if (l.region.class_index != r.region.class_index) continue;
      // Epipolar constraint (rectified: same rows) on the borders both images see.
      double dy = 1e9;
      if (!clippedY(l) && !clippedY(r)) dy = std::fabs(l.region.centroid.y - r.region.centroid.y);
      if (!l.clipped_top && !r.clipped_top) dy = std::min(dy, std::fabs(l.y0() - r.y0()));
      if (!l.clipped_bottom && !r.clipped_bottom) dy = std::min(dy, std::fabs(l.y1() - r.y1()));
      // A door within ~2.3 m fills the image height: the image cuts it at the top and the
      // bottom in both views (the same rows); the centroid row is the remaining evidence.
      if (dy > 1e8 && l.clipped_top && r.clipped_top && l.clipped_bottom && r.clipped_bottom)
        dy = std::fabs(l.region.centroid.y - r.region.centroid.y);
      if (dy > cfg.epipolar_tolerance) continue;
      double dl, dr, d;
      if (borderDisparity(l, r, &dl, &dr)) {
        d = std::isfinite(dl) ? dl : dr;
        if (std::isfinite(dl) && std::isfinite(dr)) d = 0.5 * (dl + dr);
      } else {
        d = l.region.centroid.x - r.region.centroid.x;
      }
      if (d < d_min - 2 || d > d_max + 2) continue;
      double dh = 0;
      if (!clippedY(l) && !clippedY(r)) {
        const double hl = l.y1() - l.y0(), hr = r.y1() - r.y0();
        dh = std::fabs(hl - hr);
        if (dh > 0.2 * std::max(hl, hr) + 3) continue;
      }
      const double np = std::fabs(l.region.pixels - r.region.pixels) /
                        std::max(1.0, double(std::max(l.region.pixels, r.region.pixels)));
      cands.push_back({static_cast<int>(i), static_cast<int>(j), dy + 0.5 * dh + 5.0 * np});
    }
  }
  std::sort(cands.begin(), cands.end(),
            [](const Correspondence& a, const Correspondence& b) { return a.cost < b.cost; });
  std::vector<bool> used_l(left.size(), false), used_r(right.size(), false);
  std::vector<Correspondence> out;
  for (const Correspondence& c : cands) {
    if (used_l[c.left] || used_r[c.right]) continue;
    used_l[c.left] = used_r[c.right] = true;
    out.push_back(c);
  }
  return out;
}

double visibility(double range, double visible_fraction, double reference_range) {
  const double near = range <= reference_range ? 1.0 : reference_range / range;
  return near * std::max(0.0, std::min(1.0, visible_fraction));
}

Rejection classifyPair(const Hypothesis& l, const Hypothesis& r, const StereoCamera& cam,
                       const FeatureConfig& cfg, StereoFeature* out) {
  const ClassPrior& prior = cfg.classes[l.region.class_index];
  out->class_index = l.region.class_index;
  out->cls = prior.cls;
  out->left = l;
  out->right = r;
  // Stage-3 filter: the filled-pixel ratio of the region.
  if (std::min(l.fill, r.fill) < prior.min_fill_ratio) return Rejection::FILL_RATIO;
  // Fig. 6.15b step 2: pixel ratio of the two views.
  const double nl = l.region.pixels + l.region.reflection_pixels;
  const double nr = r.region.pixels + r.region.reflection_pixels;
  if (std::min(nl, nr) / std::max(nl, nr) < cfg.min_pixel_ratio) return Rejection::PIXEL_RATIO;
  // Step 3: depth and dimension.
  double dl, dr;
  const bool borders = borderDisparity(l, r, &dl, &dr);
  double d;
  if (borders) {
    d = std::isfinite(dl) && std::isfinite(dr) ? 0.5 * (dl + dr) : std::isfinite(dl) ? dl : dr;
  } else {
    d = l.region.centroid.x - r.region.centroid.x;
  }
  if (!(d > 0)) return Rejection::OUT_OF_RANGE;
  const double z = cam.depth(d);
  if (z < cfg.min_range || z > cfg.max_range) return Rejection::OUT_OF_RANGE;
  const double ymid = 0.5 * (l.y0() + l.y1());
  const double ym0 = 0.5 * (l.topAt(l.x0()) + l.bottomAt(l.x0()));
  const double ym1 = 0.5 * (l.topAt(l.x1()) + l.bottomAt(l.x1()));
  double width, height, sigma_w = 0;
  if (std::isfinite(dl) && std::isfinite(dr) && dl > 0 && dr > 0) {
    // Both vertical borders seen: the width is the 3D distance of the two borders and the
    // height the mean of both borders' heights at their own depths (handles doors seen at
    // an angle on a side wall, whose top and bottom lines are slanted).
    const Eigen::Vector3d p0 = cam.triangulate(l.x0(), ym0, dl),
                          p1 = cam.triangulate(l.x1(), ym1, dr);
    width = (p0 - p1).norm();
    // Uncertainty of that width from the disparity noise (dP/dd = -P/d): large for a door
    // seen at a grazing angle, whose borders differ in depth.
    const Eigen::Vector3d u = (p0 - p1) / std::max(1e-9, width);
    sigma_w = cfg.disparity_sigma * std::hypot(u.dot(p0) / dl, u.dot(p1) / dr);
    height = 0.5 *
             ((l.bottomAt(l.x0()) - l.topAt(l.x0())) * cam.depth(dl) +
              (l.bottomAt(l.x1()) - l.topAt(l.x1())) * cam.depth(dr)) /
             cam.fy;
  } else {
    width = std::max(l.x1() - l.x0(), r.x1() - r.x0()) * z / cam.fx;
    height = std::max(l.y1() - l.y0(), r.y1() - r.y0()) * z / cam.fy;
  }
  out->disparity = d;
  out->width = width;
  out->height = height;
  const double fw = width / prior.width, fh = height / prior.height;
  const bool cut_w = clippedX(l) || clippedX(r), cut_h = clippedY(l) || clippedY(r);
  const double tol = prior.size_tolerance;
  // The width test allows two standard deviations of its own measurement.
  const double tol_w = tol + 2.0 * sigma_w / prior.width;
  if (fw > 1 + tol_w || fh > 1 + tol) return Rejection::WRONG_SIZE;
  if ((!cut_w && fw < 1 - tol_w) || (!cut_h && fh < 1 - tol)) return Rejection::WRONG_SIZE;
  // Visible part in the image that sees less of it (both images must show 3/4).
  const double vw = std::min(l.x1() - l.x0(), r.x1() - r.x0()) * z / cam.fx / prior.width;
  const double vh = std::min(l.y1() - l.y0(), r.y1() - r.y0()) * z / cam.fy / prior.height;
  const double vis_w = cut_w ? std::min({1.0, fw, vw}) : 1.0;
  const double vis_h = cut_h ? std::min({1.0, fh, vh}) : 1.0;
  out->visible_fraction = std::min(vis_w, vis_h);
  // "At least three quarters of the feature appear in both cameras" (6.4.2).
  if (vis_w < cfg.min_visible_fraction || vis_h < cfg.min_visible_fraction)
    return Rejection::NOT_VISIBLE_ENOUGH;
  // Class-specific structure (Fig. 6.13b / 6.14b).
  if (prior.needs_frame) {
    // Door frame: the left, right and top border lines (where the image does not cut them),
    // and the frame's outer edge beside at least two of them (one side of a door seen at a
    // grazing angle hides its frame behind the recess; a light frame on a light wall may
    // show a weak outer edge).
    // Deviation (recall on the simulated set): the frame is counted in the image that shows
    // more of it, and one outer edge suffices. The item shading of a door seen obliquely
    // makes its light frame as bright as the wall, so its outer edge vanishes on the sides
    // (measured: 2 of 3 outer edges failed on most doors beyond 35 deg); the inner border
    // lines (left, right, top) stay mandatory in both images.
    auto frame = [](const Hypothesis& h, int* sides, int* outer) {
      bool lines = true;
      *sides = *outer = 0;
      for (const auto& sf :
           {std::make_pair(h.clipped_left, &h.left), std::make_pair(h.clipped_right, &h.right),
            std::make_pair(h.clipped_top, &h.top)}) {
        if (sf.first) continue;
        ++*sides;
        lines = lines && sf.second->found;
        *outer += sf.second->found && sf.second->outer;
      }
      return lines;
    };
    int sides_l, outer_l, sides_r, outer_r;
    const bool lines = frame(l, &sides_l, &outer_l) && frame(r, &sides_r, &outer_r);
    const int outer = std::max(outer_l, outer_r);
    if (!lines || outer < std::min(1, std::min(sides_l, sides_r))) return Rejection::NO_FRAME;
  }
  if (prior.needs_knob && !(l.has_knob || r.has_knob)) return Rejection::NO_KNOB;
  if (prior.needs_cylinder && std::max(l.cylinder_score, r.cylinder_score) < cfg.cylinder_min_score)
    return Rejection::NOT_CYLINDER;
  const double u = 0.5 * (l.x0() + l.x1());
  out->point = cam.triangulate(u, ymid, d);
  out->covariance = cam.covariance(u, ymid, d, cfg.pixel_sigma, cfg.disparity_sigma);
  out->visibility =
      visibility(out->point.norm(), out->visible_fraction, cfg.visibility_reference_range);
  return Rejection::NONE;
}

namespace {

/// One upper corner of a door in one image: Sojka in the ROI around the frame-line
/// intersection, refined by intersecting the subpixel border lines.
bool cornerInImage(const Hypothesis& h, bool left_corner, const Preprocessed& pre,
                   const FeatureConfig& cfg, cv::Point2d* out, double* response) {
  if (left_corner ? (h.clipped_left || !h.left.found) : (h.clipped_right || !h.right.found))
    return false;
  if (h.clipped_top || !h.top.found) return false;
  const double px = left_corner ? h.x0() : h.x1(), py = h.topAt(px);
  const int r = cfg.corner_roi;
  const cv::Rect roi(static_cast<int>(std::lround(px)) - r, static_cast<int>(std::lround(py)) - r,
                     2 * r + 1, 2 * r + 1);
  SojkaParams sp;
  sp.radius = cfg.sojka_radius;
  sp.min_gradient = cfg.sojka_min_gradient;
  sp.min_apparency = cfg.sojka_min_apparency;
  sp.min_angle_dev = cfg.sojka_min_angle_dev;
  // Candidates only near the predicted intersection of the subpixel border lines (within
  // ~1 px of the corner; 4 px leaves margin for a rounded or noisy apex: 13 x 13 candidates
  // with the local-maximum margin instead of 15 x 15, the same corners on the 200-pair sets
  // of seeds 1-3: 139 / 168 / 176 with 4 px, 139 / 168 / 175 with 5 px).
  sp.candidate_window = std::min(4, static_cast<int>(std::ceil(0.6 * r)));
  const cv::Mat& img = pre.plane(h.edge_plane);
  const std::vector<SojkaCorner> corners = detectSojkaCorners(img, roi, sp);
  // Strongest corner near the predicted intersection.
  const SojkaCorner* best = nullptr;
  for (const SojkaCorner& c : corners) {
    if (std::hypot(c.position.x - px, c.position.y - py) > 0.6 * r) continue;
    if (!best || c.response > best->response) best = &c;
  }
  if (!best) return false;
  *out = best->position;
  *response = best->response;
  // Subpixel refinement: intersection of the vertical border line and the top border line,
  // each fitted to subpixel edge points near the corner.
  const int len_v = std::max(6, std::min(40, static_cast<int>(0.3 * (h.y1() - h.y0()))));
  const int len_h = std::max(6, std::min(40, static_cast<int>(0.3 * (h.x1() - h.x0()))));
  const int y_from = static_cast<int>(std::ceil(py)) + 3;
  double a1, b1, a2, b2;
  const int dir = left_corner ? +1 : -1;
  const int x_from = static_cast<int>(std::lround(px)) + dir * 3;
  if (!fitBorderLine(img, true, px, 0, dir, y_from, y_from + len_v, &a1, &b1)) return true;
  if (!fitBorderLine(img, false, h.top.at(0), h.top.slope, +1, x_from, x_from + dir * len_h, &a2,
                     &b2))
    return true;
  const double den = 1 - b1 * b2;
  if (std::fabs(den) < 1e-6) return true;
  const double x = (a1 + b1 * a2) / den, y = a2 + b2 * x;
  if (std::hypot(x - out->x, y - out->y) <= 1.5) *out = cv::Point2d(x, y);
  return true;
}

}  // namespace

Eigen::Vector3d leafCorner(const cv::Point2d& left, const cv::Point2d& right, bool right_corner,
                           const Eigen::Vector3d& along, double recess, const StereoCamera& cam) {
  const double d = left.x - right.x;
  const Eigen::Vector3d seen = cam.triangulate(left.x, 0.5 * (left.y + right.y), d);
  // Horizontal plane of the level camera: (x, z).
  Eigen::Vector2d a(along.x(), along.z());
  if (!(recess > 0) || !(d > 0) || !(a.norm() > 1e-9)) return seen;
  a.normalize();
  Eigen::Vector2d n(-a.y(), a.x());  // door normal ...
  const Eigen::Vector2d p(seen.x(), seen.z());
  if (n.dot(p) > 0) n = -n;                        // ... pointing at the camera
  const double sigma = right_corner ? 1.0 : -1.0;  // the edge's side along the wall
  const double o[2] = {0.0, cam.baseline};         // camera centres (x; z = 0)
  const double r[2] = {(left.x - cam.cx) / cam.fx,
                       (right.x - cam.cx) / cam.fx};  // dx/dz of the column rays
  const double v[2] = {left.y, right.y};
  // W = the edge's point on the wall face. Camera c sees W (its lateral position beyond the
  // edge: the opening hides the leaf's edge) or the leaf's edge L = W - recess n; either
  // lies on its column ray: x - r z = o  ->  wx - r wz = o + delta (n.x - r n.z).
  Eigen::Vector2d w = p;  // the seen point; its lateral position is the edge's either way
  int hidden_prev = -1;
  for (int it = 0; it < 3; ++it) {
    int hidden = 0;
    double delta[2];
    for (int c = 0; c < 2; ++c) {
      const bool h = sigma * (Eigen::Vector2d(o[c], 0.0) - w).dot(a) > 0;
      hidden |= h << c;
      delta[c] = h ? 0.0 : recess;
    }
    if (hidden == hidden_prev) break;
    hidden_prev = hidden;
    const double b0 = o[0] + delta[0] * (n.x() - r[0] * n.y());
    const double b1 = o[1] + delta[1] * (n.x() - r[1] * n.y());
    const double det = r[0] - r[1];  // = d / fx > 0
    const double wz = (b1 - b0) / det;
    w = Eigen::Vector2d(b0 + r[0] * wz, wz);
  }
  const Eigen::Vector2d l = w - recess * n;
  // Height: each image's corner row is the leaf's top edge (the line l + s a) where that
  // image's column ray meets it: o + t (r, 1) = l + s a; its depth there is t.
  double y = 0;
  for (int c = 0; c < 2; ++c) {
    const double den = a.y() * r[c] - a.x();
    const double t = std::fabs(den) > 1e-9 ? (a.y() * (l.x() - o[c]) - a.x() * l.y()) / den : l.y();
    y += 0.5 * (v[c] - cam.cy) * t / cam.fy;
  }
  return Eigen::Vector3d(l.x(), y, l.y());
}

namespace {

/// Horizontal direction of a door (left optical frame, from its left to its right border as
/// the image shows them) for leafCorner() when only one corner was found: the 3D points of
/// its two unclipped borders, else the slant of its top line at the corner `seen` (pixel
/// `px`): the image of the horizontal line seen + s a has the slope
/// dv/du = -fy Py az / (fx (ax Pz - Px az)).
bool doorAlong(const StereoFeature& f, const Eigen::Vector3d& seen, const StereoCamera& cam,
               Eigen::Vector3d* along) {
  const Hypothesis& l = f.left;
  const Hypothesis& r = f.right;
  if (!l.clipped_left && !r.clipped_left && !l.clipped_right && !r.clipped_right) {
    const double dl = l.x0() - r.x0(), dr = l.x1() - r.x1();
    if (dl > 0 && dr > 0) {
      const Eigen::Vector3d p0 = cam.triangulate(l.x0(), l.topAt(l.x0()), dl);
      const Eigen::Vector3d p1 = cam.triangulate(l.x1(), l.topAt(l.x1()), dr);
      *along = Eigen::Vector3d(p1.x() - p0.x(), 0, p1.z() - p0.z());
      return along->norm() > 0.2;
    }
  }
  if (!l.top.found || !(seen.y() < -0.1)) return false;  // a top line well above the camera
  const double s = l.top.slope;
  *along = Eigen::Vector3d(s * cam.fx * seen.x() - cam.fy * seen.y(), 0, s * cam.fx * seen.z());
  return along->norm() > 1e-9;
}

}  // namespace

std::vector<Corner> doorCorners(const StereoFeature& f, const Preprocessed& left,
                                const Preprocessed& right, const StereoCamera& cam,
                                const FeatureConfig& cfg) {
  std::vector<Corner> out;
  std::vector<bool> right_side;
  for (bool lc : {true, false}) {
    Corner c;
    double rl = 0, rr = 0;
    if (!cornerInImage(f.left, lc, left, cfg, &c.left, &rl)) continue;
    if (!cornerInImage(f.right, lc, right, cfg, &c.right, &rr)) continue;
    // Stereo correspondence of the corner: same row, disparity consistent with the feature.
    if (std::fabs(c.left.y - c.right.y) > 1.5) continue;
    c.disparity = c.left.x - c.right.x;
    if (!(c.disparity > 0) ||
        std::fabs(c.disparity - f.disparity) > std::max(3.0, 0.3 * f.disparity))
      continue;
    const double v = 0.5 * (c.left.y + c.right.y);
    c.response = std::min(rl, rr);
    c.seen = cam.triangulate(c.left.x, v, c.disparity);
    c.point = c.seen;
    c.covariance = cam.covariance(c.left.x, v, c.disparity, cfg.pixel_sigma, cfg.disparity_sigma);
    out.push_back(c);
    right_side.push_back(!lc);
  }
  // The landmark is the leaf's corner, a fixed point (the EKF maps it from every view):
  // where the opening's edge hides the leaf's edge, the corner seen lies on that edge, up to
  // the recess in front of the leaf and shifted with the view point (doc/features.md).
  // Choice: estimate the leaf's corner with the class prior (recess depth) rather than map
  // the opening's corner on the wall face: the top border every camera sees is the leaf's
  // top edge, and the vertical border is the leaf's own edge from the far side and in front
  // of the door, so only the near side's edge needs the model. The door's direction comes
  // from the two seen corners (one may lie on the wall face: <= 2.3 deg off for a 1 m door),
  // then once more from the two leaf corners.
  const double recess = f.class_index >= 0 && f.class_index < static_cast<int>(cfg.classes.size())
                            ? cfg.classes[f.class_index].recess_depth
                            : 0.0;
  if (recess > 0 && !out.empty()) {
    Eigen::Vector3d along;
    bool have = out.size() == 2 || doorAlong(f, out[0].seen, cam, &along);
    for (int pass = 0; have && pass < (out.size() == 2 ? 2 : 1); ++pass) {
      if (out.size() == 2) {
        const Eigen::Vector3d& p0 = pass == 0 ? out[0].seen : out[0].point;
        const Eigen::Vector3d& p1 = pass == 0 ? out[1].seen : out[1].point;
        along = Eigen::Vector3d(p1.x() - p0.x(), 0, p1.z() - p0.z());
      }
      std::vector<Eigen::Vector3d> leaf;
      for (size_t i = 0; i < out.size(); ++i)
        leaf.push_back(leafCorner(out[i].left, out[i].right, right_side[i], along, recess, cam));
      for (size_t i = 0; i < out.size(); ++i) out[i].point = leaf[i];
    }
  }
  return out;
}

}  // namespace features
}  // namespace coop_mapping
