// 2.5D renderer of the simulated cameras (see renderer.h for the method and conventions).
#include "coop_mapping/sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <functional>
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
  double group_key = 0.0;     ///< distance of the group (landmark / robot), drawn far to near
  double item_key = 0.0;      ///< order inside the group (larger first)
  double cs = 1.0, sn = 0.0;  ///< cos / sin of prim.yaw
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

inline uint8_t sat(float v) {
  return static_cast<uint8_t>(v < 0.f ? 0.f : (v > 255.f ? 255.f : v));
}

// 2D entry/exit depths of the column ray c + t d (d unnormalised) through a footprint.
bool intersect2d(const Primitive& p, double cs, double sn, const Eigen::Vector2d& c,
                 const Eigen::Vector2d& d, double* t_in, double* t_out, Eigen::Vector2d* normal) {
  if (p.kind == Primitive::CYLINDER) {
    const Eigen::Vector2d r = c - p.centre;
    const double a = d.squaredNorm(), b = 2.0 * r.dot(d),
                 cc = r.squaredNorm() - p.radius * p.radius;
    const double disc = b * b - 4 * a * cc;
    if (disc < 0) return false;
    const double sq = std::sqrt(disc);
    *t_in = (-b - sq) / (2 * a);
    *t_out = (-b + sq) / (2 * a);
    *normal = (r + *t_in * d) / p.radius;
    return true;
  }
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

namespace {

// Floor and ceiling terms of one image row (they depend on the row only).
struct RowTerms {
  double yv, zf;
  bool far_floor;
  Colour fa, fb, cc;
};

// The wall seen along the vertical plane of image column u (fractional for sub-columns).
struct ColumnRay {
  Eigen::Vector2d dir;
  double zw;
  Colour wall;
  uint64_t face_key;  ///< which wall face (axis and position): changes at a corner
  int64_t panel;      ///< wall panel along that face
  int axis;           ///< of the wall face (-1: none)
  double face;        ///< its coordinate along that axis
};

// Where drawItems() writes one column: `col` points at row 0 of the column, `step` bytes per
// row; ids (may be null) likewise; rows outside [v_lo, v_hi] are left alone. *drawn (may be
// null) gets the drawn items; [*r_lo, *r_hi] (may be null) is widened to the rows they touch.
struct ColumnTarget {
  uint8_t* col;
  size_t step;
  uint16_t* ids;
  size_t id_step;
  int v_lo, v_hi;
  std::vector<int>* drawn;
  int* r_lo;
  int* r_hi;
};

// One part of an edge pixel (anti-aliasing along u): its centre u, width and whether it sees
// the wall face of the pixel's centre column.
struct Part {
  double u, w;
  bool same_face;
};

// The state of one Renderer::render() call, its steps as member functions.
class Frame {
 public:
  Frame(const World& world, const Eigen::Isometry3d& T, const CameraIntrinsics& K,
        const RenderOptions& opt, RenderOutput* out)
      : world_(world), T_(T), K_(K), opt_(opt), out_(out), W(K.width), H(K.height) {
    const Eigen::Vector3d zc = T.linear().col(2);
    psi_ = std::atan2(zc.y(), zc.x());
    c_ = Eigen::Vector2d(T.translation().x(), T.translation().y());
    fwd_ = Eigen::Vector2d(std::cos(psi_), std::sin(psi_));
    right_ = Eigen::Vector2d(std::sin(psi_), -std::cos(psi_));
    hc_ = T.translation().z();
    Hw_ = world_.wallHeight();
    gain_ = static_cast<float>(opt.brightness * (opt.night ? 0.45 : 1.0));
    aa_ = opt.anti_aliasing;
  }

  void prepareOutput();
  void buildRows();
  void collectItems(const std::vector<Primitive>* extra);
  void computeSpans();
  void drawCentres();
  void antiAlias();
  void addNoise();
  void groundTruth();

 private:
  float atten(double Z) const {
    return opt_.night ? gain_ / static_cast<float>(1.0 + 0.02 * Z * Z)
                      : gain_ / static_cast<float>(1.0 + 0.012 * Z);
  }
  double distTo(const Eigen::Vector2d& p) const { return (p - c_).norm(); }
  void shadeWall(ColumnRay* cr, const Eigen::Vector2d& p, int axis) const;
  ColumnRay castColumn(double u) const;
  ColumnRay castColumnOnFace(double u, const ColumnRay& ref) const;
  void addDoorItems();
  void addPrimitiveItems();
  void addRobotItems(const std::vector<Primitive>& extra);
  bool itemHit(int k, const ColumnRay& cr, double u, double* t_in, double* t_out,
               Eigen::Vector2d* n2) const;
  Colour background(int v, const ColumnRay& cr) const;
  void drawItems(double u, const ColumnRay& cr, const ColumnTarget& tg) const;
  void fill(const ColumnTarget& tg, uint16_t id, double sa, double sm, double sb, const uint8_t* X,
            const uint8_t* Y) const;
  void fillAntiAliased(const ColumnTarget& tg, uint16_t id, double sa, double sm, double sb,
                       const uint8_t* X, const uint8_t* Y) const;
  void locate(int u, const std::function<bool(const ColumnRay&, double)>& like_u, bool same_wall,
              std::vector<std::pair<int, double>>* edges) const;
  void addPanelEdge(int u, std::vector<std::pair<int, double>>* edges) const;
  void addItemEdges(int u, bool same_wall, std::vector<std::pair<int, double>>* edges) const;
  std::vector<std::pair<int, double>> findEdges() const;
  void mixEdgePixel(int u, const std::vector<double>& bounds, std::vector<float>* acc,
                    std::vector<uint8_t>* sub);
  void countIds(std::map<int, LandmarkTruth>* lms, std::map<int, RobotTruth>* robots) const;
  void landmarkTruth(const Landmark& lm, LandmarkTruth* t) const;

  const World& world_;
  const Eigen::Isometry3d& T_;
  const CameraIntrinsics& K_;
  const RenderOptions& opt_;
  RenderOutput* out_;
  const int W, H;
  double psi_;
  Eigen::Vector2d c_, fwd_, right_;
  double hc_, Hw_;
  float gain_;
  bool aa_;
  const double near_ = 0.05;
  std::vector<RowTerms> rows_;
  std::vector<Item> items_;
  int n_items_ = 0;
  std::vector<std::pair<double, double>> span_;
  std::vector<ColumnRay> rays_;
  uint8_t* img0_ = nullptr;
  size_t img_step_ = 0;
  std::vector<int> drawn_;  // items drawn per column, column u at [first_[u], first_[u + 1])
  std::vector<int> first_;
  std::vector<int> r_lo_, r_hi_;  // rows the items touch per column
};

void Frame::prepareOutput() {
  if (out_->image.rows != H || out_->image.cols != W || out_->image.type() != CV_8UC3) {
    out_->image.create(H, W, CV_8UC3);
  }
  if (opt_.ground_truth) {
    out_->ids.create(H, W, CV_16U);
    out_->ids.setTo(0);
  } else {
    out_->ids.release();
  }
  out_->landmarks.clear();
  out_->robots.clear();
}

// Floor and ceiling depend on the row only.
void Frame::buildRows() {
  rows_.resize(H);
  const Colour floor_a{120, 130, 140}, floor_b{100, 110, 118}, ceil_base{225, 228, 230};
  for (int v = 0; v < H; ++v) {
    RowTerms& r = rows_[v];
    r.yv = (v - K_.cy) / K_.fy;
    r.zf = r.yv > 1e-9 ? hc_ / r.yv : kInf;
    const double zcl = r.yv < -1e-9 ? (Hw_ - hc_) / -r.yv : kInf;
    const float af = atten(r.zf), ac = atten(zcl);
    r.far_floor = r.zf > 12.0;
    r.fa = Colour{floor_a.b * af, floor_a.g * af, floor_a.r * af};
    r.fb = Colour{floor_b.b * af, floor_b.g * af, floor_b.r * af};
    if (r.far_floor)
      r.fa = r.fb =
          Colour{0.5f * (r.fa.b + r.fb.b), 0.5f * (r.fa.g + r.fb.g), 0.5f * (r.fa.r + r.fb.r)};
    r.cc = Colour{ceil_base.b * ac, ceil_base.g * ac, ceil_base.r * ac};
  }
}

// Wall colour and keys from the hit point p on a face of `axis`.
void Frame::shadeWall(ColumnRay* cr, const Eigen::Vector2d& p, int axis) const {
  const Colour wall_base{185, 200, 208};
  const double s = axis == 0 ? p.y() : p.x();
  // Wall panels of 1.2 m with slightly different shades (texture for stereo matching).
  const int64_t panel_index = static_cast<int64_t>(std::floor(s / 1.2));
  const uint32_t panel = static_cast<uint32_t>(panel_index * 2654435761u);
  const float tex = 0.96f + 0.08f * static_cast<float>((panel >> 16) & 0xff) / 255.0f;
  const float shade = (axis == 0 ? 0.80f : 1.0f) * tex * atten(cr->zw);
  cr->wall = Colour{wall_base.b * shade, wall_base.g * shade, wall_base.r * shade};
  cr->axis = axis;
  cr->face = axis == 0 ? p.x() : p.y();
  cr->panel = panel_index;
  const int64_t face = axis < 0 ? 0 : std::llround(cr->face / 0.05);
  cr->face_key = (static_cast<uint64_t>(axis + 2) * 0x9E3779B97F4A7C15ull) ^
                 (static_cast<uint64_t>(face) * 0x165667B19E3779F9ull);
}

ColumnRay Frame::castColumn(double u) const {
  ColumnRay cr;
  cr.dir = fwd_ + ((u - K_.cx) / K_.fx) * right_;
  const Eigen::Vector2d& d = cr.dir;
  const double n = d.norm();
  int axis = -1;
  const double t = world_.castRay(c_.x(), c_.y(), std::atan2(d.y(), d.x()), opt_.max_range, &axis);
  cr.zw = axis >= 0 ? t / n : kInf;
  if (t == 0.0) cr.zw = 0.0;
  shadeWall(&cr, c_ + (t / n) * d, axis);
  return cr;
}

// The same for a column u near a column that sees the same wall face (an item or panel
// edge between them): the face plane intersected directly, no ray cast.
ColumnRay Frame::castColumnOnFace(double u, const ColumnRay& ref) const {
  if (ref.axis < 0 || !std::isfinite(ref.zw) || ref.zw <= 0.0) return castColumn(u);
  ColumnRay cr;
  cr.dir = fwd_ + ((u - K_.cx) / K_.fx) * right_;
  const double den = ref.axis == 0 ? cr.dir.x() : cr.dir.y();
  if (std::abs(den) < 1e-12) return castColumn(u);
  cr.zw = (ref.face - (ref.axis == 0 ? c_.x() : c_.y())) / den;
  Eigen::Vector2d p = c_ + cr.zw * cr.dir;
  (ref.axis == 0 ? p.x() : p.y()) = ref.face;
  shadeWall(&cr, p, ref.axis);
  return cr;
}

// Items: landmark parts, door frames and leaves, other robots; drawn far to near.
void Frame::collectItems(const std::vector<Primitive>* extra) {
  addDoorItems();
  addPrimitiveItems();
  if (extra) addRobotItems(*extra);
  std::stable_sort(items_.begin(), items_.end(), [](const Item& a, const Item& b) {
    if (a.group_key != b.group_key) return a.group_key > b.group_key;
    return a.item_key > b.item_key;
  });
}

void Frame::addDoorItems() {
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
      items_.push_back(f);
    }
    Item l;
    l.prim.kind = Primitive::BOX;
    // Front face exactly `depth` behind the wall face, where Landmark::corners() (the
    // DOOR_CORNER ground truth) and the ray casts put the leaf (was depth - 6 mm).
    l.prim.centre = lm.position - n * (lm.depth + 0.003);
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
    items_.push_back(l);
  }
}

