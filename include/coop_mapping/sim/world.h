// ROS-free simulated world (issue 3): a map_server-style floor plan extruded to a 3D
// building, plus landmarks (doors, fire extinguishers, distractors) and robot start poses.
//
// Used by the simulated drivers (odete_sim, rosi_sim) and reused by other domains
// (feature evaluation sets, exploration ground truth, the strategy simulator). No ROS here.
//
// Coordinates: the world frame is the frame of the floor plan (map_server convention: the
// YAML `origin` is the position of the lower-left pixel's lower-left corner). z = 0 is the
// floor, z = wall_height the ceiling. Angles in radians, counter-clockwise from +x.
//
// Files (see doc/sim.md for the full format):
//   floor plan YAML (map_server): image, resolution, origin, occupied_thresh, free_thresh,
//     negate [, mode]. Pixels classified "unknown" count as SOLID (outside the building);
//     cells outside the image are solid too, so every ray ends on a wall.
//   world YAML: map (path of the floor-plan YAML or image, relative to the world file),
//     wall_height, starts ({name: [x, y, theta]} or "auto"), landmarks (list), features
//     ("auto" or {mode: auto, seed, doors, extinguishers, distractors}), seed.
//   World::load() accepts either file; a bare floor plan gets starts: auto and no landmarks.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace coop_mapping {
namespace sim {

/// Planar pose (x, y, theta) in the world frame.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

/// 8-bit RGB colour.
struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

/// Surface materials: colour for the renderer, remission for the laser scanners (5.3.2).
enum class Material : uint8_t {
  NONE = 0,  ///< nothing hit (max range)
  WALL,
  FLOOR,
  CEILING,
  DOOR,  ///< door leaf (recessed into the wall)
  DOOR_FRAME,
  DOOR_KNOB,
  EXTINGUISHER,  ///< red body
  HOSE,          ///< black hose / head of the extinguisher
  BIN,           ///< red distractor bin
  PANEL,         ///< blue distractor panel
  ROBOT_BODY,
  ROBOT_DARK,  ///< wheels, sensor housings
  CUBE_AXLE,   ///< green axle cubes of a slave (5.3.1)
  CUBE_HEAD,   ///< yellow head cube of a slave
  BEACON,      ///< high-remission beacon of a master (5.3.2)
};

/// @brief Laser remission (0..1) of a material; beacons are very high (thesis 5.3.2).
double remission(Material m);
/// @brief Name of a material ("wall", "door", ...), for logs and tests.
const char* materialName(Material m);

enum class LandmarkType : uint8_t {
  DOOR = 0,
  EXTINGUISHER = 1,
  BIN = 2,    ///< distractor: red like an extinguisher, wrong size
  PANEL = 3,  ///< distractor: blue like a door, wrong size
};
/// @brief "door", "extinguisher", "bin", "panel".
const char* landmarkTypeName(LandmarkType t);

/// One landmark with its full 3D geometry (ground truth for evaluation).
///
/// Wall-mounted landmarks (DOOR, PANEL): `position` is the centre of the bottom edge of the
/// leaf ON THE WALL FACE (z = 0 for doors), `yaw` the outward wall normal (pointing into the
/// free space, i.e. towards a viewer). The door leaf is recessed by `depth` into the wall;
/// the frame (width `frame_width`) is flush with the wall face; the knob is on the right
/// seen from the front. Cylinders (EXTINGUISHER, BIN): `position` is the axis, `z_min` the
/// bottom, `yaw` the direction the hose faces (extinguishers hang on a wall, facing out).
struct Landmark {
  int id = 0;  ///< index in World::landmarks()
  LandmarkType type = LandmarkType::DOOR;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  double z_min = 0.0;
  double width = 1.0;  ///< doors/panels: along the wall; cylinders: 2 * radius
  double height = 2.0;
  double radius = 0.0;  ///< cylinders only
  double depth = 0.04;  ///< doors: recess into the wall; panels: thickness (protrudes)
  double frame_width = 0.06;
  bool frame = true;
  bool knob = true;
  Rgb colour;                       ///< leaf / body colour
  Rgb frame_colour{235, 235, 230};  ///< doors: frame colour
  std::string label;                ///< free text from the world file

