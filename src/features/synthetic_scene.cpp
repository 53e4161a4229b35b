#include "coop_mapping/features/synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace coop_mapping {
namespace features {
namespace synth {

namespace {

/// One planar convex polygon to draw.
struct Poly {
  std::vector<Eigen::Vector3d> pts;  ///< world frame, counter-clockwise seen from the front
  Eigen::Vector3d normal;
  cv::Scalar bgr;
  bool emissive = false;
  int layer = 0;  ///< 0 floor/ceiling, 1 walls, 2 frames, 3 leaves/panels, 4 knobs, 5 objects
  double group_depth = 0;  ///< objects: distance of the object (far first)
  int order = 0;           ///< order within the group
  int id = 0;              ///< id-buffer value (0 = background)
};

const Eigen::Vector3d kLight = Eigen::Vector3d(-0.4, -0.3, 0.85).normalized();  // world: from above

cv::Scalar shade(const Poly& p, bool night) {
  double k = 1.0;
  if (!p.emissive) k = 0.55 + 0.45 * std::max(0.0, p.normal.dot(kLight));
  cv::Scalar c = p.bgr * (p.emissive ? 1.0 : std::min(1.0, k + 0.2));
  if (night) c = cv::Scalar(c[0] * 0.5, c[1] * 0.58, c[2] * 0.65);
  return c;
}

Poly quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
          const Eigen::Vector3d& d, const cv::Scalar& bgr, int layer) {
  Poly p;
  p.pts = {a, b, c, d};
  p.normal = (b - a).cross(d - a).normalized();
  p.bgr = bgr;
  p.layer = layer;
  return p;
}

/// A vertical rectangle on a plane with horizontal unit vector t (along the wall, to the
/// right when looking at the front) and normal n: centre-bottom c, from u0 to u1 along t,
/// z from z0 to z1, pushed out by `out` along n.
Poly wallRect(const Eigen::Vector2d& c, const Eigen::Vector2d& t, const Eigen::Vector2d& n,
              double u0, double u1, double z0, double z1, double out, const cv::Scalar& bgr,
              int layer) {
  auto P = [&](double u, double z) {
    const Eigen::Vector2d q = c + u * t + out * n;
    return Eigen::Vector3d(q.x(), q.y(), z);
  };
  // Counter-clockwise seen from the front (normal towards the viewer): bottom-left,
  // bottom-right, top-right, top-left with t pointing right.
  Poly p = quad(P(u0, z0), P(u1, z0), P(u1, z1), P(u0, z1), bgr, layer);
  p.normal = Eigen::Vector3d(n.x(), n.y(), 0);
  return p;
}

void addBox(const Box& b, int id, std::vector<Poly>* polys, int layer) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d h = 0.5 * b.size;
  auto V = [&](double sx, double sy, double sz) {
    return Eigen::Vector3d(b.centre + R * Eigen::Vector3d(sx * h.x(), sy * h.y(), sz * h.z()));
  };
  // Six faces, counter-clockwise seen from outside.
  const int faces[6][4][3] = {
      {{1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}},      // +x
      {{-1, 1, -1}, {-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}},  // -x
      {{1, 1, -1}, {-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}},      // +y
      {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}},  // -y
      {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},      // +z
      {{-1, 1, -1}, {1, 1, -1}, {1, -1, -1}, {-1, -1, -1}},  // -z
  };
  for (const auto& f : faces) {
    Poly p = quad(V(f[0][0], f[0][1], f[0][2]), V(f[1][0], f[1][1], f[1][2]),
                  V(f[2][0], f[2][1], f[2][2]), V(f[3][0], f[3][1], f[3][2]), b.bgr, layer);
    p.emissive = b.emissive;
    p.id = id;
    p.group_depth = 0;
    polys->push_back(p);
  }
}

struct Built {
  std::vector<Poly> polys;
  std::vector<Eigen::Vector3d> object_centres;  ///< per object group id (for the sort)
};