void Frame::addPrimitiveItems() {
  for (const auto& p : world_.landmarkPrimitives()) {
    Item it;
    it.prim = p;
    it.colour = fromRgb(p.colour);
    it.top = Colour{it.colour.b * 0.7f, it.colour.g * 0.7f, it.colour.r * 0.7f};
    if (p.material == Material::BIN)
      it.top = Colour{it.colour.b * 0.25f, it.colour.g * 0.25f, it.colour.r * 0.25f};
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
    items_.push_back(it);
  }
}

void Frame::addRobotItems(const std::vector<Primitive>& extra) {
  std::map<int, Eigen::Vector2d> robot_pos;
  for (const auto& p : extra) robot_pos.emplace(p.robot_id, p.centre);
  for (const auto& p : extra) {
    Item it;
    it.prim = p;
    it.colour = fromRgb(p.colour);
    it.top = Colour{it.colour.b * 0.8f, it.colour.g * 0.8f, it.colour.r * 0.8f};
    it.id = p.robot_id >= 0 ? static_cast<uint16_t>(kRobotIdBase + p.robot_id)
                            : (p.landmark_id >= 0 ? static_cast<uint16_t>(1 + p.landmark_id) : 0);
    it.group_key = distTo(robot_pos[p.robot_id]);
    it.item_key = distTo(p.centre);
    items_.push_back(it);
  }
}