  bool isDistractor() const { return type == LandmarkType::BIN || type == LandmarkType::PANEL; }
  bool isCylinder() const {
    return type == LandmarkType::EXTINGUISHER || type == LandmarkType::BIN;
  }
  /// @brief Unit vector along the wall, to the right seen from the front (wall-mounted).
  Eigen::Vector2d alongWall() const;
  /// @brief The 4 corners of the visible face: bottom-left, bottom-right, top-right, top-left
  /// seen from the front. Doors: the leaf (recessed); panels: the front face; cylinders: the
  /// silhouette rectangle facing `yaw`.
  std::array<Eigen::Vector3d, 4> corners() const;
  /// @brief Centre of the visible face (3D).
  Eigen::Vector3d centre() const;
  /// @brief Axis-aligned 3D bounding box (min, max) including frame/hose.
  std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds() const;
};

/// A 3D primitive with a vertical axis: a yawed box or a vertical cylinder (z0..z1).
/// Landmarks, other robots and furniture are made of these.
struct Primitive {
  enum Kind : uint8_t { BOX = 0, CYLINDER = 1 };
  Kind kind = BOX;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  double half_x = 0.1, half_y = 0.1;  ///< BOX half sizes in its own frame
  double radius = 0.1;                ///< CYLINDER
  double z0 = 0.0, z1 = 1.0;
  Material material = Material::ROBOT_BODY;
  Rgb colour{150, 150, 150};
  int landmark_id = -1;  ///< >= 0 for landmark parts
  int robot_id = -1;     ///< >= 0 for parts of another robot
};

/// Result of a 3D ray cast.
struct RayHit {
  double range = 0.0;  ///< distance along the (unit) ray; = max_range when nothing hit
  Material material = Material::NONE;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  int landmark_id = -1;
  int robot_id = -1;
  bool hit() const { return material != Material::NONE; }
};

/// `features: auto` result for one kind of landmark (World::featureReport()).
struct FeatureCount {
  int asked = 0;
  int placed = 0;
  int outside_main = 0;  ///< placed with no main free area in front (too few spots in it)
  /// Empty when placed == asked; else why fewer, e.g. "6 found no spot: 40 spots on wall
  /// runs >= 1.42 m with 1.0 m free in front, 40 within 0.6 m of a landmark or start".
  std::string why;
};

/// What `features: auto` asked and placed, and the wall runs it found.
struct FeatureReport {
  bool requested = false;
  uint32_t seed = 0;
  FeatureCount doors, extinguishers, distractors;
  int wall_runs = 0;        ///< straight wall runs >= 0.5 m at any angle
  double wall_run_m = 0.0;  ///< their total length (m)
  /// @brief One line: "features: doors 20 asked, 20 placed; extinguishers 4 asked, 4 placed;
  /// distractors 2 asked, 2 placed (312 wall runs, 1480 m)", with the reasons when fewer.
  std::string summary() const;
};

/// A straight run of wall face found in the floor plan (any angle).
struct WallRun {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  ///< ends on the wall face
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();  ///< unit, into the free space
  double length() const { return (b - a).norm(); }
};

/// The grid of the floor plan: cell (ix, iy) covers
/// [ox + ix*res, ox + (ix+1)*res) x [oy + iy*res, oy + (iy+1)*res); iy = 0 is the BOTTOM row
/// (the image is flipped on load, like map_server).
struct FloorPlan {
  double resolution = 0.05;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  int width = 0, height = 0;
  cv::Mat solid;  ///< CV_8U, height x width, row iy; 1 = occupied or unknown, 0 = free
  cv::Mat known;  ///< CV_8U, 1 = the image says free or occupied, 0 = unknown
};

/// The simulated building.
class World {
 public:
  /// @brief Loads a world YAML or a bare map_server floor-plan YAML, or a built-in world by
  /// name ("computer_center_60x20"). On error returns nullopt and *error names the file and
  /// the field ("corridor.world.yaml: landmarks[3].width: must be > 0").
  static std::optional<World> load(const std::string& path_or_name, std::string* error);
  /// @brief Directory of the built-in worlds: env COOP_WORLDS_DIR, else the coop_mapping
  /// package's config/worlds on ROS_PACKAGE_PATH or CMAKE_PREFIX_PATH; "" when none.
  static std::string builtinDir();
  /// @brief Names of the built-in worlds.
  static std::vector<std::string> builtinNames();
  /// @brief Builds a world from an already made grid (tests, the strategy simulator).
  static World fromGrid(const FloorPlan& plan, double wall_height = 2.5);

  const std::string& name() const { return name_; }
  const std::string& sourcePath() const { return path_; }
  const FloorPlan& plan() const { return plan_; }
  double resolution() const { return plan_.resolution; }
  const Eigen::Vector2d& origin() const { return plan_.origin; }
  /// @brief World size in metres (width, height).
  Eigen::Vector2d size() const;
  double wallHeight() const { return wall_height_; }