/// All polygons of the scene. Object ids: doors 1000+i (leaf), cylinders 2000+i, panels
/// (boxes) 3000+i; everything else id 1.
std::vector<Poly> buildScene(const Scene& s) {
  std::vector<Poly> polys;
  // Floor and ceiling: large quads around the walls' extent.
  double x0 = -30, x1 = 30, y0 = -30, y1 = 30;
  Poly floor = quad({x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}, s.floor_bgr, 0);
  floor.id = 1;
  polys.push_back(floor);
  Poly ceil = quad({x0, y1, s.ceiling_height}, {x1, y1, s.ceiling_height},
                   {x1, y0, s.ceiling_height}, {x0, y0, s.ceiling_height}, s.ceiling_bgr, 0);
  ceil.id = 1;
  ceil.order = 1;
  polys.push_back(ceil);
  for (const Wall& w : s.walls) {
    const Eigen::Vector2d t = (w.p1 - w.p0).normalized();
    const Eigen::Vector2d n(-t.y(), t.x());
    // Front side = left of p0->p1, so t points to the right of a viewer facing the front
    // only when t = n rotated by -90 deg: n = (-t.y, t.x) is left of t; viewer looks along
    // -n, their right is t rotated... use the explicit winding below.
    Poly p = wallRect(w.p0, t, n, 0, (w.p1 - w.p0).norm(), 0, w.height, 0, w.bgr, 1);
    p.id = 1;
    polys.push_back(p);
  }
  for (size_t i = 0; i < s.doors.size(); ++i) {
    const Door& d = s.doors[i];
    const Eigen::Vector2d n(std::cos(d.normal_yaw), std::sin(d.normal_yaw));
    // Seen from the front (looking along -n), "right" is -n rotated by -90 deg.
    const Eigen::Vector2d t(-n.y(), n.x());
    const double hw = 0.5 * d.width;
    Poly fr = wallRect(d.centre, t, n, -hw - d.frame, hw + d.frame, 0, d.height + d.frame, 0.004,
                       d.frame_bgr, 2);
    fr.id = 1;
    polys.push_back(fr);
    Poly leaf = wallRect(d.centre, t, n, -hw, hw, 0, d.height, 0.008, d.leaf_bgr, 3);
    leaf.id = 1000 + static_cast<int>(i);
    polys.push_back(leaf);
    if (d.knob) {
      const double ku = hw - 0.10, kz = 1.0, kr = 0.035;
      Poly k = wallRect(d.centre, t, n, ku - kr, ku + kr, kz - kr, kz + kr, 0.012,
                        cv::Scalar(80, 80, 90), 4);  // dark metal
      k.id = 1000 + static_cast<int>(i);
      polys.push_back(k);
    }
  }
  for (size_t i = 0; i < s.boxes.size(); ++i) {
    const size_t before = polys.size();
    addBox(s.boxes[i], 3000 + static_cast<int>(i), &polys, 5);
    for (size_t k = before; k < polys.size(); ++k) polys[k].group_depth = 0;
  }
  for (const Robot& r : s.robots)
    for (const Box& b : robotBoxes(r)) addBox(b, 1, &polys, 5);
  for (size_t i = 0; i < s.cylinders.size(); ++i) {
    const Cylinder& c = s.cylinders[i];
    const int n = 32;
    for (int k = 0; k < n; ++k) {
      const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * (k + 1) / n;
      const Eigen::Vector3d p0(c.centre.x() + c.radius * std::cos(a0),
                               c.centre.y() + c.radius * std::sin(a0), c.z0);
      const Eigen::Vector3d p1(c.centre.x() + c.radius * std::cos(a1),
                               c.centre.y() + c.radius * std::sin(a1), c.z0);
      const Eigen::Vector3d up(0, 0, c.height);
      Poly f = quad(p0, p1, p1 + up, p0 + up, c.bgr, 5);
      const double am = 0.5 * (a0 + a1);
      f.normal = Eigen::Vector3d(std::cos(am), std::sin(am), 0);
      f.id = 2000 + static_cast<int>(i);
      f.order = 0;
      polys.push_back(f);
    }
    // Top cap as a polygon.
    Poly top;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      top.pts.emplace_back(c.centre.x() + c.radius * std::cos(a),
                           c.centre.y() + c.radius * std::sin(a), c.z0 + c.height);
    }
    top.normal = Eigen::Vector3d::UnitZ();
    top.bgr = c.bgr;
    top.layer = 5;
    top.id = 2000 + static_cast<int>(i);
    top.order = 1;
    polys.push_back(top);
  }
  return polys;
}

