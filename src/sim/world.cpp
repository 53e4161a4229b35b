// World: floor-plan loading, landmarks, start poses (see world.h). Ray casting lives in
// raycast.cpp, automatic feature placement in world_auto.cpp.
#include "coop_mapping/sim/world.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "coop_mapping/common/map_server.h"

namespace coop_mapping {
namespace sim {

double wrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

double remission(Material m) {
  switch (m) {
    case Material::BEACON:
      return 0.98;  // retro-reflective foil (5.3.2)
    case Material::WALL:
      return 0.55;
    case Material::CEILING:
      return 0.65;
    case Material::FLOOR:
      return 0.30;
    case Material::DOOR:
      return 0.25;
    case Material::DOOR_FRAME:
      return 0.60;
    case Material::DOOR_KNOB:
      return 0.70;
    case Material::EXTINGUISHER:
      return 0.35;
    case Material::HOSE:
      return 0.05;
    case Material::BIN:
      return 0.35;
    case Material::PANEL:
      return 0.25;
    case Material::ROBOT_BODY:
      return 0.45;
    case Material::ROBOT_DARK:
      return 0.08;
    case Material::CUBE_AXLE:
      return 0.40;
    case Material::CUBE_HEAD:
      return 0.60;
    case Material::NONE:
      return 0.0;
  }
  return 0.0;
}

const char* materialName(Material m) {
  switch (m) {
    case Material::NONE:
      return "none";
    case Material::WALL:
      return "wall";
    case Material::FLOOR:
      return "floor";
    case Material::CEILING:
      return "ceiling";
    case Material::DOOR:
      return "door";
    case Material::DOOR_FRAME:
      return "door_frame";
    case Material::DOOR_KNOB:
      return "door_knob";
    case Material::EXTINGUISHER:
      return "extinguisher";
    case Material::HOSE:
      return "hose";
    case Material::BIN:
      return "bin";
    case Material::PANEL:
      return "panel";
    case Material::ROBOT_BODY:
      return "robot_body";
    case Material::ROBOT_DARK:
      return "robot_dark";
    case Material::CUBE_AXLE:
      return "cube_axle";
    case Material::CUBE_HEAD:
      return "cube_head";
    case Material::BEACON:
      return "beacon";
  }
  return "?";
}

const char* landmarkTypeName(LandmarkType t) {
  switch (t) {
    case LandmarkType::DOOR:
      return "door";
    case LandmarkType::EXTINGUISHER:
      return "extinguisher";
    case LandmarkType::BIN:
      return "bin";
    case LandmarkType::PANEL:
      return "panel";
  }
  return "?";
}

// ----------------------------------------------------------------------------------------
// Landmark geometry
// ----------------------------------------------------------------------------------------
Eigen::Vector2d Landmark::alongWall() const {
  // Seen from the front (looking along -normal), "right" is the normal rotated by +90 deg.
  return Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
}

std::array<Eigen::Vector3d, 4> Landmark::corners() const {
  const Eigen::Vector2d n(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d a = alongWall();
  Eigen::Vector2d c = position;
  double half = 0.5 * width;
  if (type == LandmarkType::DOOR) c = position - n * depth;
  if (type == LandmarkType::PANEL) c = position + n * depth;
  if (isCylinder()) half = radius;
  const double z0 = z_min, z1 = z_min + height;
  auto p = [&](double s, double z) {
    const Eigen::Vector2d q = c + a * s;
    return Eigen::Vector3d(q.x(), q.y(), z);
  };
  return {p(-half, z0), p(half, z0), p(half, z1), p(-half, z1)};
}

Eigen::Vector3d Landmark::centre() const {
  const auto c = corners();
  return 0.25 * (c[0] + c[1] + c[2] + c[3]);
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> Landmark::bounds() const {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e18), hi = Eigen::Vector3d::Constant(-1e18);
  for (const auto& p : landmarkToPrimitives(*this)) {
    const double ex = p.kind == Primitive::CYLINDER ? p.radius
                                                    : std::abs(std::cos(p.yaw)) * p.half_x +
                                                          std::abs(std::sin(p.yaw)) * p.half_y;
    const double ey = p.kind == Primitive::CYLINDER ? p.radius
                                                    : std::abs(std::sin(p.yaw)) * p.half_x +
                                                          std::abs(std::cos(p.yaw)) * p.half_y;
    lo = lo.cwiseMin(Eigen::Vector3d(p.centre.x() - ex, p.centre.y() - ey, p.z0));
    hi = hi.cwiseMax(Eigen::Vector3d(p.centre.x() + ex, p.centre.y() + ey, p.z1));
  }
  for (const auto& c : corners()) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  if (type == LandmarkType::DOOR && frame) {
    const Eigen::Vector2d a = alongWall();
    for (double s : {-1.0, 1.0}) {
      const Eigen::Vector2d q = position + a * s * (0.5 * width + frame_width);
      lo = lo.cwiseMin(Eigen::Vector3d(q.x(), q.y(), z_min));
      hi = hi.cwiseMax(Eigen::Vector3d(q.x(), q.y(), z_min + height + frame_width));
    }
  }
  return {lo, hi};
}

std::vector<Primitive> landmarkToPrimitives(const Landmark& lm) {
  std::vector<Primitive> out;
  const Eigen::Vector2d n(std::cos(lm.yaw), std::sin(lm.yaw));
  const Eigen::Vector2d a = lm.alongWall();
  Primitive p;
  p.landmark_id = lm.id;
  p.yaw = lm.yaw;
  switch (lm.type) {
    case LandmarkType::DOOR:
      if (lm.knob) {
        // Knob: 6 x 6 cm, from the recessed leaf to 2 cm in front of the wall face, on the
        // right seen from the front, at 47 % of the door height.
        p.kind = Primitive::BOX;
        p.material = Material::DOOR_KNOB;
        p.colour = Rgb{200, 185, 110};
        p.centre = lm.position + a * (0.5 * lm.width - 0.09) + n * (0.5 * (0.02 - lm.depth));
        p.half_x = 0.5 * (0.02 + lm.depth);
        p.half_y = 0.03;
        p.z0 = lm.z_min + 0.47 * lm.height - 0.03;
        p.z1 = p.z0 + 0.06;
        out.push_back(p);
      }
      break;
    case LandmarkType::PANEL:
      p.kind = Primitive::BOX;
      p.material = Material::PANEL;
      p.colour = lm.colour;
      p.centre = lm.position + n * (0.5 * lm.depth);
      p.half_x = 0.5 * lm.depth;
      p.half_y = 0.5 * lm.width;
      p.z0 = lm.z_min;
      p.z1 = lm.z_min + lm.height;
      out.push_back(p);
      break;
    case LandmarkType::EXTINGUISHER: {
      p.kind = Primitive::CYLINDER;
      p.material = Material::EXTINGUISHER;
      p.colour = lm.colour;
      p.centre = lm.position;
      p.radius = lm.radius;
      p.z0 = lm.z_min;
      p.z1 = lm.z_min + lm.height;
      out.push_back(p);
      // Black valve head on top and a black hose down the front.
      Primitive head = p;
      head.material = Material::HOSE;
      head.colour = Rgb{20, 20, 20};
      head.radius = 0.4 * lm.radius;
      head.z0 = p.z1;
      head.z1 = p.z1 + 0.07;
      out.push_back(head);
      Primitive hose = p;
      hose.kind = Primitive::BOX;
      hose.material = Material::HOSE;
      hose.colour = Rgb{15, 15, 15};
      hose.centre = lm.position + n * (lm.radius + 0.012) + a * (0.3 * lm.radius);
      hose.half_x = 0.012;
      hose.half_y = 0.012;
      hose.z0 = lm.z_min + 0.08 * lm.height;
      hose.z1 = p.z1 + 0.04;
      out.push_back(hose);
      break;
    }
    case LandmarkType::BIN:
      p.kind = Primitive::CYLINDER;
      p.material = Material::BIN;
      p.colour = lm.colour;
      p.centre = lm.position;
      p.radius = lm.radius;
      p.z0 = lm.z_min;
      p.z1 = lm.z_min + lm.height;
      out.push_back(p);
      break;
  }
  return out;
}

// ----------------------------------------------------------------------------------------
// Grid queries
// ----------------------------------------------------------------------------------------
Eigen::Vector2d World::size() const {
  return Eigen::Vector2d(plan_.width * plan_.resolution, plan_.height * plan_.resolution);
}

Eigen::Vector2i World::cellOf(double x, double y) const {
  return Eigen::Vector2i(static_cast<int>(std::floor((x - plan_.origin.x()) / plan_.resolution)),
                         static_cast<int>(std::floor((y - plan_.origin.y()) / plan_.resolution)));
}

Eigen::Vector2d World::cellCentre(int ix, int iy) const {
  return plan_.origin + plan_.resolution * Eigen::Vector2d(ix + 0.5, iy + 0.5);
}

bool World::isFreeCell(int ix, int iy) const {
  if (ix < 0 || iy < 0 || ix >= plan_.width || iy >= plan_.height) return false;
  return plan_.solid.at<uint8_t>(iy, ix) == 0;
}

bool World::isFree(double x, double y) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  const Eigen::Vector2i c = cellOf(x, y);
  return isFreeCell(c.x(), c.y());
}

double World::clearance(double x, double y) const {
  if (!isFree(x, y)) return 0.0;
  const Eigen::Vector2i c = cellOf(x, y);
  return edt_.at<float>(c.y(), c.x());
}

bool World::isFreeDisc(double x, double y, double radius) const {
  if (!isFree(x, y)) return false;
  // The EDT is measured between cell centres; subtract half a cell diagonal to be safe.
  return clearance(x, y) - 0.71 * plan_.resolution >= radius;
}

cv::Mat World::freeCells() const {
  cv::Mat f;
  cv::compare(plan_.solid, 0, f, cv::CMP_EQ);
  return f / 255;
}

size_t World::freeCellCount() const {
  return static_cast<size_t>(plan_.width) * plan_.height -
         static_cast<size_t>(cv::countNonZero(plan_.solid));
}

// ----------------------------------------------------------------------------------------
// Loading
// ----------------------------------------------------------------------------------------
namespace {

std::string dirOf(const std::string& path) {
  const auto p = path.find_last_of('/');
  return p == std::string::npos ? std::string(".") : path.substr(0, p);
}

std::string joinPath(const std::string& dir, const std::string& rel) {
  if (!rel.empty() && rel[0] == '/') return rel;
  return dir + "/" + rel;
}

bool fileExists(const std::string& p) {
  std::ifstream f(p);
  return f.good();
}

std::string baseName(const std::string& path) {
  std::string b = path.substr(path.find_last_of('/') + 1);
  for (const char* ext : {".world.yaml", ".yaml", ".yml"}) {
    const std::string e(ext);
    if (b.size() > e.size() && b.compare(b.size() - e.size(), e.size(), e) == 0) {
      return b.substr(0, b.size() - e.size());
    }
  }
  return b;
}

// Reading helpers: every failure is reported as "<file>: <field>: <what>".
struct Ctx {
  std::string file;
  std::string* error;
  bool fail(const std::string& field, const std::string& what) const {
    if (error) *error = file + ": " + field + ": " + what;
    return false;
  }
};

bool readDouble(const Ctx& c, const YAML::Node& node, const std::string& key,
                const std::string& field, double* out, bool required) {
  const YAML::Node v = node[key];
  if (!v) return required ? c.fail(field, "missing") : true;
  try {
    const double d = v.as<double>();
    if (!std::isfinite(d)) return c.fail(field, "not a finite number");
    *out = d;
  } catch (const std::exception&) {
    return c.fail(field, "not a number");
  }
  return true;
}

bool readVec(const Ctx& c, const YAML::Node& v, const std::string& field, size_t min_n,
             size_t max_n, std::vector<double>* out) {
  if (!v.IsSequence() || v.size() < min_n || v.size() > max_n) {
    return c.fail(field, "expected a list of " + std::to_string(min_n) +
                             (max_n > min_n ? ".." + std::to_string(max_n) : "") + " numbers");
  }
  out->clear();
  for (size_t i = 0; i < v.size(); ++i) {
    try {
      const double d = v[i].as<double>();
      if (!std::isfinite(d)) return c.fail(field, "not a finite number");
      out->push_back(d);
    } catch (const std::exception&) {
      return c.fail(field, "element " + std::to_string(i) + " is not a number");
    }
  }
  return true;
}

bool readColour(const Ctx& c, const YAML::Node& v, const std::string& field, Rgb* out) {
  if (v.IsScalar()) {
    static const std::map<std::string, Rgb> kNamed = {
        {"blue", Rgb{30, 60, 190}},    {"red", Rgb{200, 25, 25}},     {"green", Rgb{20, 160, 40}},
        {"yellow", Rgb{230, 200, 20}}, {"white", Rgb{235, 235, 230}}, {"grey", Rgb{140, 140, 140}},
        {"brown", Rgb{120, 80, 40}},   {"black", Rgb{20, 20, 20}}};
    const auto it = kNamed.find(v.as<std::string>());
    if (it == kNamed.end())
      return c.fail(field, "unknown colour name '" + v.as<std::string>() + "'");
    *out = it->second;
    return true;
  }
  std::vector<double> rgb;
  if (!readVec(c, v, field, 3, 3, &rgb)) return false;
  for (double d : rgb) {
    if (d < 0 || d > 255) return c.fail(field, "RGB values must be in 0..255");
  }
  *out =
      Rgb{static_cast<uint8_t>(rgb[0]), static_cast<uint8_t>(rgb[1]), static_cast<uint8_t>(rgb[2])};
  return true;
}

// The floor plan of a map_server YAML (common/map_server.h): unknown counts as solid.
bool loadFloorPlan(const std::string& yaml_path, const YAML::Node& root, FloorPlan* plan,
                   std::string* image_path, std::string* error) {
  MapServerMap m;
  if (!loadMapServer(yaml_path, root, &m, error)) return false;
  *image_path = m.image_path;
  plan->resolution = m.resolution;
  plan->origin = m.origin;
  plan->width = m.width;
  plan->height = m.height;
  plan->solid.create(m.height, m.width, CV_8U);
  plan->known.create(m.height, m.width, CV_8U);
  for (int y = 0; y < m.height; ++y) {
    uint8_t* s = plan->solid.ptr<uint8_t>(y);
    uint8_t* k = plan->known.ptr<uint8_t>(y);
    for (int x = 0; x < m.width; ++x) {
      const int8_t v = m.at(x, y);
      s[x] = v == MapServerMap::kFree ? 0 : 1;
      k[x] = v == MapServerMap::kUnknown ? 0 : 1;
    }
  }
  return true;
}

bool parsePose(const Ctx& c, const YAML::Node& v, const std::string& field, Pose2* out) {
  std::vector<double> p;
  if (v.IsMap()) {
    YAML::Node seq;
    seq.push_back(v["x"] ? v["x"] : YAML::Node(0.0));
    seq.push_back(v["y"] ? v["y"] : YAML::Node(0.0));
    seq.push_back(v["theta"] ? v["theta"] : YAML::Node(0.0));
    if (!readVec(c, seq, field, 3, 3, &p)) return false;
  } else if (!readVec(c, v, field, 2, 3, &p)) {
    return false;
  }
  out->x = p[0];
  out->y = p[1];
  out->theta = p.size() > 2 ? p[2] : 0.0;
  return true;
}

bool parseLandmark(const Ctx& c, const YAML::Node& v, const std::string& field, Landmark* lm) {
  if (!v.IsMap()) return c.fail(field, "expected a map");
  if (!v["type"]) return c.fail(field + ".type", "missing");
  const std::string type = v["type"].as<std::string>();
  // Prior knowledge of each class (thesis 6.3: door ~1 x 2 m, extinguisher ~0.15 x 0.40 m;
  // the red bin and the blue panel are the same-colour distractors of Fig. 6.20).
  struct ClassDefaults {
    const char* name;
    LandmarkType type;
    double width, height, depth, radius, z_min;
    Rgb colour;
  };
  static const ClassDefaults kClasses[] = {
      {"door", LandmarkType::DOOR, 1.0, 2.0, 0.04, 0.0, 0.0, Rgb{30, 60, 190}},
      {"extinguisher", LandmarkType::EXTINGUISHER, 1.0, 0.40, 0.04, 0.075, 0.80, Rgb{200, 25, 25}},
      {"bin", LandmarkType::BIN, 1.0, 0.60, 0.04, 0.20, 0.0, Rgb{200, 25, 25}},
      {"panel", LandmarkType::PANEL, 0.50, 0.35, 0.02, 0.0, 1.0, Rgb{30, 60, 190}},
  };
  const ClassDefaults* cls = nullptr;
  for (const auto& k : kClasses) {
    if (type == k.name) cls = &k;
  }
  if (cls == nullptr) {
    return c.fail(field + ".type",
                  "unknown landmark type '" + type + "' (door, extinguisher, bin, panel)");
  }
  lm->type = cls->type;
  lm->width = cls->width;
  lm->height = cls->height;
  lm->depth = cls->depth;
  lm->radius = cls->radius;
  lm->z_min = cls->z_min;
  lm->colour = cls->colour;
  std::vector<double> pos;
  if (!v["position"]) return c.fail(field + ".position", "missing");
  if (!readVec(c, v["position"], field + ".position", 2, 3, &pos)) return false;
  lm->position = Eigen::Vector2d(pos[0], pos[1]);
  if (pos.size() == 3) lm->z_min = pos[2];
  if (!readDouble(c, v, "yaw", field + ".yaw", &lm->yaw,
                  lm->type == LandmarkType::DOOR || lm->type == LandmarkType::PANEL)) {
    return false;
  }
  if (!readDouble(c, v, "z", field + ".z", &lm->z_min, false)) return false;
  if (!readDouble(c, v, "width", field + ".width", &lm->width, false)) return false;
  if (!readDouble(c, v, "height", field + ".height", &lm->height, false)) return false;
  if (!readDouble(c, v, "radius", field + ".radius", &lm->radius, false)) return false;
  if (!readDouble(c, v, "depth", field + ".depth", &lm->depth, false)) return false;
  if (!readDouble(c, v, "frame_width", field + ".frame_width", &lm->frame_width, false)) {
    return false;
  }
  if (v["colour"] && !readColour(c, v["colour"], field + ".colour", &lm->colour)) return false;
  if (v["color"] && !readColour(c, v["color"], field + ".color", &lm->colour)) return false;
  if (v["frame_colour"] &&
      !readColour(c, v["frame_colour"], field + ".frame_colour", &lm->frame_colour)) {
    return false;
  }
  try {
    if (v["frame"]) lm->frame = v["frame"].as<bool>();
    if (v["knob"]) lm->knob = v["knob"].as<bool>();
    if (v["label"]) lm->label = v["label"].as<std::string>();
  } catch (const std::exception&) {
    return c.fail(field, "frame/knob must be true or false, label a string");
  }
  if (lm->isCylinder()) {
    if (!(lm->radius > 0.0) || lm->radius > 2.0)
      return c.fail(field + ".radius", "must be in (0, 2]");
    lm->width = 2.0 * lm->radius;
  } else if (!(lm->width > 0.0) || lm->width > 10.0) {
    return c.fail(field + ".width", "must be in (0, 10]");
  }
  if (!(lm->height > 0.0) || lm->height > 10.0)
    return c.fail(field + ".height", "must be in (0, 10]");
  if (lm->depth < 0.0 || lm->depth > 0.5) return c.fail(field + ".depth", "must be in [0, 0.5]");
  return true;
}

}  // namespace

std::string World::builtinDir() {
  const char* env = std::getenv("COOP_WORLDS_DIR");
  if (env && *env) return env;
  // The package's config/worlds, found as roslaunch's $(find coop_mapping) finds it: a
  // ROS_PACKAGE_PATH entry that is the package (or holds it as coop_mapping/), then an
  // install or devel prefix of CMAKE_PREFIX_PATH (<prefix>/share/coop_mapping).
  namespace fs = std::filesystem;
  auto entries = [](const char* var) {
    std::vector<std::string> out;
    const char* v = std::getenv(var);
    std::stringstream ss(v ? v : "");
    for (std::string e; std::getline(ss, e, ':');)
      if (!e.empty()) out.push_back(e);
    return out;
  };
  std::error_code ec;
  for (const auto& e : entries("ROS_PACKAGE_PATH"))
    for (const fs::path& dir : {fs::path(e), fs::path(e) / "coop_mapping"}) {
      std::ifstream xml(dir / "package.xml");
      const std::string text((std::istreambuf_iterator<char>(xml)),
                             std::istreambuf_iterator<char>());
      if (text.find("<name>coop_mapping</name>") != std::string::npos &&
          fs::is_directory(dir / "config/worlds", ec))
        return (dir / "config/worlds").string();
    }
  for (const auto& e : entries("CMAKE_PREFIX_PATH")) {
    const fs::path dir = fs::path(e) / "share/coop_mapping/config/worlds";
    if (fs::is_directory(dir, ec)) return dir.string();
  }
  return "";
}

std::vector<std::string> World::builtinNames() {
  return {"corridor_30x10", "lab_20x20", "computer_center_60x20", "technologie_fabrik"};
}

World World::fromGrid(const FloorPlan& plan, double wall_height) {
  World w;
  w.name_ = "grid";
  w.plan_ = plan;
  if (w.plan_.known.empty()) w.plan_.known = cv::Mat::ones(plan.solid.size(), CV_8U);
  w.wall_height_ = wall_height;
  w.starts_auto_ = true;
  std::string err;
  w.finalize(&err);
  return w;
}

namespace {
// Parses a YAML file whose top level must be a map; one clear message on failure.
bool loadYamlMap(const std::string& path, YAML::Node* out, std::string* error) {
  try {
    *out = YAML::LoadFile(path);
  } catch (const std::exception& e) {
    if (error) *error = path + ": YAML error: " + e.what();
    return false;
  }
  if (!out->IsMap()) {
    if (error) *error = path + ": expected a YAML map";
    return false;
  }
  return true;
}
// The world file of a path or built-in name (with or without extension).
bool resolveWorldPath(const std::string& path_or_name, std::string* path, std::string* error) {
  *path = path_or_name;
  if (path->find('/') == std::string::npos && !fileExists(*path)) {
    // A built-in name (with or without extension).
    const std::string b = baseName(*path);
    const std::string dir = World::builtinDir();
    *path = dir + "/" + b + ".world.yaml";
    if (!fileExists(*path)) {
      if (error) {
        *error =
            path_or_name + ": no such file and not a built-in world (" +
            (dir.empty() ? "no coop_mapping package on ROS_PACKAGE_PATH / CMAKE_PREFIX_PATH and "
                           "COOP_WORLDS_DIR unset"
                         : dir) +
            ")";
      }
      return false;
    }
  }
  if (!fileExists(*path)) {
    if (error) *error = *path + ": file not found";
    return false;
  }
  return true;
}

// starts: auto (*is_auto) or a map name: [x, y, theta] of free, non-overlapping poses.
bool parseStarts(const Ctx& c, const YAML::Node& starts, const World& w, bool* is_auto,
                 std::map<std::string, Pose2>* out) {
  if (!starts || (starts.IsScalar() && starts.as<std::string>() == "auto")) {
    *is_auto = true;
    return true;
  }
  if (!starts.IsMap()) return c.fail("starts", "expected 'auto' or a map name: [x, y, theta]");
  for (const auto& kv : starts) {
    const std::string name = kv.first.as<std::string>();
    Pose2 p;
    if (!parsePose(c, kv.second, "starts." + name, &p)) return false;
    if (!w.isFreeDisc(p.x, p.y, 0.30)) {
      std::ostringstream os;
      os << "pose (" << p.x << ", " << p.y << ") is in or too close to a wall";
      return c.fail("starts." + name, os.str());
    }
    for (const auto& other : *out) {
      if (std::hypot(other.second.x - p.x, other.second.y - p.y) < 0.9) {
        return c.fail("starts." + name, "overlaps starts." + other.first);
      }
    }
    (*out)[name] = p;
  }
  return true;
}

// landmarks: a list of explicit landmarks, each added to w.
bool parseLandmarks(const Ctx& c, const YAML::Node& lms, World* w) {
  if (!lms) return true;
  if (!lms.IsSequence()) return c.fail("landmarks", "expected a list");
  for (size_t i = 0; i < lms.size(); ++i) {
    const std::string field = "landmarks[" + std::to_string(i) + "]";
    Landmark lm;
    if (!parseLandmark(c, lms[i], field, &lm)) return false;
    std::string why;
    if (!w->addLandmark(lm, &why)) return c.fail(field, why);
  }
  return true;
}

// features: auto (or a map with mode: auto, seed and the counts); counts[3] = doors,
// extinguishers, distractors.
bool parseFeatures(const Ctx& c, const YAML::Node& root, const YAML::Node& feats, double* seed,
                   double counts[3]) {
  double& doors = counts[0];
  double& ext = counts[1];
  double& dis = counts[2];
  if (root["seed"] && !readDouble(c, root, "seed", "seed", seed, false)) return false;
  if (feats.IsScalar()) {
    if (feats.as<std::string>() != "auto") {
      return c.fail("features", "expected 'auto' or a map with mode: auto");
    }
  } else if (feats.IsMap()) {
    if (feats["mode"] && feats["mode"].as<std::string>() != "auto") {
      return c.fail("features.mode", "only 'auto' is supported");
    }
    if (!readDouble(c, feats, "seed", "features.seed", seed, false) ||
        !readDouble(c, feats, "doors", "features.doors", &doors, false) ||
        !readDouble(c, feats, "extinguishers", "features.extinguishers", &ext, false) ||
        !readDouble(c, feats, "distractors", "features.distractors", &dis, false)) {
      return false;
    }
  } else {
    return c.fail("features", "expected 'auto' or a map");
  }
  if (doors < 0 || ext < 0 || dis < 0 || doors > 1000 || ext > 1000 || dis > 1000) {
    return c.fail("features", "counts must be in 0..1000");
  }
  return true;
}
}  // namespace

std::optional<World> World::load(const std::string& path_or_name, std::string* error) {
  std::string path;
  if (!resolveWorldPath(path_or_name, &path, error)) return std::nullopt;
  YAML::Node root;
  if (!loadYamlMap(path, &root, error)) return std::nullopt;
  World w;
  w.path_ = path;
  w.name_ = baseName(path);
  const Ctx c{path, error};
  std::string image_path;
  try {
    if (root["image"]) {
      // A bare map_server floor plan: no landmarks, team placed automatically.
      if (!loadFloorPlan(path, root, &w.plan_, &image_path, error)) return std::nullopt;
      w.starts_auto_ = true;
      if (!w.finalize(error)) return std::nullopt;
      return w;
    }
    if (!root["map"]) {
      c.fail("map", "missing (path of the map_server floor-plan YAML)");
      return std::nullopt;
    }
    const std::string map_path = joinPath(dirOf(path), root["map"].as<std::string>());
    if (!fileExists(map_path)) {
      c.fail("map", "file not found: " + map_path);
      return std::nullopt;
    }
    YAML::Node map_root;
    if (!loadYamlMap(map_path, &map_root, error)) return std::nullopt;
    if (!loadFloorPlan(map_path, map_root, &w.plan_, &image_path, error)) return std::nullopt;
    if (root["name"]) w.name_ = root["name"].as<std::string>();
    if (!readDouble(c, root, "wall_height", "wall_height", &w.wall_height_, false)) {
      return std::nullopt;
    }
    if (!(w.wall_height_ >= 1.0 && w.wall_height_ <= 20.0)) {
      c.fail("wall_height", "must be in [1, 20] m");
      return std::nullopt;
    }
    if (!w.finalize(error)) return std::nullopt;
    if (!parseStarts(c, root["starts"], w, &w.starts_auto_, &w.starts_)) return std::nullopt;
    if (!parseLandmarks(c, root["landmarks"], &w)) return std::nullopt;
    // features: auto
    if (const YAML::Node feats = root["features"]) {
      double seed = 1, counts[3] = {10, 2, 2};
      if (!parseFeatures(c, root, feats, &seed, counts)) return std::nullopt;
      w.placeFeaturesAuto(static_cast<uint32_t>(seed), static_cast<int>(counts[0]),
                          static_cast<int>(counts[1]), static_cast<int>(counts[2]));
    }
  } catch (const std::exception& e) {
    if (error) *error = path + ": " + e.what();
    return std::nullopt;
  }
  w.computeAutoStarts();
  return w;
}

bool World::finalize(std::string* error) {
  if (plan_.width <= 0 || plan_.height <= 0) {
    if (error) *error = path_ + ": image: empty floor plan";
    return false;
  }
  // Distance fields of the free space; cells outside the image are solid, so pad.
  cv::Mat free_pad;
  cv::copyMakeBorder(plan_.solid, free_pad, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(1));
  cv::compare(free_pad, 0, free_pad, cv::CMP_EQ);  // 255 = free
  cv::Mat dc, de;
  cv::distanceTransform(free_pad, dc, cv::DIST_C, 3, CV_32F);
  cv::distanceTransform(free_pad, de, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const cv::Rect inner(1, 1, plan_.width, plan_.height);
  dc(inner).convertTo(cheb_, CV_8U);  // saturates at 255
  edt_ = de(inner).clone() * static_cast<float>(plan_.resolution);
  if (freeCellCount() == 0) {
    if (error) *error = path_ + ": image: the floor plan has no free cell";
    return false;
  }
  rebuildDoorMask();
  computeMainArea();
  computeAutoStarts();
  return true;
}

void World::computeMainArea() {
  // Core: cells where the largest robot's centre fits (clearance >= kTeamClearance); the
  // largest 8-connected core region is the building's main area, its cells within
  // kTeamClearance the free space the robots' bodies cover there.
  // The EDT runs between cell centres: a gap of k free cells has k/2 cells of clearance at
  // its centre, i.e. EDT - half a cell (so a 0.9 m doorway passes at any resolution).
  const float r = static_cast<float>(kTeamClearance + 0.5 * plan_.resolution - 1e-4);
  cv::Mat core;
  cv::compare(edt_, r, core, cv::CMP_GE);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(core, labels, stats, centroids, 8, CV_32S);
  cv::Mat free_mask;
  cv::compare(plan_.solid, 0, free_mask, cv::CMP_EQ);
  if (n <= 1) {
    // Nothing the robot fits in: the largest 4-connected free region stands in.
    const int m = cv::connectedComponentsWithStats(free_mask, labels, stats, centroids, 4, CV_32S);
    int best = 0;
    for (int i = 1; i < m; ++i) {
      if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA))
        best = i;
    }
    cv::compare(labels, best, main_core_, cv::CMP_EQ);
    main_core_ /= 255;
    main_area_ = main_core_.clone();
    return;
  }
  int best = 1;
  for (int i = 2; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  }
  cv::compare(labels, best, main_core_, cv::CMP_EQ);  // 255 = main core
  cv::Mat not_core, dist;
  cv::compare(main_core_, 0, not_core, cv::CMP_EQ);
  cv::distanceTransform(not_core, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::compare(dist, static_cast<float>(kTeamClearance / plan_.resolution), main_area_, cv::CMP_LE);
  cv::bitwise_and(main_area_, free_mask, main_area_);
  main_area_ /= 255;
  main_core_ /= 255;
}

int World::robotIndex(const std::string& robot) {
  auto num = [&](const std::string& prefix) -> int {
    if (robot.compare(0, prefix.size(), prefix) != 0 || robot.size() == prefix.size()) return -1;
    const std::string rest = robot.substr(prefix.size());
    if (!std::all_of(rest.begin(), rest.end(), ::isdigit) || rest.size() > 4) return -1;
    return std::stoi(rest);
  };
  const int m = num("master");
  if (m >= 1) return m - 1 <= 1 ? m - 1 : 40 + m;
  const int s = num("slave");
  if (s >= 1) return 1 + s;
  size_t h = std::hash<std::string>()(robot);
  return 64 + static_cast<int>(h % 64);
}

void World::computeAutoStarts() {
  auto_starts_.clear();
  // The most open cell of the main area's core (the team starts where the building is, not
  // in a closet or a laser-ray artefact); every slot must lie in that core too, so the
  // largest robot can drive between all starts and into the whole main area.
  double best = -1.0;
  Eigen::Vector2i bc(-1, -1);
  for (int iy = 0; iy < plan_.height; ++iy) {
    const float* e = edt_.ptr<float>(iy);
    const uint8_t* core = main_core_.ptr<uint8_t>(iy);
    for (int ix = 0; ix < plan_.width; ++ix) {
      if (core[ix] && e[ix] > best + 1e-6) {
        best = e[ix];
        bc = Eigen::Vector2i(ix, iy);
      }
    }
  }
  if (bc.x() < 0) return;
  // Slots on a 1.2 m lattice around the most open cell, with 0.6 m clearance, nearest first
  // (deterministic tie-break by lattice index).
  const Eigen::Vector2d c = cellCentre(bc.x(), bc.y());
  struct Slot {
    double d;
    int a, b;
    Eigen::Vector2d p;
  };
  std::vector<Slot> slots;
  const double step = 1.2;
  for (int a = -25; a <= 25; ++a) {
    for (int b = -25; b <= 25; ++b) {
      const Eigen::Vector2d p = c + step * Eigen::Vector2d(a, b);
      if (!isFreeDisc(p.x(), p.y(), 0.6)) continue;
      const Eigen::Vector2i pc = cellOf(p.x(), p.y());
      if (!main_core_.at<uint8_t>(pc.y(), pc.x())) continue;
      slots.push_back({(p - c).norm(), a, b, p});
    }
  }
  std::sort(slots.begin(), slots.end(), [](const Slot& l, const Slot& r) {
    if (std::abs(l.d - r.d) > 1e-9) return l.d < r.d;
    if (l.a != r.a) return l.a < r.a;
    return l.b < r.b;
  });
  if (slots.empty()) slots.push_back({0.0, 0, 0, c});
  for (const auto& s : slots) auto_starts_.push_back(Pose2{s.p.x(), s.p.y(), 0.0});
}

std::optional<Pose2> World::startPose(const std::string& robot) const {
  const auto it = starts_.find(robot);
  if (it != starts_.end()) return it->second;
  if (auto_starts_.empty()) return std::nullopt;
  // Auto slots not taken by an explicit start.
  std::vector<Pose2> avail;
  for (const auto& p : auto_starts_) {
    bool taken = false;
    for (const auto& kv : starts_) {
      if (std::hypot(kv.second.x - p.x, kv.second.y - p.y) < 1.0) taken = true;
    }
    if (!taken) avail.push_back(p);
  }
  if (avail.empty()) return std::nullopt;
  const int idx = robotIndex(robot);
  return avail[static_cast<size_t>(idx) % avail.size()];
}

// ----------------------------------------------------------------------------------------
// Landmarks
// ----------------------------------------------------------------------------------------
bool World::addLandmark(Landmark lm, std::string* error) {
  if (!std::isfinite(lm.position.x()) || !std::isfinite(lm.position.y()) ||
      !std::isfinite(lm.yaw)) {
    if (error) *error = "position/yaw not finite";
    return false;
  }
  if (lm.type == LandmarkType::DOOR || lm.type == LandmarkType::PANEL) {
    // Onto the wall face behind the position, at the wall's own angle.
    const double half =
        0.5 * lm.width + (lm.type == LandmarkType::DOOR && lm.frame ? lm.frame_width : 0.0);
    const char* why = nullptr;
    switch (fitWallSpot(&lm.position, &lm.yaw, half, 0.0)) {
      case SPOT_OK:
        break;
      case SPOT_NO_FRONT:
        why = "position: no free space in front of the wall (yaw must point into the room)";
        break;
      case SPOT_NO_WALL:
        why = "position: no wall within 0.7 m behind the landmark";
        break;
      case SPOT_NOT_STRAIGHT:
      case SPOT_BLOCKED:
        why = "position: the wall is not straight over the landmark's width";
        break;
    }
    if (why) {
      if (error) *error = why;
      return false;
    }
  }
  return insertLandmark(lm, error);
}

bool World::insertLandmark(Landmark lm, std::string* error) {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  const bool on_wall = lm.type == LandmarkType::DOOR || lm.type == LandmarkType::PANEL;
  if (on_wall) {
    if (lm.z_min + lm.height + (lm.frame ? lm.frame_width : 0.0) > wall_height_) {
      return fail("height: taller than the wall");
    }
  } else {
    if (!isFree(lm.position.x(), lm.position.y())) return fail("position: inside a wall");
    if (lm.z_min < 0.0 || lm.z_min + lm.height > wall_height_) {
      return fail("z/height: outside floor..ceiling");
    }
  }
  lm.id = static_cast<int>(landmarks_.size());
  // Overlap check on 2D footprints (bounding boxes), 5 cm margin.
  const auto b = lm.bounds();
  for (const auto& o : landmarks_) {
    const auto ob = o.bounds();
    const bool sep = b.second.x() + 0.05 < ob.first.x() || ob.second.x() + 0.05 < b.first.x() ||
                     b.second.y() + 0.05 < ob.first.y() || ob.second.y() + 0.05 < b.first.y() ||
                     b.second.z() < ob.first.z() || ob.second.z() < b.first.z();
    if (!sep)
      return fail(std::string("overlaps landmarks[") + std::to_string(o.id) + "] (" +
                  landmarkTypeName(o.type) + ")");
  }
  landmarks_.push_back(lm);
  for (const auto& p : landmarkToPrimitives(lm)) landmark_prims_.push_back(p);
  rebuildDoorMask();
  return true;
}

void World::rebuildDoorMask() {
  door_mask_ = cv::Mat::zeros(plan_.height, plan_.width, CV_16S);
  const double res = resolution();
  const double depth = wallFaceTolerance() + 2.0 * res;
  for (const auto& lm : landmarks_) {
    if (lm.type != LandmarkType::DOOR) continue;
    const Eigen::Vector2d n(std::cos(lm.yaw), std::sin(lm.yaw));
    const Eigen::Vector2d a = lm.alongWall();
    const double half = 0.5 * lm.width + (lm.frame ? lm.frame_width : 0.0);
    const auto bb = lm.bounds();
    const Eigen::Vector2i c0 = cellOf(bb.first.x() - 2 * res, bb.first.y() - 2 * res);
    const Eigen::Vector2i c1 = cellOf(bb.second.x() + 2 * res, bb.second.y() + 2 * res);
    for (int iy = std::max(0, c0.y()); iy <= std::min(plan_.height - 1, c1.y()); ++iy) {
      for (int ix = std::max(0, c0.x()); ix <= std::min(plan_.width - 1, c1.x()); ++ix) {
        if (isFreeCell(ix, iy)) continue;
        const Eigen::Vector2d d = cellCentre(ix, iy) - lm.position;
        const double s = d.dot(a), off = d.dot(n);
        // Every wall cell a ray from the front can hit inside the opening: the face is the
        // front-most fitted line, a digitised wall at an angle lies up to the tolerance
        // behind it.
        if (std::abs(s) <= half + 0.5 * res && off <= 0.5 * res && off >= -depth) {
          door_mask_.at<int16_t>(iy, ix) = static_cast<int16_t>(lm.id + 1);
        }
      }
    }
  }
}

}  // namespace sim
}  // namespace coop_mapping