// Column range of every item from its projected footprint (conservative: the bounding
// square); empty when entirely behind the camera.
void Frame::computeSpans() {
  n_items_ = static_cast<int>(items_.size());
  span_.resize(items_.size());
  for (int k = 0; k < n_items_; ++k) {
    Item& item = items_[k];
    item.cs = std::cos(item.prim.yaw);
    item.sn = std::sin(item.prim.yaw);
    const Primitive& p = item.prim;
    const double ext = p.kind == Primitive::CYLINDER ? p.radius : std::hypot(p.half_x, p.half_y);
    double u0 = W, u1 = -1;
    bool behind = false;
    for (int q = 0; q < 4; ++q) {
      const Eigen::Vector2d d =
          p.centre + ext * Eigen::Vector2d(q & 1 ? 1 : -1, q & 2 ? 1 : -1) - c_;
      const double Z = d.dot(fwd_), X = d.dot(right_);
      if (Z <= near_) {
        behind = true;
        continue;
      }
      const double u = K_.fx * X / Z + K_.cx;
      u0 = std::min(u0, std::floor(u));
      u1 = std::max(u1, std::ceil(u));
    }
    if (behind) {
      if ((p.centre - c_).dot(fwd_) + ext <= near_) {
        span_[k] = {1.0, 0.0};  // entirely behind
        continue;
      }
      u0 = 0;
      u1 = W - 1;
    }
    span_[k] = {std::max(u0, -0.5), std::min(u1, W - 0.5)};
  }
}