/// Sutherland-Hodgman clip of a camera-frame polygon against z >= near.
std::vector<Eigen::Vector3d> clipNear(const std::vector<Eigen::Vector3d>& in, double near) {
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector3d& a = in[i];
    const Eigen::Vector3d& b = in[(i + 1) % in.size()];
    const bool ia = a.z() >= near, ib = b.z() >= near;
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double t = (near - a.z()) / (b.z() - a.z());
      out.push_back(a + t * (b - a));
    }
  }
  return out;
}

/// Object centre used by the painter's sort of free objects.
Eigen::Vector3d polyCentre(const Poly& p) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& q : p.pts) c += q;
  return c / static_cast<double>(p.pts.size());
}

/// Draws the polygons into `img` (colour) or `ids` (CV_32S) at scale (sx, sy).
void rasterize(std::vector<Poly> polys, const StereoCamera& cam,
               const Eigen::Isometry3d& world_T_cam, int sx, int sy, int offset_x, int offset_y,
               bool night, cv::Mat* img, cv::Mat* ids) {
  const Eigen::Isometry3d cam_T_world = world_T_cam.inverse();
  const Eigen::Vector3d eye = world_T_cam.translation();
  // Group depth of free objects: distance of their id group centre (per id; robots' and
  // other id-1 boxes per polygon group of six faces).
  std::vector<double> depth(polys.size(), 0);
  for (size_t i = 0; i < polys.size(); ++i) depth[i] = (polyCentre(polys[i]) - eye).norm();
  // Free objects: all polygons of one object share the depth of the object's centre.
  for (size_t i = 0; i < polys.size();) {
    if (polys[i].layer != 5) {
      ++i;
      continue;
    }
    size_t j = i;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    // A box has six consecutive faces; a cylinder its facets and cap (same id).
    const bool box = polys[i].pts.size() == 4 && polys[i].id < 2000;
    const size_t n = box ? 6 : 0;
    if (box) {
      j = i + n;
    } else {
      while (j < polys.size() && polys[j].layer == 5 && polys[j].id == polys[i].id) ++j;
    }
    for (size_t k = i; k < j; ++k) c += polyCentre(polys[k]);
    const double d = (c / static_cast<double>(j - i) - eye).norm();
    for (size_t k = i; k < j; ++k) polys[k].group_depth = d;
    i = j;
  }
  std::vector<size_t> order(polys.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const Poly& pa = polys[a];
    const Poly& pb = polys[b];
    if (pa.layer != pb.layer) return pa.layer < pb.layer;
    if (pa.layer == 5 && pa.group_depth != pb.group_depth) return pa.group_depth > pb.group_depth;
    if (pa.layer == 1) return depth[a] > depth[b];
    return pa.order < pb.order;
  });
  const int shift = 4;
  const double scale = 1 << shift;
  for (size_t oi : order) {
    const Poly& p = polys[oi];
    // Back-face culling (the viewer must be on the front side).
    if (p.normal.dot(eye - p.pts[0]) <= 0) continue;
    std::vector<Eigen::Vector3d> cp;
    for (const auto& q : p.pts) cp.push_back(cam_T_world * q);
    cp = clipNear(cp, 0.05);
    if (cp.size() < 3) continue;
    std::vector<cv::Point> px;
    for (const auto& q : cp) {
      // Pixel-centre convention: pixel (u, v) covers [u-0.5, u+0.5); in the supersampled
      // grid pixel i covers [i, i+1) of scaled coordinates.
      const double u = (cam.fx * q.x() / q.z() + cam.cx + 0.5 + offset_x) * sx;
      const double v = (cam.fy * q.y() / q.z() + cam.cy + 0.5 + offset_y) * sy;
      // fillConvexPoly samples pixel centres; subtract half a supersample.
      px.emplace_back(static_cast<int>(std::lround((u - 0.5) * scale)),
                      static_cast<int>(std::lround((v - 0.5) * scale)));
    }
    if (img) cv::fillConvexPoly(*img, px, shade(p, night), cv::LINE_8, shift);
    if (ids) cv::fillConvexPoly(*ids, px, cv::Scalar(p.id), cv::LINE_8, shift);
  }
}

