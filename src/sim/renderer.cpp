// 2.5D renderer of the simulated cameras (see renderer.h for the method and conventions).
#include "coop_mapping/sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

namespace coop_mapping {
namespace sim {

CameraIntrinsics CameraIntrinsics::centred(int width, int height, double f) {
  CameraIntrinsics K;
  K.width = width;
  K.height = height;
  K.fx = K.fy = f;
  K.cx = 0.5 * (width - 1);
  K.cy = 0.5 * (height - 1);
  return K;
}

StereoProjection stereoProjection(const CameraIntrinsics& K, double baseline) {
  StereoProjection p;
  p.left = {K.fx, 0, K.cx, 0, 0, K.fy, K.cy, 0, 0, 0, 1, 0};
  p.right = p.left;
  p.right[3] = -K.fx * baseline;  // Tx = -f B
  return p;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr uint16_t kRobotIdBase = 10000;

struct Colour {
  float b, g, r;
};
Colour fromRgb(const Rgb& c) { return Colour{float(c.b), float(c.g), float(c.r)}; }

// One vertical item drawn per column.
struct Item {
  Primitive prim;
  Colour colour;
  Colour top;
  float tolerance = 0.0f;  ///< allowed depth behind the wall face
  int door = -1;           ///< door parts: seen where the wall is hit inside the door opening
  double door_half = 0.0;  ///< half width of that opening (m)
  uint16_t id = 0;
  double group_key = 0.0;  ///< distance of the group (landmark / robot), drawn far to near
  double item_key = 0.0;   ///< order inside the group (larger first)
};

// Shared Gaussian noise table (N(0,1) * 8 in int8), built once.
const std::vector<int8_t>& noiseTable() {
  static const std::vector<int8_t> table = [] {
    std::vector<int8_t> t(1 << 22);
    std::mt19937 rng(12345);
    std::normal_distribution<double> g(0.0, 8.0);
    for (auto& e : t) e = static_cast<int8_t>(std::clamp(std::lround(g(rng)), -127L, 127L));
    return t;
  }();
  return table;
}

inline uint8_t sat(float v) { return static_cast<uint8_t>(v < 0.f ? 0.f : (v > 255.f ? 255.f : v)); }

// 2D entry/exit depths of the column ray c + t d (d unnormalised) through a footprint.
bool intersect2d(const Primitive& p, const Eigen::Vector2d& c, const Eigen::Vector2d& d,
                 double* t_in, double* t_out, Eigen::Vector2d* normal) {
  if (p.kind == Primitive::CYLINDER) {
    const Eigen::Vector2d r = c - p.centre;
    const double a = d.squaredNorm(), b = 2.0 * r.dot(d), cc = r.squaredNorm() - p.radius * p.radius;
    const double disc = b * b - 4 * a * cc;
    if (disc < 0) return false;
    const double sq = std::sqrt(disc);
    *t_in = (-b - sq) / (2 * a);
    *t_out = (-b + sq) / (2 * a);
    *normal = (r + *t_in * d) / p.radius;
    return true;
  }
  const double cs = std::cos(p.yaw), sn = std::sin(p.yaw);
  const Eigen::Vector2d r = c - p.centre;
  const double lo[2] = {cs * r.x() + sn * r.y(), -sn * r.x() + cs * r.y()};
  const double ld[2] = {cs * d.x() + sn * d.y(), -sn * d.x() + cs * d.y()};
  const double h[2] = {p.half_x, p.half_y};
  double tn = -kInf, tf = kInf;
  int axis = 0;
  double sign = 0;
  for (int i = 0; i < 2; ++i) {
    if (std::abs(ld[i]) < 1e-12) {
      if (std::abs(lo[i]) > h[i]) return false;
      continue;
    }
    double t1 = (-h[i] - lo[i]) / ld[i], t2 = (h[i] - lo[i]) / ld[i];
    double sg = -1;
    if (t1 > t2) {
      std::swap(t1, t2);
      sg = 1;
    }
    if (t1 > tn) {
      tn = t1;
      axis = i;
      sign = sg;
    }
    tf = std::min(tf, t2);
  }
  if (tn > tf) return false;
  *t_in = tn;
  *t_out = tf;
  const double nx = axis == 0 ? sign : 0.0, ny = axis == 1 ? sign : 0.0;
  *normal = Eigen::Vector2d(cs * nx - sn * ny, sn * nx + cs * ny);
  return true;
}

}  // namespace

bool Renderer::project(const Eigen::Isometry3d& T, const CameraIntrinsics& K,
                       const Eigen::Vector3d& pw, cv::Point2d* px, double* depth) {
  // Level camera: use the heading of the optical axis only (see renderer.h).
  const Eigen::Vector3d zc = T.linear().col(2);
  const double psi = std::atan2(zc.y(), zc.x());
  const Eigen::Vector3d c = T.translation();
  const Eigen::Vector3d d = pw - c;
  const double Z = std::cos(psi) * d.x() + std::sin(psi) * d.y();
  const double X = std::sin(psi) * d.x() - std::cos(psi) * d.y();
  const double Y = -d.z();
  if (depth) *depth = Z;
  if (Z <= 1e-6) return false;
  *px = cv::Point2d(K.fx * X / Z + K.cx, K.fy * Y / Z + K.cy);
  return true;
}

void Renderer::render(const Eigen::Isometry3d& T, const CameraIntrinsics& K,
                      const RenderOptions& opt, const std::vector<Primitive>* extra,
                      RenderOutput* out) const {
  const int W = K.width, H = K.height;
  if (out->image.rows != H || out->image.cols != W || out->image.type() != CV_8UC3) {
    out->image.create(H, W, CV_8UC3);
  }
  const bool gt = opt.ground_truth;
  if (gt) {
    out->ids.create(H, W, CV_16U);
    out->ids.setTo(0);
  } else {
    out->ids.release();
  }
  out->landmarks.clear();
  out->robots.clear();

  const Eigen::Vector3d zc = T.linear().col(2);
  const double psi = std::atan2(zc.y(), zc.x());
  const Eigen::Vector2d c(T.translation().x(), T.translation().y());
  const Eigen::Vector2d fwd(std::cos(psi), std::sin(psi)), right(std::sin(psi), -std::cos(psi));
  const double hc = T.translation().z();
  const double Hw = world_.wallHeight();
  const float gain = static_cast<float>(opt.brightness * (opt.night ? 0.45 : 1.0));
  auto atten = [&](double Z) -> float {
    return opt.night ? gain / static_cast<float>(1.0 + 0.02 * Z * Z)
                     : gain / static_cast<float>(1.0 + 0.012 * Z);
  };

  // Walls: one 2D ray per column.
  std::vector<double> zw(W);
  std::vector<Eigen::Vector2d> dirs(W);
  std::vector<Colour> wall_col(W);
  const Colour wall_base{185, 200, 208};
  for (int u = 0; u < W; ++u) {
    const Eigen::Vector2d d = fwd + ((u - K.cx) / K.fx) * right;
    dirs[u] = d;
    const double n = d.norm();
    int axis = -1;
    const double t = world_.castRay(c.x(), c.y(), std::atan2(d.y(), d.x()), opt.max_range, &axis);
    zw[u] = axis >= 0 ? t / n : kInf;
    if (t == 0.0) zw[u] = 0.0;
    const Eigen::Vector2d p = c + (t / n) * d;
    const double s = axis == 0 ? p.y() : p.x();
    // Wall panels of 1.2 m with slightly different shades (texture for stereo matching).
    const uint32_t panel = static_cast<uint32_t>(static_cast<int64_t>(std::floor(s / 1.2)) * 2654435761u);
    const float tex = 0.96f + 0.08f * static_cast<float>((panel >> 16) & 0xff) / 255.0f;
    const float shade = (axis == 0 ? 0.80f : 1.0f) * tex * atten(zw[u]);
    wall_col[u] = Colour{wall_base.b * shade, wall_base.g * shade, wall_base.r * shade};
  }

  // Background: floor / wall / ceiling, row-major.
  const Colour floor_a{120, 130, 140}, floor_b{100, 110, 118}, ceil_base{225, 228, 230};
  for (int v = 0; v < H; ++v) {
    const double yv = (v - K.cy) / K.fy;
    uint8_t* row = out->image.ptr<uint8_t>(v);
    // Floor and ceiling depths depend on the row only.
    const double zf = yv > 1e-9 ? hc / yv : kInf;
    const double zcl = yv < -1e-9 ? (Hw - hc) / -yv : kInf;
    const float af = atten(zf), ac = atten(zcl);
    const bool far_floor = zf > 12.0;
    Colour fa{floor_a.b * af, floor_a.g * af, floor_a.r * af};
    Colour fb{floor_b.b * af, floor_b.g * af, floor_b.r * af};
    if (far_floor) fa = fb = Colour{0.5f * (fa.b + fb.b), 0.5f * (fa.g + fb.g), 0.5f * (fa.r + fb.r)};
    const Colour cc{ceil_base.b * ac, ceil_base.g * ac, ceil_base.r * ac};
    for (int u = 0; u < W; ++u) {
      const double z = hc - yv * zw[u];
      Colour col;
      if (z < 0.0) {
        if (far_floor) {
          col = fa;
        } else {
          const Eigen::Vector2d q = c + zf * dirs[u];
          const int parity = (static_cast<int>(std::floor(q.x() * 2.0)) + static_cast<int>(std::floor(q.y() * 2.0))) & 1;
          col = parity ? fa : fb;
        }
      } else if (z > Hw) {
        col = cc;
      } else if (z < 0.10) {
        col = Colour{wall_col[u].b * 0.35f, wall_col[u].g * 0.35f, wall_col[u].r * 0.35f};  // baseboard
      } else {
        col = wall_col[u];
      }
      row[3 * u] = sat(col.b);
      row[3 * u + 1] = sat(col.g);
      row[3 * u + 2] = sat(col.r);
    }
  }

  // Items: landmark parts, door frames and leaves, other robots.
  std::vector<Item> items;
  auto distTo = [&](const Eigen::Vector2d& p) { return (p - c).norm(); };
  for (const auto& lm : world_.landmarks()) {
    if (lm.type != LandmarkType::DOOR) continue;
    const Eigen::Vector2d n(std::cos(lm.yaw), std::sin(lm.yaw));
    const double key = distTo(lm.position);
    if (lm.frame) {
      Item f;
      f.prim.kind = Primitive::BOX;
      f.prim.centre = lm.position + n * 0.004;
      f.prim.yaw = lm.yaw;
      f.prim.half_x = 0.004;
      f.prim.half_y = 0.5 * lm.width + lm.frame_width;
      f.prim.z0 = lm.z_min;
      f.prim.z1 = lm.z_min + lm.height + lm.frame_width;
      f.colour = f.top = fromRgb(lm.frame_colour);
      f.tolerance = 0.02f;
      f.door = lm.id;
      f.door_half = 0.5 * lm.width + lm.frame_width;
      f.id = static_cast<uint16_t>(1 + lm.id);
      f.group_key = key;
      f.item_key = 3;
      items.push_back(f);
    }
    Item l;
    l.prim.kind = Primitive::BOX;
    l.prim.centre = lm.position - n * (lm.depth - 0.003);
    l.prim.yaw = lm.yaw;
    l.prim.half_x = 0.003;
    l.prim.half_y = 0.5 * lm.width;
    l.prim.z0 = lm.z_min;
    l.prim.z1 = lm.z_min + lm.height;
    l.colour = l.top = fromRgb(lm.colour);
    l.tolerance = 0.02f;
    l.door = lm.id;
    l.door_half = 0.5 * lm.width;
    l.id = static_cast<uint16_t>(1 + lm.id);
    l.group_key = key;
    l.item_key = 2;
    items.push_back(l);
  }
  for (const auto& p : world_.landmarkPrimitives()) {
    Item it;
    it.prim = p;
    it.colour = fromRgb(p.colour);
    it.top = Colour{it.colour.b * 0.7f, it.colour.g * 0.7f, it.colour.r * 0.7f};
    if (p.material == Material::BIN) it.top = Colour{it.colour.b * 0.25f, it.colour.g * 0.25f, it.colour.r * 0.25f};
    const Landmark& lm = world_.landmarks()[static_cast<size_t>(p.landmark_id)];
    it.id = static_cast<uint16_t>(1 + lm.id);
    it.group_key = distTo(lm.position);
    if (lm.type == LandmarkType::DOOR) {
      it.tolerance = 0.02f;
      it.door = lm.id;
      it.door_half = 0.5 * lm.width;
      it.item_key = 1;  // knob after the leaf
    } else {
      it.tolerance = 0.01f;
      it.item_key = p.material == Material::HOSE ? 0 : 1;  // hose and head after the body
    }
    items.push_back(it);
  }
  if (extra) {
    std::map<int, Eigen::Vector2d> robot_pos;
    for (const auto& p : *extra) robot_pos.emplace(p.robot_id, p.centre);
    for (const auto& p : *extra) {
      Item it;
      it.prim = p;
      it.colour = fromRgb(p.colour);
      it.top = Colour{it.colour.b * 0.8f, it.colour.g * 0.8f, it.colour.r * 0.8f};
      it.id = p.robot_id >= 0 ? static_cast<uint16_t>(kRobotIdBase + p.robot_id)
                              : (p.landmark_id >= 0 ? static_cast<uint16_t>(1 + p.landmark_id) : 0);
      it.group_key = distTo(robot_pos[p.robot_id]);
      it.item_key = distTo(p.centre);
      items.push_back(it);
    }
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    if (a.group_key != b.group_key) return a.group_key > b.group_key;
    return a.item_key > b.item_key;
  });