  /// @brief Cell of a world point (may be outside the grid).
  Eigen::Vector2i cellOf(double x, double y) const;
  /// @brief Centre of a cell.
  Eigen::Vector2d cellCentre(int ix, int iy) const;
  /// @brief True if the cell is inside the grid and free (unknown and outside = solid).
  bool isFreeCell(int ix, int iy) const;
  /// @brief True if the point lies in a free cell.
  bool isFree(double x, double y) const;
  /// @brief True if a disc of `radius` around (x, y) touches no solid cell.
  bool isFreeDisc(double x, double y, double radius) const;
  /// @brief Distance (m) from a point to the nearest solid cell centre's cell border
  /// (Euclidean distance transform of the free space; 0 in solid cells).
  double clearance(double x, double y) const;
  /// @brief Ground-truth free cells (CV_8U, 1 = free), same layout as plan().solid.
  cv::Mat freeCells() const;
  /// @brief Number of free cells and their area (m^2).
  size_t freeCellCount() const;

  /// @brief 2D ray cast against the floor plan only (DDA over the grid, exact to rounding):
  /// distance from (x, y) along `angle` to the first solid cell border, or max_range.
  /// Returns 0 when the start is inside a solid cell. *face_axis (optional) gets the axis of
  /// the crossed cell border: 0 = a wall face normal to x, 1 = normal to y, -1 = no hit.
  double castRay(double x, double y, double angle, double max_range,
                 int* face_axis = nullptr) const;
  /// @brief Planar ray cast at height z: walls (door recesses included), landmark primitives
  /// whose z range contains z, and `extra` primitives (other robots).
  RayHit castRay2d(double x, double y, double z, double angle, double max_range,
                   const std::vector<Primitive>* extra = nullptr) const;
  /// @brief A full planar scan: ranges[i] along angle0 + i * increment (world angles).
  /// Primitives are filtered by z once. ranges/materials may be null; n beams.
  void planarScan(double x, double y, double z, double angle0, double increment, int n,
                  double max_range, const std::vector<Primitive>* extra, float* ranges,
                  Material* materials = nullptr) const;
  /// @brief 3D ray cast in the extruded building: walls up to wall height, floor (z = 0),
  /// ceiling (z = wall height), recessed doors, landmark cylinders/boxes, `extra`.
  /// `dir` need not be unit; range is in metres along it.
  RayHit castRay3d(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
                   const std::vector<Primitive>* extra = nullptr) const;
  /// @brief Fast path for many rays: castRay3d against a precollected primitive list
  /// (e.g. visiblePrimitives()); `unit_dir` must be normalised.
  RayHit castRay3d(const Eigen::Vector3d& origin, const Eigen::Vector3d& unit_dir, double max_range,
                   const std::vector<const Primitive*>& prims) const;
  /// @brief Landmark primitives and `extra` that a sensor at `origin` can see: within
  /// max_range, in the half space (p - origin) . forward >= -extent (forward = 0: all
  /// directions), and not hidden behind walls (2D line of sight to the centre or a side).
  std::vector<const Primitive*> visiblePrimitives(const Eigen::Vector3d& origin,
                                                  const Eigen::Vector2d& forward, double max_range,
                                                  const std::vector<Primitive>* extra) const;

  /// @brief Landmarks with their 3D geometry (ground truth). Ids are indices.
  const std::vector<Landmark>& landmarks() const { return landmarks_; }
  /// @brief The primitives the landmarks are made of (bodies, hoses, knobs, panels).
  const std::vector<Primitive>& landmarkPrimitives() const { return landmark_prims_; }
  /// @brief Adds a landmark; doors and panels are snapped onto the wall face behind them at
  /// any angle (yaw = normal of the line fitted to the face, see fitWallSpot); false + error
  /// on conflict.
  bool addLandmark(Landmark lm, std::string* error);

  /// @brief Start pose of a robot by name; in `starts: auto` mode (or for names the world
  /// file does not list) the team is put on a 1.2 m lattice around the most open cell of
  /// the main free area (mainFreeArea()), every slot with 0.6 m clearance and reachable from
  /// that cell by the team's largest robot: index 0 = master1, 1 = master2, 2.. = slave1..
  /// (robotIndex()), nearest first.
  std::optional<Pose2> startPose(const std::string& robot) const;
  /// @brief Start poses the world file lists explicitly.
  const std::map<std::string, Pose2>& explicitStarts() const { return starts_; }
  /// @brief Slot index of a robot name in the auto layout (master1 = 0, master2 = 1,
  /// slaveK = 1 + K, other names hash to >= 64).
  static int robotIndex(const std::string& robot);