void renderOne(const Scene& s, const std::vector<Poly>& polys, const StereoCamera& cam,
               const Eigen::Isometry3d& world_T_cam, const RenderOptions& opt, cv::Mat* out,
               uint64_t seed) {
  const int sx = std::max(1, opt.supersample_x), sy = std::max(1, opt.supersample_y);
  cv::Mat big(cam.height * sy, cam.width * sx, CV_8UC3, cv::Scalar(0, 0, 0));
  rasterize(polys, cam, world_T_cam, sx, sy, 0, 0, s.night, &big, nullptr);
  if (sx == 1 && sy == 1) {
    *out = big;
  } else {
    cv::resize(big, *out, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_AREA);
  }
  // Specular highlights on doors: a soft blend towards white around the leaf centre.
  const Eigen::Isometry3d cam_T_world = world_T_cam.inverse();
  for (const Door& d : s.doors) {
    if (!d.highlight) continue;
    const Eigen::Vector2d n(std::cos(d.normal_yaw), std::sin(d.normal_yaw));
    const Eigen::Vector3d c =
        cam_T_world *
        Eigen::Vector3d(d.centre.x() + 0.01 * n.x(), d.centre.y() + 0.01 * n.y(), 0.55 * d.height);
    if (c.z() < 0.2 || n.dot(world_T_cam.translation().head<2>() - d.centre) <= 0) continue;
    const double u = cam.fx * c.x() / c.z() + cam.cx, v = cam.fy * c.y() / c.z() + cam.cy;
    const double sig = cam.fx * 0.12 / c.z();
    const int r = static_cast<int>(3 * sig) + 1;
    for (int y = std::max(0, int(v) - r); y < std::min(out->rows, int(v) + r + 1); ++y)
      for (int x = std::max(0, int(u) - r); x < std::min(out->cols, int(u) + r + 1); ++x) {
        const double a =
            0.75 * std::exp(-((x - u) * (x - u) + (y - v) * (y - v)) / (2 * sig * sig));
        cv::Vec3b& p = out->at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<uint8_t>(p[k] + a * (255 - p[k]));
      }
  }
  if (s.noise_sigma > 0) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> N(0, s.noise_sigma);
    for (int y = 0; y < out->rows; ++y) {
      cv::Vec3b* row = out->ptr<cv::Vec3b>(y);
      for (int x = 0; x < out->cols; ++x)
        for (int k = 0; k < 3; ++k) row[x][k] = cv::saturate_cast<uint8_t>(row[x][k] + N(rng));
    }
  }
}

}  // namespace

Eigen::Isometry3d opticalPose(double x, double y, double z, double yaw) {
  // Optical frame: z forward (heading), x right, y down.
  Eigen::Matrix3d R;
  const Eigen::Vector3d fwd(std::cos(yaw), std::sin(yaw), 0);
  const Eigen::Vector3d right(std::sin(yaw), -std::cos(yaw), 0);
  const Eigen::Vector3d down(0, 0, -1);
  R.col(0) = right;
  R.col(1) = down;
  R.col(2) = fwd;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

std::vector<Box> robotBoxes(const Robot& r) {
  // odete2_slave.urdf: body box 0.70 x 0.55 x 0.40 at (0.05, 0, 0.25); 12 cm cubes at
  // (0, +-0.22, 1.10) green and (0.32, 0, 1.10) yellow; a thin mast carries them.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(r.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto W = [&](double x, double y, double z) {
    return Eigen::Vector3d(Eigen::Vector3d(r.x, r.y, 0) + R * Eigen::Vector3d(x, y, z));
  };
  std::vector<Box> out;
  Box body{W(0.05, 0, 0.25), Eigen::Vector3d(0.70, 0.55, 0.40), r.theta, cv::Scalar(150, 150, 150),
           false};
  out.push_back(body);
  const cv::Scalar green(0, 204, 0), yellow(0, 230, 255);
  out.push_back({W(0, 0.22, 1.10), Eigen::Vector3d(0.12, 0.12, 0.12), r.theta, green, true});
  out.push_back({W(0, -0.22, 1.10), Eigen::Vector3d(0.12, 0.12, 0.12), r.theta, green, true});
  out.push_back({W(0.32, 0, 1.10), Eigen::Vector3d(0.12, 0.12, 0.12), r.theta, yellow, true});
  return out;
}