// Is item k drawn in the column of ray cr (hit in front of the near plane and not behind
// the wall, or a recessed door part seen through its opening)?
bool Frame::itemHit(int k, const ColumnRay& cr, double u, double* t_in, double* t_out,
                    Eigen::Vector2d* n2) const {
  if (u < span_[k].first || u > span_[k].second) return false;
  const Item& it = items_[k];
  if (!intersect2d(it.prim, it.cs, it.sn, c_, cr.dir, t_in, t_out, n2)) return false;
  if (*t_in <= near_) return false;
  if (*t_in > cr.zw + it.tolerance) {
    // Recessed door parts: visible where the ray enters the wall inside the opening
    // (the reveal of the recess is not modelled). A wall at an angle is a staircase of
    // cells up to the wall-face tolerance behind the door's fitted face line.
    if (it.door < 0) return false;
    const Landmark& lm = world_.landmarks()[static_cast<size_t>(it.door)];
    const Eigen::Vector2d hit = c_ + cr.zw * cr.dir - lm.position;
    const Eigen::Vector2d nn(std::cos(lm.yaw), std::sin(lm.yaw));
    if (std::abs(hit.dot(lm.alongWall())) > it.door_half ||
        std::abs(hit.dot(nn)) > world_.wallFaceTolerance() + world_.resolution() + 0.01) {
      return false;
    }
  }
  return true;
}

// Floor, wall and ceiling at row v of column ray cr.
Colour Frame::background(int v, const ColumnRay& cr) const {
  const RowTerms& rt = rows_[v];
  const double z = hc_ - rt.yv * cr.zw;
  if (z < 0.0) {
    if (rt.far_floor) return rt.fa;
    const Eigen::Vector2d q = c_ + rt.zf * cr.dir;
    const int parity =
        (static_cast<int>(std::floor(q.x() * 2.0)) + static_cast<int>(std::floor(q.y() * 2.0))) & 1;
    return parity ? rt.fa : rt.fb;
  }
  if (z > Hw_) return rt.cc;
  if (z < 0.10)
    return Colour{cr.wall.b * 0.35f, cr.wall.g * 0.35f, cr.wall.r * 0.35f};  // baseboard
  return cr.wall;
}

// Spans [a, m] in colour X and [m, b] in colour Y (either may be empty). Pixel v
// (centre at v) covers [v - 0.5, v + 0.5]; its id is set when its centre is covered.
void Frame::fill(const ColumnTarget& tg, uint16_t id, double sa, double sm, double sb,
                 const uint8_t* X, const uint8_t* Y) const {
  if (!(sb > sa)) return;
  if (aa_) {
    fillAntiAliased(tg, id, sa, sm, sb, X, Y);
    return;
  }
  for (int part = 0; part < 2; ++part) {
    const double va = part ? sm : sa, vb = part ? sb : sm;
    const uint8_t* cl = part ? Y : X;
    const int r0 = std::max(tg.v_lo, static_cast<int>(std::ceil(va)));
    const int r1 = std::min(tg.v_hi, static_cast<int>(std::floor(vb)));
    for (int v = r0; v <= r1; ++v) {
      uint8_t* px = tg.col + v * tg.step;
      px[0] = cl[0];
      px[1] = cl[1];
      px[2] = cl[2];
      if (tg.ids)
        *reinterpret_cast<uint16_t*>(reinterpret_cast<uint8_t*>(tg.ids) + v * tg.id_step) = id;
    }
  }
}

