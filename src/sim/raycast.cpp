// Ray casting in the extruded floor plan (see world.h).
//
// Walls: Amanatides-Woo DDA over the grid (exact cell-border distances), accelerated by
// jumps over a chessboard distance field: a free cell with chessboard distance k to the
// nearest solid cell lies in a free box of (2k-1)^2 cells, so from anywhere inside it the
// ray can advance k-1 cells without missing a wall. Floor, ceiling, door recesses and the
// vertical primitives (boxes, cylinders) are intersected analytically.
#include <cmath>
#include <limits>

#include "coop_mapping/sim/world.h"

namespace coop_mapping {
namespace sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Ray / yawed vertical box; returns the entry distance (> 1e-9) or +inf.
double hitBox(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
              Eigen::Vector3d* normal) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  const double rx = o.x() - p.centre.x(), ry = o.y() - p.centre.y();
  const double lo[3] = {c * rx + s * ry, -s * rx + c * ry, o.z()};
  const double ld[3] = {c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()};
  const double mn[3] = {-p.half_x, -p.half_y, p.z0};
  const double mx[3] = {p.half_x, p.half_y, p.z1};
  double tn = -kInf, tf = kInf;
  int axis = -1;
  double sign = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(ld[i]) < 1e-12) {
      if (lo[i] < mn[i] || lo[i] > mx[i]) return kInf;
      continue;
    }
    double t1 = (mn[i] - lo[i]) / ld[i], t2 = (mx[i] - lo[i]) / ld[i];
    double sg = -1.0;
    if (t1 > t2) {
      std::swap(t1, t2);
      sg = 1.0;
    }
    if (t1 > tn) {
      tn = t1;
      axis = i;
      sign = sg;
    }
    tf = std::min(tf, t2);
    if (tn > tf) return kInf;
  }
  if (tn <= 1e-9 || axis < 0) return kInf;  // behind, or the origin is inside
  if (normal) {
    if (axis == 2) {
      *normal = Eigen::Vector3d(0, 0, sign);
    } else {
      const double nx = axis == 0 ? sign : 0.0, ny = axis == 1 ? sign : 0.0;
      *normal = Eigen::Vector3d(c * nx - s * ny, s * nx + c * ny, 0.0);
    }
  }
  return tn;
}

// Ray / vertical cylinder with caps.
double hitCylinder(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                   Eigen::Vector3d* normal) {
  const double rx = o.x() - p.centre.x(), ry = o.y() - p.centre.y();
  const double r2 = p.radius * p.radius;
  double best = kInf;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-18) {
    const double b = 2.0 * (rx * d.x() + ry * d.y());
    const double cc = rx * rx + ry * ry - r2;
    const double disc = b * b - 4.0 * a * cc;
    if (disc >= 0.0) {
      const double t = (-b - std::sqrt(disc)) / (2.0 * a);
      if (t > 1e-9) {
        const double z = o.z() + t * d.z();
        if (z >= p.z0 && z <= p.z1) {
          best = t;
          if (normal)
            *normal = Eigen::Vector3d((rx + t * d.x()) / p.radius, (ry + t * d.y()) / p.radius, 0);
        }
      }
    }
  }
  if (std::abs(d.z()) > 1e-12) {
    const double zc = o.z() > p.z1 ? p.z1 : (o.z() < p.z0 ? p.z0 : std::nan(""));
    if (std::isfinite(zc)) {
      const double t = (zc - o.z()) / d.z();
      if (t > 1e-9 && t < best) {
        const double x = rx + t * d.x(), y = ry + t * d.y();
        if (x * x + y * y <= r2) {
          best = t;
          if (normal) *normal = Eigen::Vector3d(0, 0, zc == p.z1 ? 1.0 : -1.0);
        }
      }
    }
  }
  return best;
}

double hitPrimitive(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                    Eigen::Vector3d* normal) {
  return p.kind == Primitive::BOX ? hitBox(p, o, d, normal) : hitCylinder(p, o, d, normal);
}
}  // namespace