  const double near = 0.05;
  for (const auto& it : items) {
    const Primitive& p = it.prim;
    // Column range from the projected footprint (conservative: the bounding square).
    const double ext = p.kind == Primitive::CYLINDER ? p.radius : std::hypot(p.half_x, p.half_y);
    int u0 = W, u1 = -1;
    bool behind = false;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d q = p.centre + ext * Eigen::Vector2d(k & 1 ? 1 : -1, k & 2 ? 1 : -1) - c;
      const double Z = q.dot(fwd), X = q.dot(right);
      if (Z <= near) {
        behind = true;
        continue;
      }
      const double u = K.fx * X / Z + K.cx;
      u0 = std::min(u0, static_cast<int>(std::floor(u)));
      u1 = std::max(u1, static_cast<int>(std::ceil(u)));
    }
    if (behind) {
      if ((p.centre - c).dot(fwd) + ext <= near) continue;  // entirely behind
      u0 = 0;
      u1 = W - 1;
    }
    u0 = std::max(u0, 0);
    u1 = std::min(u1, W - 1);
    for (int u = u0; u <= u1; ++u) {
      double t_in, t_out;
      Eigen::Vector2d n2;
      if (!intersect2d(p, c, dirs[u], &t_in, &t_out, &n2)) continue;
      if (t_in <= near) continue;
      if (t_in > zw[u] + it.tolerance) {
        // Recessed door parts: visible where the ray enters the wall inside the opening
        // (the reveal of the recess is not modelled).
        if (it.door < 0) continue;
        const Landmark& lm = world_.landmarks()[static_cast<size_t>(it.door)];
        const Eigen::Vector2d hit = c + zw[u] * dirs[u] - lm.position;
        const Eigen::Vector2d nn(std::cos(lm.yaw), std::sin(lm.yaw));
        if (std::abs(hit.dot(lm.alongWall())) > it.door_half ||
            std::abs(hit.dot(nn)) > world_.resolution() + 0.01) {
          continue;
        }
      }
      const Eigen::Vector2d vd = dirs[u].normalized();
      const float shade = 0.55f + 0.45f * static_cast<float>(std::abs(n2.dot(vd)));
      const float a = atten(t_in) * shade;
      const Colour body{it.colour.b * a, it.colour.g * a, it.colour.r * a};
      const uint8_t bb = sat(body.b), bg = sat(body.g), br = sat(body.r);
      const float at = atten(t_in);
      const uint8_t tb = sat(it.top.b * at), tg = sat(it.top.g * at), tr = sat(it.top.r * at);
      auto rowOf = [&](double z, double Z) { return K.cy + K.fy * (hc - z) / Z; };
      auto fill = [&](double va, double vb, uint8_t b, uint8_t g, uint8_t r) {
        // Pixel v (centre at v) is covered when va <= v <= vb.
        const int r0 = std::max(0, static_cast<int>(std::ceil(va)));
        const int r1 = std::min(H - 1, static_cast<int>(std::floor(vb)));
        for (int v = r0; v <= r1; ++v) {
          uint8_t* px = out->image.ptr<uint8_t>(v) + 3 * u;
          px[0] = b;
          px[1] = g;
          px[2] = r;
          if (gt) out->ids.ptr<uint16_t>(v)[u] = it.id;
        }
      };
      const double vb0 = rowOf(p.z1, t_in), vb1 = rowOf(p.z0, t_in);
      fill(vb0, vb1, bb, bg, br);
      const double t_far = std::min(t_out, std::max(t_in, zw[u] + it.tolerance));
      if (hc > p.z1 && t_far > t_in) fill(rowOf(p.z1, t_far), vb0, tb, tg, tr);
      if (hc < p.z0 && t_far > t_in) fill(vb1, rowOf(p.z0, t_far), tb, tg, tr);
    }
  }