// fill() with anti-aliasing (opt.anti_aliasing): a part's vertical span covers its first
// and last pixel partly; those get the coverage-weighted mix (area sampling along v).
void Frame::fillAntiAliased(const ColumnTarget& tg, uint16_t id, double sa, double sm, double sb,
                            const uint8_t* X, const uint8_t* Y) const {
  const int f0 = static_cast<int>(std::floor(sa + 0.5)), f1 = static_cast<int>(std::ceil(sb - 0.5));
  if (tg.r_lo) *tg.r_lo = std::min(*tg.r_lo, f0);
  if (tg.r_hi) *tg.r_hi = std::max(*tg.r_hi, f1);
  const int r0 = std::max(tg.v_lo, f0), r1 = std::min(tg.v_hi, f1);
  for (int v = r0; v <= r1; ++v) {
    const double lo = v - 0.5, hi = v + 0.5;
    const double cx = std::max(0.0, std::min(sm, hi) - std::max(sa, lo));
    const double cy = std::max(0.0, std::min(sb, hi) - std::max(sm, lo));
    uint8_t* px = tg.col + v * tg.step;
    if (cx + cy >= 1.0 - 1e-9) {
      if (cy <= 1e-9 || cx <= 1e-9) {
        const uint8_t* cl = cx >= cy ? X : Y;
        px[0] = cl[0];
        px[1] = cl[1];
        px[2] = cl[2];
      } else {
        for (int ch = 0; ch < 3; ++ch) px[ch] = static_cast<uint8_t>(cx * X[ch] + cy * Y[ch] + 0.5);
      }
    } else {
      const double rest = 1.0 - cx - cy;
      for (int ch = 0; ch < 3; ++ch)
        px[ch] = static_cast<uint8_t>(cx * X[ch] + cy * Y[ch] + rest * px[ch] + 0.5);
    }
    if (tg.ids && v >= sa && v <= sb)
      *reinterpret_cast<uint16_t*>(reinterpret_cast<uint8_t*>(tg.ids) + v * tg.id_step) = id;
  }
}

// The items of one image column, far to near, into the column `tg`.
void Frame::drawItems(double u, const ColumnRay& cr, const ColumnTarget& tg) const {
  for (int k = 0; k < n_items_; ++k) {
    double t_in, t_out;
    Eigen::Vector2d n2;
    if (!itemHit(k, cr, u, &t_in, &t_out, &n2)) continue;
    if (tg.drawn) tg.drawn->push_back(k);
    const Item& it = items_[k];
    const Primitive& p = it.prim;
    const Eigen::Vector2d vd = cr.dir.normalized();
    const float shade = 0.55f + 0.45f * static_cast<float>(std::abs(n2.dot(vd)));
    const float a = atten(t_in) * shade;
    const uint8_t body[3] = {sat(it.colour.b * a), sat(it.colour.g * a), sat(it.colour.r * a)};
    const float at = atten(t_in);
    const uint8_t top[3] = {sat(it.top.b * at), sat(it.top.g * at), sat(it.top.r * at)};
    auto rowOf = [&](double z, double Z) { return K_.cy + K_.fy * (hc_ - z) / Z; };
    const double vb0 = rowOf(p.z1, t_in), vb1 = rowOf(p.z0, t_in);
    const double t_far = std::min(t_out, std::max(t_in, cr.zw + it.tolerance));
    if (hc_ > p.z1 && t_far > t_in) {
      // Top face, then body.
      fill(tg, it.id, std::min(rowOf(p.z1, t_far), vb0), vb0, vb1, top, body);
    } else if (hc_ < p.z0 && t_far > t_in) {
      // Body, then bottom face.
      fill(tg, it.id, vb0, vb1, std::max(vb1, rowOf(p.z0, t_far)), body, top);
    } else {
      fill(tg, it.id, vb0, vb1, vb1, body, body);
    }
  }
}