  /// @brief Places `doors` doors, `extinguishers` extinguishers and `distractors`
  /// distractors along straight wall runs at any angle (wallRuns()), each with free space in
  /// front that the team can reach (mainFreeArea()), deterministically from `seed`
  /// (features: auto). Returns the number placed of each; featureReport() says how many
  /// were asked and placed and, if fewer, why.
  std::array<int, 3> placeFeaturesAuto(uint32_t seed, int doors, int extinguishers,
                                       int distractors);
  /// @brief What the last placeFeaturesAuto() asked and placed (requested = false if none).
  const FeatureReport& featureReport() const { return feature_report_; }
  /// @brief Straight runs of the free-space boundary at any angle, >= min_length (m): the
  /// boundary contours of the free cells (OpenCV findContours) split by approxPolyDP with
  /// wallFaceTolerance(), each piece line-fitted (fitLine); `a`/`b` lie on the wall face.
  std::vector<WallRun> wallRuns(double min_length) const;
  /// @brief How far a straight wall face may deviate from its fitted line (m): the
  /// staircase of a digitised wall at any angle (<= 1.5 cells) plus 3 cm of map noise.
  double wallFaceTolerance() const { return 1.5 * plan_.resolution + 0.03; }
  /// @brief The building's main free area (CV_8U, 1 = in it, layout of plan().solid): the
  /// free cells within kTeamClearance of the largest connected region of cells with
  /// clearance >= kTeamClearance, i.e. where the team's largest robot can drive from
  /// there (closets behind narrow gaps and laser-ray artefacts are outside).
  const cv::Mat& mainFreeArea() const { return main_area_; }
  /// @brief True if (x, y) lies in mainFreeArea().
  bool inMainFreeArea(double x, double y) const;
  /// Clearance of the team's largest robot: Odete2's 0.40 m collision radius + 5 cm.
  static constexpr double kTeamClearance = 0.45;

 private:
  bool finalize(std::string* error);  ///< builds distance fields, main area, door masks
  void computeMainArea();
  // Fits the wall face behind a wall-mounted spot: from *pos (near the wall) and *yaw (about
  // its outward normal), rays cast back along the normal at every cell over [-half, half]
  // along the wall give the face points; a line fit gives the normal (three times). On success
  // *pos is on the front-most face line (no wall cell in front of it), *yaw its normal, and
  // the strip of `front` metres in front of it is free.
  enum SpotResult { SPOT_OK = 0, SPOT_NO_FRONT, SPOT_NO_WALL, SPOT_NOT_STRAIGHT, SPOT_BLOCKED };
  SpotResult fitWallSpot(Eigen::Vector2d* pos, double* yaw, double half, double front) const;
  // Step of fitWallSpot(): the largest offset along nn (from c) of the wall cells' outlines
  // over the span |s| <= half about the foot of p_in on the fitted line (at least rmax).
  double frontMostOffset(const Eigen::Vector2d& c, const Eigen::Vector2d& nn, double rmin,
                         double rmax, double probe, const Eigen::Vector2d& p_in, double half) const;
  // The checks of addLandmark() after the wall fit: height, overlap; then stores it.
  bool insertLandmark(Landmark lm, std::string* error);
  void rebuildDoorMask();
  // Walls hit at `hit->range`: turns the hit into a door leaf (recessed) or frame hit when
  // the wall cell (hx, hy) lies behind a door and the ray comes from the front.
  // The door's wall face is the fitted line (any yaw): the leaf is `depth` behind it.
  void applyDoor(int hx, int hy, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                 RayHit* hit) const;
  // DDA from (x, y) along the unit 2D direction (dx, dy), accelerated by jumps over the
  // chessboard distance field (exact: a jump never leaves the free box around the cell).
  // Returns the distance to the first solid cell border, or t_max (face_axis = -2) when none
  // is closer; 0 with face_axis = -1 when the start is not free. (hx, hy) = hit cell.
  double dda(double x, double y, double dx, double dy, double t_max, int* face_axis, int* hx,
             int* hy) const;
  RayHit castRayImpl(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range,
                     const Primitive* const* prims, size_t n_prims) const;
  void computeAutoStarts();

  std::string name_, path_;
  FloorPlan plan_;
  double wall_height_ = 2.5;
  cv::Mat cheb_;       ///< CV_8U chessboard distance (cells, capped 255) of free cells
  cv::Mat edt_;        ///< CV_32F Euclidean distance (m) of free cells to solid
  cv::Mat door_mask_;  ///< CV_16S: door index + 1 of wall cells behind a door, else 0
  cv::Mat main_area_;  ///< CV_8U, 1 = main free area (mainFreeArea())
  cv::Mat main_core_;  ///< CV_8U, 1 = its core: cells the largest robot's centre can reach
  FeatureReport feature_report_;
  std::vector<Landmark> landmarks_;
  std::vector<Primitive> landmark_prims_;
  std::map<std::string, Pose2> starts_;
  std::vector<Pose2> auto_starts_;
  bool starts_auto_ = false;
};

/// @brief Primitives of one landmark (body, hose, head, knob...).
std::vector<Primitive> landmarkToPrimitives(const Landmark& lm);

/// @brief Normalises an angle to (-pi, pi].
double wrapAngle(double a);

}  // namespace sim
}  // namespace coop_mapping