double World::dda(double x, double y, double dx, double dy, double t_max, int* face_axis, int* hx,
                  int* hy) const {
  const double inv = 1.0 / plan_.resolution;
  const double gx = (x - plan_.origin.x()) * inv, gy = (y - plan_.origin.y()) * inv;
  const double tmax_g = t_max * inv;
  const int W = plan_.width, H = plan_.height;
  if (!(std::isfinite(gx) && std::isfinite(gy))) {
    *face_axis = -1;
    return 0.0;
  }
  int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
  *hx = ix;
  *hy = iy;
  if (ix < 0 || iy < 0 || ix >= W || iy >= H || plan_.solid.data[iy * W + ix]) {
    *face_axis = -1;
    return 0.0;
  }
  if (dx == 0.0 && dy == 0.0) {
    *face_axis = -2;
    return t_max;
  }
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double idx = dx != 0.0 ? 1.0 / std::abs(dx) : kInf;
  const double idy = dy != 0.0 ? 1.0 / std::abs(dy) : kInf;
  double t = 0.0;
  double tmx = dx > 0 ? (ix + 1 - gx) * idx : (dx < 0 ? (gx - ix) * idx : kInf);
  double tmy = dy > 0 ? (iy + 1 - gy) * idy : (dy < 0 ? (gy - iy) * idy : kInf);
  const uint8_t* cheb = cheb_.data;
  const uint8_t* solid = plan_.solid.data;
  for (;;) {
    const int k = cheb[iy * W + ix];
    if (k >= 3) {
      const double tj = t + (k - 1);
      if (tj >= tmax_g) {
        *face_axis = -2;
        return t_max;
      }
      t = tj;
      const double px = gx + t * dx, py = gy + t * dy;
      ix = static_cast<int>(std::floor(px));
      iy = static_cast<int>(std::floor(py));
      tmx = dx > 0 ? t + (ix + 1 - px) * idx : (dx < 0 ? t + (px - ix) * idx : kInf);
      tmy = dy > 0 ? t + (iy + 1 - py) * idy : (dy < 0 ? t + (py - iy) * idy : kInf);
      continue;
    }
    int axis;
    if (tmx < tmy) {
      t = tmx;
      tmx += idx;
      ix += sx;
      axis = 0;
    } else {
      t = tmy;
      tmy += idy;
      iy += sy;
      axis = 1;
    }
    if (t >= tmax_g) {
      *face_axis = -2;
      return t_max;
    }
    if (ix < 0 || iy < 0 || ix >= W || iy >= H || solid[iy * W + ix]) {
      *face_axis = axis;
      *hx = ix;
      *hy = iy;
      return t * plan_.resolution;
    }
  }
}

double World::castRay(double x, double y, double angle, double max_range, int* face_axis) const {
  int axis, hx, hy;
  const double t = dda(x, y, std::cos(angle), std::sin(angle), max_range, &axis, &hx, &hy);
  if (face_axis) *face_axis = axis >= 0 ? axis : -1;
  return t;
}