// Every pixel column at its centre: the background row by row, then the items per column.
void Frame::drawCentres() {
  rays_.resize(W);
  for (int u = 0; u < W; ++u) rays_[u] = castColumn(u);
  for (int v = 0; v < H; ++v) {
    uint8_t* row = out_->image.ptr<uint8_t>(v);
    for (int u = 0; u < W; ++u) {
      const Colour cl = background(v, rays_[u]);
      row[3 * u] = sat(cl.b);
      row[3 * u + 1] = sat(cl.g);
      row[3 * u + 2] = sat(cl.r);
    }
  }
  img0_ = out_->image.ptr<uint8_t>(0);
  img_step_ = out_->image.step[0];
  const bool gt = opt_.ground_truth;
  uint16_t* ids0 = gt ? out_->ids.ptr<uint16_t>(0) : nullptr;
  const size_t ids_step = gt ? out_->ids.step[0] : 0;
  first_.assign(W + 1, 0);
  r_lo_.assign(W, H);
  r_hi_.assign(W, -1);
  for (int u = 0; u < W; ++u) {
    first_[u] = static_cast<int>(drawn_.size());
    drawItems(u, rays_[u],
              ColumnTarget{img0_ + 3 * u, img_step_, ids0 ? ids0 + u : nullptr, ids_step, 0, H - 1,
                           aa_ ? &drawn_ : nullptr, &r_lo_[u], &r_hi_[u]});
  }
  first_[W] = static_cast<int>(drawn_.size());
}

// Adds the (pixel, edge position) of the edge between columns u and u + 1 on which like_u
// changes, located by bisection (1/256 px).
void Frame::locate(int u, const std::function<bool(const ColumnRay&, double)>& like_u,
                   bool same_wall, std::vector<std::pair<int, double>>* edges) const {
  double lo = u, hi = u + 1;
  for (int it = 0; it < 8; ++it) {
    const double mid = 0.5 * (lo + hi);
    const ColumnRay cr = same_wall ? castColumnOnFace(mid, rays_[u]) : castColumn(mid);
    (like_u(cr, mid) ? lo : hi) = mid;
  }
  const double e = 0.5 * (lo + hi);
  edges->emplace_back(e < u + 0.5 ? u : u + 1, e);
}

// A panel edge on one face between columns u and u + 1: where the face coordinate s crosses
// 1.2 k (projected directly). Farther away, where several panels fall into one pixel, they
// stay aliased.
void Frame::addPanelEdge(int u, std::vector<std::pair<int, double>>* edges) const {
  Eigen::Vector2d q;
  const int ax = rays_[u].axis;
  (ax == 0 ? q.x() : q.y()) = rays_[u].face;
  (ax == 0 ? q.y() : q.x()) =
      1.2 * static_cast<double>(std::max(rays_[u].panel, rays_[u + 1].panel));
  const Eigen::Vector2d d = q - c_;
  const double Z = d.dot(fwd_);
  if (Z > near_) {
    const double e = K_.fx * d.dot(right_) / Z + K_.cx;
    if (e > u && e < u + 1) edges->emplace_back(e < u + 0.5 ? u : u + 1, e);
  }
}

// Items drawn in one of the columns u and u + 1 only (both lists ascending): their edges.
void Frame::addItemEdges(int u, bool same_wall, std::vector<std::pair<int, double>>* edges) const {
  const int* a = drawn_.data() + first_[u];
  const int* ae = drawn_.data() + first_[u + 1];
  const int* b = ae;
  const int* be = drawn_.data() + first_[u + 2 <= W ? u + 2 : W];
  while (a != ae || b != be) {
    int k;
    bool in_u;
    if (b == be || (a != ae && *a < *b)) {
      k = *a++;
      in_u = true;
    } else if (a == ae || *b < *a) {
      k = *b++;
      in_u = false;
    } else {
      ++a;
      ++b;
      continue;
    }
    locate(
        u,
        [&, k, in_u](const ColumnRay& cr, double um) {
          double t0, t1;
          Eigen::Vector2d n2;
          return itemHit(k, cr, um, &t0, &t1, &n2) == in_u;
        },
        same_wall, edges);
  }
}

// Between two neighbouring columns that differ in their wall face/panel or in an item
// drawn, each edge (pixel, position), sorted.
std::vector<std::pair<int, double>> Frame::findEdges() const {
  std::vector<std::pair<int, double>> edges;
  for (int u = 0; u + 1 < W; ++u) {
    const bool same_wall = rays_[u].face_key == rays_[u + 1].face_key;
    if (!same_wall) {
      const uint64_t key = rays_[u].face_key;
      locate(
          u, [key](const ColumnRay& cr, double) { return cr.face_key == key; }, false, &edges);
    } else if (std::abs(rays_[u + 1].panel - rays_[u].panel) == 1 && rays_[u].axis >= 0) {
      addPanelEdge(u, &edges);
    }
    addItemEdges(u, same_wall, &edges);
  }
  std::sort(edges.begin(), edges.end());
  return edges;
}