void render(const Scene& scene, const StereoCamera& cam, const Eigen::Isometry3d& world_T_left,
            cv::Mat* left, cv::Mat* right, const RenderOptions& opt) {
  const std::vector<Poly> polys = buildScene(scene);
  Eigen::Isometry3d world_T_right = world_T_left;
  world_T_right.translation() += world_T_left.linear() * Eigen::Vector3d(cam.baseline, 0, 0);
  if (left) renderOne(scene, polys, cam, world_T_left, opt, left, scene.seed * 2 + 1);
  if (right) renderOne(scene, polys, cam, world_T_right, opt, right, scene.seed * 2 + 2);
}

std::vector<Truth> groundTruth(const Scene& scene, const StereoCamera& cam,
                               const Eigen::Isometry3d& world_T_left) {
  const std::vector<Poly> polys = buildScene(scene);
  std::vector<Truth> out;
  Eigen::Isometry3d world_T_right = world_T_left;
  world_T_right.translation() += world_T_left.linear() * Eigen::Vector3d(cam.baseline, 0, 0);
  const Eigen::Isometry3d left_T_world = world_T_left.inverse();
  // Id buffers of the full scene (occlusion) and of each object alone on a canvas three
  // times the image (its unclipped, unoccluded projected area).
  cv::Mat ids_l(cam.height, cam.width, CV_32S, cv::Scalar(0)), ids_r = ids_l.clone();
  rasterize(polys, cam, world_T_left, 1, 1, 0, 0, false, nullptr, &ids_l);
  rasterize(polys, cam, world_T_right, 1, 1, 0, 0, false, nullptr, &ids_r);
  auto fraction = [&](int id, const Eigen::Isometry3d& T, const cv::Mat& ids, cv::Rect* bbox) {
    std::vector<Poly> alone;
    for (const Poly& p : polys)
      if (p.id == id) alone.push_back(p);
    cv::Mat canvas(3 * cam.height, 3 * cam.width, CV_32S, cv::Scalar(0));
    rasterize(alone, cam, T, 1, 1, cam.width, cam.height, false, nullptr, &canvas);
    const double full = cv::countNonZero(canvas == id);
    const cv::Mat vis = (ids == id);
    const double seen = cv::countNonZero(vis);
    if (bbox) *bbox = seen > 0 ? cv::boundingRect(vis) : cv::Rect();
    return full > 0 ? seen / full : 0.0;
  };
  for (size_t i = 0; i < scene.doors.size(); ++i) {
    const Door& d = scene.doors[i];
    const Eigen::Vector2d n(std::cos(d.normal_yaw), std::sin(d.normal_yaw));
    const Eigen::Vector2d t(-n.y(), n.x());  // to the right seen from the front
    Truth tr;
    tr.cls = FeatureClass::DOOR;
    tr.index = static_cast<int>(i);
    const Eigen::Vector2d c = d.centre + 0.008 * n;
    tr.centre_cam = left_T_world * Eigen::Vector3d(c.x(), c.y(), 0.5 * d.height);
    const Eigen::Vector2d ul = c - 0.5 * d.width * t, ur = c + 0.5 * d.width * t;
    tr.corner_ul = left_T_world * Eigen::Vector3d(ul.x(), ul.y(), d.height);
    tr.corner_ur = left_T_world * Eigen::Vector3d(ur.x(), ur.y(), d.height);
    tr.range = tr.centre_cam.norm();
    const int id = 1000 + static_cast<int>(i);
    tr.visible_left = fraction(id, world_T_left, ids_l, &tr.bbox_left);
    tr.visible_right = fraction(id, world_T_right, ids_r, nullptr);
    out.push_back(tr);
  }
  for (size_t i = 0; i < scene.cylinders.size(); ++i) {
    const Cylinder& c = scene.cylinders[i];
    Truth tr;
    tr.cls = c.cls;
    tr.index = static_cast<int>(i);
    tr.centre_cam =
        left_T_world * Eigen::Vector3d(c.centre.x(), c.centre.y(), c.z0 + 0.5 * c.height);
    tr.range = tr.centre_cam.norm();
    const int id = 2000 + static_cast<int>(i);
    tr.visible_left = fraction(id, world_T_left, ids_l, &tr.bbox_left);
    tr.visible_right = fraction(id, world_T_right, ids_r, nullptr);
    out.push_back(tr);
  }
  return out;
}

}  // namespace synth
}  // namespace features
}  // namespace coop_mapping
