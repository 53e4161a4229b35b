// Map fusion of thesis 6.5.4 ("Combining Multiple Range Images") and 7.3: every slave scan
// arrives with its scanning pose, is transformed by the 4x4 homogeneous T into the map frame,
// refined against the global map by scan registration (beyond the thesis, which left it out
// of scope), inserted into an OctoMap with the true sensor origin, merged into a voxel-
// downsampled coloured global cloud and a global triangle mesh. The masters' 2D grids are
// fused into one global occupancy grid. Exports: PCD/PLY points, OctoMap .bt, mesh PLY, the
// ceiling-cut variants of Figs. 7.10/7.11 and the grid as map_server PGM + YAML.
// ROS-free; PCL and OctoMap stay in the .cpp files (pimpl).
#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "coop_mapping/fusion/fast_octomap_options.h"
#include "coop_mapping/fusion/grid.h"
#include "coop_mapping/fusion/registration.h"
#include "coop_mapping/fusion/scan.h"

namespace octomap {
class OcTree;
}

namespace coop_mapping {
namespace fusion {

struct FusionOptions {
  double octomap_resolution = 0.05;  ///< OctoMap leaf size (m)
  double cloud_voxel = 0.02;         ///< leaf of the global cloud's voxel downsampling (m)
  bool registration = true;          ///< refine each scan against the global cloud
  RegistrationOptions registration_options;
  FastInsertOptions insert_options;
  bool build_mesh = true;  ///< keep per-scan meshes (given or triangulated)
  /// Organized scans (range images) without triangles: the scan-order triangulation of
  /// Fig. 6.28 with its variable range threshold (triangulateOrganized).
  OrganizedMeshOptions organized_mesh;
  double mesh_max_edge = 0.3;  ///< longest triangle edge of unorganized scans' meshes
  /// Unorganized scans without triangles are meshed (triangulateUnorganized) on this leaf
  /// (<= 0: not meshed).
  double mesh_voxel = 0.05;
  size_t min_points = 10;  ///< fewer finite points -> scan rejected
};

enum class FuseStatus { FUSED, DUPLICATE, REJECTED };

struct FuseReport {
  FuseStatus status = FuseStatus::REJECTED;
  std::string message;
  /// Pose the scan was fused with (the given one, refined by registration when accepted).
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  RegistrationResult registration;
  size_t points = 0;  ///< finite points fused
  double register_ms = 0.0, insert_ms = 0.0;
};

/// One occupied OctoMap leaf (possibly a pruned inner node of size > resolution).
struct Voxel {
  Eigen::Vector3f center;
  float size;
};

struct ExportOptions {
  /// Ceiling-cut variants (Figs. 7.10/7.11): points / triangles above this z are dropped.
  double ceiling_cut_height = 2.2;
  /// File names are <prefix>_map.pcd, <prefix>_map.ply, <prefix>_map.bt, <prefix>_mesh.ply,
  /// <prefix>_map_no_ceiling.{pcd,ply}, <prefix>_mesh_no_ceiling.ply, and grid.pgm/grid.yaml.
  std::string prefix = "global";
  std::string grid_name = "grid";
  bool binary = true;  ///< binary PCD/PLY
};

class MapFusion {
 public:
  explicit MapFusion(const FusionOptions& options = {});
  ~MapFusion();
  MapFusion(const MapFusion&) = delete;
  MapFusion& operator=(const MapFusion&) = delete;

  const FusionOptions& options() const;

  /// @brief Fuses one scan (6.5.4 steps 1-3 + registration). A scan of a task (identity
  /// (master, task_id), or (source, task_id) when the master is unknown) fused before is
  /// reported DUPLICATE and ignored; bad input is REJECTED with a message.
  FuseReport addScan(const Scan& scan);
  /// @brief Whether the task (owner, task_id) is fused; owner = the scan's master, or its
  /// source when the scan named no master.
  bool hasScan(const std::string& owner, uint32_t task_id) const;

  size_t scanCount() const;
  size_t inputPointCount() const;     ///< finite points of all fused scans
  size_t pointCount() const;          ///< points of the downsampled global cloud
  size_t occupiedVoxelCount() const;  ///< occupied leaves at the finest resolution
  size_t meshTriangleCount() const;

  /// @brief The downsampled global cloud (voxel centroids, mean colour), points above max_z
  /// dropped (the ceiling cut).
  std::vector<ColoredPoint> globalCloud(
      double max_z = std::numeric_limits<double>::infinity()) const;
  /// @brief All map-frame points of the target region used for registration (voxel centroids).
  std::vector<Eigen::Vector3f> globalPoints() const;
  /// @brief The global mesh; triangles with a vertex above max_z dropped.
  TriangleMesh globalMesh(double max_z = std::numeric_limits<double>::infinity()) const;
  /// @brief Occupied leaves of the OctoMap (pruned), optionally below max_z.
  std::vector<Voxel> occupiedVoxels(double max_z = std::numeric_limits<double>::infinity()) const;
  const octomap::OcTree& octree() const;

  /// @brief Stores the latest grid of one master (replaces its previous grid).
  void setGrid(const std::string& source, const OccupancyGrid2D& grid);
  /// @brief Max-evidence merge of the masters' latest grids.
  OccupancyGrid2D globalGrid() const;
  size_t gridCount() const;

  bool saveOctomap(const std::string& path, std::string* error) const;
  /// @brief Writes every export into `dir` (created); lists written files in *files. Exports
  /// without data (no scans, no mesh, no grid) are skipped and named in *notes; returns false
  /// only when nothing could be written (*notes then says why).
  bool saveAll(const std::string& dir, const ExportOptions& options,
               std::vector<std::string>* files, std::string* notes) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fusion
}  // namespace coop_mapping