// Pixel column u split at `bounds` (sorted, from u - 0.5 to u + 0.5): the length-weighted
// mix of its centre column and one column rendered in each other part.
void Frame::mixEdgePixel(int u, const std::vector<double>& bounds, std::vector<float>* acc,
                         std::vector<uint8_t>* sub) {
  // Rows to mix: all when a part sees another wall, else those of the items nearby.
  int v0 = H, v1 = -1;
  double w_centre = 0;
  std::vector<Part> parts;
  for (size_t s = 0; s + 1 < bounds.size(); ++s) {
    const double w = bounds[s + 1] - bounds[s];
    if (w <= 0) continue;
    if (bounds[s] <= u && u < bounds[s + 1]) {
      w_centre += w;
      continue;
    }
    const double um = 0.5 * (bounds[s] + bounds[s + 1]);
    const int nb = um < u ? u - 1 : u + 1;
    const bool sw = nb >= 0 && nb < W && rays_[nb].face_key == rays_[u].face_key;
    parts.push_back({um, w, sw});
    if (sw && rays_[nb].panel == rays_[u].panel) {
      v0 = std::min({v0, r_lo_[u], r_lo_[nb]});
      v1 = std::max({v1, r_hi_[u], r_hi_[nb]});
    } else {
      v0 = 0;
      v1 = H - 1;
    }
  }
  if (parts.empty()) return;
  v0 = std::max(0, v0 - 2);
  v1 = std::min(H - 1, v1 + 2);
  if (v1 < v0) return;
  for (int v = v0; v <= v1; ++v) {
    const uint8_t* px = img0_ + v * img_step_ + 3 * u;
    for (int ch = 0; ch < 3; ++ch) (*acc)[3 * v + ch] = static_cast<float>(w_centre) * px[ch];
  }
  for (const Part& part : parts) {
    const ColumnRay cr = part.same_face ? castColumnOnFace(part.u, rays_[u]) : castColumn(part.u);
    for (int v = v0; v <= v1; ++v) {
      const Colour cl = background(v, cr);
      (*sub)[3 * v] = sat(cl.b);
      (*sub)[3 * v + 1] = sat(cl.g);
      (*sub)[3 * v + 2] = sat(cl.r);
    }
    drawItems(part.u, cr,
              ColumnTarget{sub->data(), 3, nullptr, 0, v0, v1, nullptr, nullptr, nullptr});
    const float w = static_cast<float>(part.w);
    for (int j = 3 * v0; j < 3 * (v1 + 1); ++j) (*acc)[j] += w * (*sub)[j];
  }
  for (int v = v0; v <= v1; ++v) {
    uint8_t* px = img0_ + v * img_step_ + 3 * u;
    for (int ch = 0; ch < 3; ++ch)
      px[ch] = static_cast<uint8_t>(std::min(255.f, (*acc)[3 * v + ch] + 0.5f));
  }
}

// Anti-aliasing along u (area sampling of the vertical edges): the level camera keeps
// every silhouette edge of the extruded scene vertical, so a pixel column is split by the
// edges crossing it into parts that each show one column image. Between two neighbouring
// columns that differ in their wall face/panel or in an item drawn, each such edge is
// located by bisection (1/256 px) on that wall key or on that item's visibility; the pixel
// it falls in becomes the length-weighted mix of its centre column and one column
// rendered in each other part (only the rows of the items when the wall is the same).
// The ids stay those of the centre.
void Frame::antiAlias() {
  if (!aa_) return;
  const std::vector<std::pair<int, double>> edges = findEdges();
  std::vector<float> acc(static_cast<size_t>(H) * 3);
  std::vector<uint8_t> sub(static_cast<size_t>(H) * 3);
  std::vector<double> bounds;
  for (size_t i = 0; i < edges.size();) {
    const int u = edges[i].first;
    bounds.assign(1, u - 0.5);
    for (; i < edges.size() && edges[i].first == u; ++i)
      bounds.push_back(std::min(u + 0.5, std::max(u - 0.5, edges[i].second)));
    bounds.push_back(u + 0.5);
    std::sort(bounds.begin(), bounds.end());
    mixEdgePixel(u, bounds, &acc, &sub);
  }
}