void World::applyDoor(int hx, int hy, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                      RayHit* hit) const {
  if (hx < 0 || hy < 0 || hx >= plan_.width || hy >= plan_.height) return;
  const int id = door_mask_.at<int16_t>(hy, hx) - 1;
  if (id < 0) return;
  const Landmark& lm = landmarks_[static_cast<size_t>(id)];
  // The door at any yaw: its wall face is the fitted line through lm.position (normal n),
  // the leaf a plane `depth` behind it. A ray from the front that hits a wall cell of the
  // opening enters at the face plane (where the staircase of a wall at an angle is
  // smoothed out) and ends on the leaf; outside the leaf and inside the frame it ends on the
  // frame, flush with the face.
  const Eigen::Vector2d n(std::cos(lm.yaw), std::sin(lm.yaw));
  const Eigen::Vector2d d2(d.x(), d.y()), o2(o.x(), o.y());
  const double dn = d2.dot(n);
  if (dn > -1e-9) return;
  const double t_face = (lm.position - o2).dot(n) / dn;
  if (!(t_face > 0.0)) return;
  const Eigen::Vector3d p = o + t_face * d;
  const double s = (Eigen::Vector2d(p.x(), p.y()) - lm.position).dot(lm.alongWall());
  const double zr = p.z() - lm.z_min;
  if (std::abs(s) <= 0.5 * lm.width && zr >= 0.0 && zr <= lm.height) {
    hit->range = (lm.position - n * lm.depth - o2).dot(n) / dn;
    hit->material = Material::DOOR;
    hit->normal = Eigen::Vector3d(n.x(), n.y(), 0.0);
    hit->landmark_id = lm.id;
  } else if (lm.frame && std::abs(s) <= 0.5 * lm.width + lm.frame_width && zr >= 0.0 &&
             zr <= lm.height + lm.frame_width) {
    hit->range = t_face;
    hit->material = Material::DOOR_FRAME;
    hit->normal = Eigen::Vector3d(n.x(), n.y(), 0.0);
    hit->landmark_id = lm.id;
  }
}

RayHit World::castRayImpl(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range,
                          const Primitive* const* prims, size_t n_prims) const {
  RayHit hit;
  hit.range = max_range;
  double best = max_range;
  // Floor and ceiling.
  if (d.z() < -1e-12 && o.z() >= 0.0) {
    const double t = -o.z() / d.z();
    if (t < best) {
      best = t;
      hit.material = Material::FLOOR;
      hit.normal = Eigen::Vector3d(0, 0, 1);
    }
  } else if (d.z() > 1e-12 && o.z() <= wall_height_) {
    const double t = (wall_height_ - o.z()) / d.z();
    if (t < best) {
      best = t;
      hit.material = Material::CEILING;
      hit.normal = Eigen::Vector3d(0, 0, -1);
    }
  }
  // Walls (extruded floor plan).
  const double h = std::hypot(d.x(), d.y());
  if (h > 1e-12) {
    int axis, hx, hy;
    const double s = dda(o.x(), o.y(), d.x() / h, d.y() / h, best * h, &axis, &hx, &hy);
    if (axis != -2) {
      const double t = s / h;
      if (t <= best) {
        best = t;
        hit.range = t;
        hit.material = Material::WALL;
        hit.normal = axis == 0   ? Eigen::Vector3d(d.x() > 0 ? -1 : 1, 0, 0)
                     : axis == 1 ? Eigen::Vector3d(0, d.y() > 0 ? -1 : 1, 0)
                                 : Eigen::Vector3d(-d.x() / h, -d.y() / h, 0);
        if (axis >= 0) {
          applyDoor(hx, hy, o, d, &hit);
          best = hit.range;
        }
      }
    }
  }
  hit.range = best;
  // Vertical primitives.
  for (size_t i = 0; i < n_prims; ++i) {
    const Primitive& p = *prims[i];
    Eigen::Vector3d nrm = Eigen::Vector3d::Zero();
    const double t = hitPrimitive(p, o, d, &nrm);
    if (t < best) {
      best = t;
      hit.range = t;
      hit.material = p.material;
      hit.normal = nrm;
      hit.landmark_id = p.landmark_id;
      hit.robot_id = p.robot_id;
    }
  }
  if (hit.material == Material::NONE) hit.range = max_range;
  return hit;
}

RayHit World::castRay3d(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
                        const std::vector<Primitive>* extra) const {
  const double n = dir.norm();
  if (!(n > 0.0) || !origin.allFinite() || !dir.allFinite()) {
    RayHit none;
    none.range = max_range;
    return none;
  }
  std::vector<const Primitive*> prims;
  prims.reserve(landmark_prims_.size() + (extra ? extra->size() : 0));
  for (const auto& p : landmark_prims_) prims.push_back(&p);
  if (extra) {
    for (const auto& p : *extra) prims.push_back(&p);
  }
  return castRayImpl(origin, dir / n, max_range, prims.data(), prims.size());
}