  // Sensor noise: a shifted window of the shared Gaussian table.
  const int sigma = static_cast<int>(std::lround(opt.noise_sigma * (opt.night ? 3.0 : 1.0)));
  if (sigma > 0) {
    const auto& table = noiseTable();
    const size_t n = static_cast<size_t>(W) * H * 3;
    std::mt19937 rng(opt.noise_seed);
    const size_t off = table.size() > n ? rng() % (table.size() - n) : 0;
    const int8_t* t = table.data() + off;
    for (int v = 0; v < H; ++v) {
      uint8_t* row = out->image.ptr<uint8_t>(v);
      const int8_t* tr = t + static_cast<size_t>(v) * W * 3;
      for (int i = 0; i < W * 3; ++i) {
        const int x = row[i] + ((tr[i] * sigma) >> 3);
        row[i] = static_cast<uint8_t>(x < 0 ? 0 : (x > 255 ? 255 : x));
      }
    }
  }

  if (!gt) return;
  // Ground truth from the id buffer.
  std::map<int, LandmarkTruth> lms;
  std::map<int, RobotTruth> robots;
  for (int v = 0; v < H; ++v) {
    const uint16_t* row = out->ids.ptr<uint16_t>(v);
    for (int u = 0; u < W; ++u) {
      const uint16_t id = row[u];
      if (id == 0) continue;
      cv::Rect* box;
      if (id >= kRobotIdBase) {
        RobotTruth& r = robots[id - kRobotIdBase];
        r.robot_id = id - kRobotIdBase;
        ++r.pixels;
        box = &r.bbox;
      } else {
        LandmarkTruth& l = lms[id - 1];
        l.landmark_id = id - 1;
        ++l.pixels;
        box = &l.bbox;
      }
      *box = box->area() == 0 ? cv::Rect(u, v, 1, 1) : (*box | cv::Rect(u, v, 1, 1));
    }
  }
  for (const auto& lm : world_.landmarks()) {
    LandmarkTruth& t = lms[lm.id];
    t.landmark_id = lm.id;
    t.type = lm.type;
    const auto corners = lm.corners();
    const Eigen::Vector3d ctr = lm.centre();
    double depth;
    cv::Point2d px;
    t.in_front = project(T, K, ctr, &px, &depth);
    const Eigen::Vector3d d = ctr - T.translation();
    t.centre_camera = Eigen::Vector3d(std::sin(psi) * d.x() - std::cos(psi) * d.y(), -d.z(),
                                      std::cos(psi) * d.x() + std::sin(psi) * d.y());
    auto seen = [&](const Eigen::Vector3d& q) {
      cv::Point2d pp;
      double z;
      if (!project(T, K, q, &pp, &z)) return false;
      const int u = static_cast<int>(std::lround(pp.x)), v = static_cast<int>(std::lround(pp.y));
      if (u < 0 || v < 0 || u >= W || v >= H) return false;
      return out->ids.at<uint16_t>(v, u) == lm.id + 1;
    };
    for (int k = 0; k < 4; ++k) {
      project(T, K, corners[k], &t.corners_px[k], &depth);
      t.corners_visible[k] = seen(corners[k] + 0.03 * (ctr - corners[k]));
    }
    int vis = 0;
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        const double a = (i + 0.5) / 7.0, b = (j + 0.5) / 7.0;
        const Eigen::Vector3d q = corners[0] + a * (corners[1] - corners[0]) + b * (corners[3] - corners[0]);
        vis += seen(q);
      }
    }
    t.visible_fraction = vis / 49.0;
    if (t.pixels > 0 || t.in_front) out->landmarks.push_back(t);
  }
  for (const auto& kv : robots) out->robots.push_back(kv.second);
}

RenderOutput Renderer::groundTruth(const Eigen::Isometry3d& T, const CameraIntrinsics& K,
                                   const std::vector<Primitive>* extra) const {
  RenderOptions o;
  o.ground_truth = true;
  o.noise_sigma = 0.0;
  RenderOutput out;
  render(T, K, o, extra, &out);
  return out;
}

void StereoRig::renderPair(const Eigen::Isometry3d& world_T_left, const RenderOptions& opt,
                           const std::vector<Primitive>* extra, RenderOutput* left,
                           RenderOutput* right) const {
  renderer_.render(world_T_left, K_, opt, extra, left);
  Eigen::Isometry3d world_T_right = world_T_left;
  world_T_right.translation() += world_T_left.linear().col(0) * baseline_;
  RenderOptions o = opt;
  o.noise_seed = opt.noise_seed * 2654435761u + 1u;
  renderer_.render(world_T_right, K_, o, extra, right);
}

}  // namespace sim
}  // namespace coop_mapping