// Sensor noise: a shifted window of the shared Gaussian table.
void Frame::addNoise() {
  const int sigma = static_cast<int>(std::lround(opt_.noise_sigma * (opt_.night ? 3.0 : 1.0)));
  if (sigma <= 0) return;
  const auto& table = noiseTable();
  const size_t n = static_cast<size_t>(W) * H * 3;
  std::mt19937 rng(opt_.noise_seed);
  const size_t off = table.size() > n ? rng() % (table.size() - n) : 0;
  const int8_t* t = table.data() + off;
  for (int v = 0; v < H; ++v) {
    uint8_t* row = out_->image.ptr<uint8_t>(v);
    const int8_t* tr = t + static_cast<size_t>(v) * W * 3;
    for (int i = 0; i < W * 3; ++i) {
      const int x = row[i] + ((tr[i] * sigma) >> 3);
      row[i] = static_cast<uint8_t>(x < 0 ? 0 : (x > 255 ? 255 : x));
    }
  }
}

// Pixels and boxes per landmark and robot from the id buffer.
void Frame::countIds(std::map<int, LandmarkTruth>* lms, std::map<int, RobotTruth>* robots) const {
  for (int v = 0; v < H; ++v) {
    const uint16_t* row = out_->ids.ptr<uint16_t>(v);
    for (int u = 0; u < W; ++u) {
      const uint16_t id = row[u];
      if (id == 0) continue;
      cv::Rect* box;
      if (id >= kRobotIdBase) {
        RobotTruth& r = (*robots)[id - kRobotIdBase];
        r.robot_id = id - kRobotIdBase;
        ++r.pixels;
        box = &r.bbox;
      } else {
        LandmarkTruth& l = (*lms)[id - 1];
        l.landmark_id = id - 1;
        ++l.pixels;
        box = &l.bbox;
      }
      *box = box->area() == 0 ? cv::Rect(u, v, 1, 1) : (*box | cv::Rect(u, v, 1, 1));
    }
  }
}

// Projection, corner visibility and visible fraction of one landmark.
void Frame::landmarkTruth(const Landmark& lm, LandmarkTruth* t) const {
  t->landmark_id = lm.id;
  t->type = lm.type;
  const auto corners = lm.corners();
  const Eigen::Vector3d ctr = lm.centre();
  double depth;
  cv::Point2d px;
  t->in_front = Renderer::project(T_, K_, ctr, &px, &depth);
  const Eigen::Vector3d d = ctr - T_.translation();
  t->centre_camera = Eigen::Vector3d(std::sin(psi_) * d.x() - std::cos(psi_) * d.y(), -d.z(),
                                     std::cos(psi_) * d.x() + std::sin(psi_) * d.y());
  auto seen = [&](const Eigen::Vector3d& q) {
    cv::Point2d pp;
    double z;
    if (!Renderer::project(T_, K_, q, &pp, &z)) return false;
    const int u = static_cast<int>(std::lround(pp.x)), v = static_cast<int>(std::lround(pp.y));
    if (u < 0 || v < 0 || u >= W || v >= H) return false;
    return out_->ids.at<uint16_t>(v, u) == lm.id + 1;
  };
  for (int k = 0; k < 4; ++k) {
    Renderer::project(T_, K_, corners[k], &t->corners_px[k], &depth);
    t->corners_visible[k] = seen(corners[k] + 0.03 * (ctr - corners[k]));
  }
  int vis = 0;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) {
      const double a = (i + 0.5) / 7.0, b = (j + 0.5) / 7.0;
      const Eigen::Vector3d q =
          corners[0] + a * (corners[1] - corners[0]) + b * (corners[3] - corners[0]);
      vis += seen(q);
    }
  }
  t->visible_fraction = vis / 49.0;
}

// Ground truth from the id buffer.
void Frame::groundTruth() {
  if (!opt_.ground_truth) return;
  std::map<int, LandmarkTruth> lms;
  std::map<int, RobotTruth> robots;
  countIds(&lms, &robots);
  for (const auto& lm : world_.landmarks()) {
    LandmarkTruth& t = lms[lm.id];
    landmarkTruth(lm, &t);
    if (t.pixels > 0 || t.in_front) out_->landmarks.push_back(t);
  }
  for (const auto& kv : robots) out_->robots.push_back(kv.second);
}

}  // namespace

void Renderer::render(const Eigen::Isometry3d& T, const CameraIntrinsics& K,
                      const RenderOptions& opt, const std::vector<Primitive>* extra,
                      RenderOutput* out) const {
  Frame frame(world_, T, K, opt, out);
  frame.prepareOutput();
  frame.buildRows();
  frame.collectItems(extra);
  frame.computeSpans();
  frame.drawCentres();
  frame.antiAlias();
  frame.addNoise();
  frame.groundTruth();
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