RayHit World::castRay3d(const Eigen::Vector3d& origin, const Eigen::Vector3d& unit_dir,
                        double max_range, const std::vector<const Primitive*>& prims) const {
  return castRayImpl(origin, unit_dir, max_range, prims.data(), prims.size());
}

std::vector<const Primitive*> World::visiblePrimitives(const Eigen::Vector3d& origin,
                                                       const Eigen::Vector2d& forward,
                                                       double max_range,
                                                       const std::vector<Primitive>* extra) const {
  std::vector<const Primitive*> out;
  const Eigen::Vector2d o(origin.x(), origin.y());
  auto consider = [&](const Primitive& p) {
    const double ext = p.kind == Primitive::CYLINDER ? p.radius : std::hypot(p.half_x, p.half_y);
    const Eigen::Vector2d d = p.centre - o;
    const double dist = d.norm();
    if (dist - ext > max_range) return;
    if (forward.squaredNorm() > 0 && d.dot(forward) < -ext) return;
    if (dist <= ext + 2 * resolution()) {
      out.push_back(&p);
      return;
    }
    const Eigen::Vector2d side = Eigen::Vector2d(-d.y(), d.x()) / dist * ext;
    for (const Eigen::Vector2d& q :
         {p.centre, Eigen::Vector2d(p.centre + side), Eigen::Vector2d(p.centre - side)}) {
      const Eigen::Vector2d dq = q - o;
      const double n = dq.norm();
      const double t = castRay(o.x(), o.y(), std::atan2(dq.y(), dq.x()), n + 1.0);
      if (t >= n - ext - 2 * resolution()) {
        out.push_back(&p);
        return;
      }
    }
  };
  for (const auto& p : landmark_prims_) consider(p);
  if (extra) {
    for (const auto& p : *extra) consider(p);
  }
  return out;
}

RayHit World::castRay2d(double x, double y, double z, double angle, double max_range,
                        const std::vector<Primitive>* extra) const {
  std::vector<const Primitive*> prims;
  for (const auto& p : landmark_prims_) {
    if (p.z0 <= z && z <= p.z1) prims.push_back(&p);
  }
  if (extra) {
    for (const auto& p : *extra) {
      if (p.z0 <= z && z <= p.z1) prims.push_back(&p);
    }
  }
  return castRayImpl(Eigen::Vector3d(x, y, z),
                     Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0), max_range,
                     prims.data(), prims.size());
}

void World::planarScan(double x, double y, double z, double angle0, double increment, int n,
                       double max_range, const std::vector<Primitive>* extra, float* ranges,
                       Material* materials) const {
  // Only primitives cut by the scan plane can be hit by a horizontal ray.
  std::vector<const Primitive*> prim_list;
  prim_list.reserve(landmark_prims_.size() + (extra ? extra->size() : 0));
  auto add = [&](const Primitive& p) {
    if (p.z0 <= z && z <= p.z1) prim_list.push_back(&p);
  };
  for (const auto& p : landmark_prims_) add(p);
  if (extra) {
    for (const auto& p : *extra) add(p);
  }
  const Primitive* const* prims = prim_list.data();
  const size_t np = prim_list.size();
  const Eigen::Vector3d o(x, y, z);
  for (int i = 0; i < n; ++i) {
    const double a = angle0 + i * increment;
    const RayHit h =
        castRayImpl(o, Eigen::Vector3d(std::cos(a), std::sin(a), 0.0), max_range, prims, np);
    if (ranges) ranges[i] = static_cast<float>(h.range);
    if (materials) materials[i] = h.material;
  }
}

}  // namespace sim
}  // namespace coop_mapping
