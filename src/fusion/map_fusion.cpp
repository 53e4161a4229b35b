// Map fusion (thesis 6.5.4, 7.3): see map_fusion.h.
#include "coop_mapping/fusion/map_fusion.h"

#include <octomap/OcTree.h>
#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "coop_mapping/fusion/fast_octomap.h"

namespace coop_mapping {
namespace fusion {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Running centroid of one voxel of the global cloud.
struct VoxelAcc {
  double x = 0, y = 0, z = 0, r = 0, g = 0, b = 0, i = 0;
  uint32_t n = 0;
  ColoredPoint mean() const {
    ColoredPoint p;
    p.x = static_cast<float>(x / n);
    p.y = static_cast<float>(y / n);
    p.z = static_cast<float>(z / n);
    p.r = static_cast<uint8_t>(std::lround(r / n));
    p.g = static_cast<uint8_t>(std::lround(g / n));
    p.b = static_cast<uint8_t>(std::lround(b / n));
    p.intensity = static_cast<float>(i / n);
    return p;
  }
};

pcl::PointCloud<pcl::PointXYZRGB> toPcl(const std::vector<ColoredPoint>& pts) {
  pcl::PointCloud<pcl::PointXYZRGB> c;
  c.reserve(pts.size());
  for (const auto& p : pts) {
    pcl::PointXYZRGB q(p.r, p.g, p.b);
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    c.push_back(q);
  }
  return c;
}

bool writeCloud(const std::string& path, const std::vector<ColoredPoint>& pts, bool binary,
                std::string* err) {
  if (pts.empty()) {
    if (err) *err = path + ": no points";
    return false;
  }
  const auto c = toPcl(pts);
  int rc;
  try {
    if (path.size() > 4 && path.substr(path.size() - 4) == ".ply")
      rc = binary ? pcl::io::savePLYFileBinary(path, c) : pcl::io::savePLYFileASCII(path, c);
    else
      rc = binary ? pcl::io::savePCDFileBinary(path, c) : pcl::io::savePCDFileASCII(path, c);
  } catch (const std::exception& e) {
    if (err) *err = path + ": " + e.what();
    return false;
  }
  if (rc != 0 && err) *err = "cannot write " + path;
  return rc == 0;
}

bool writeMesh(const std::string& path, const TriangleMesh& mesh, bool binary, std::string* err) {
  if (mesh.triangles.empty()) {
    if (err) *err = path + ": no triangles";
    return false;
  }
  pcl::PolygonMesh m;
  pcl::toPCLPointCloud2(toPcl(mesh.vertices), m.cloud);
  m.polygons.resize(mesh.triangles.size());
  for (size_t i = 0; i < mesh.triangles.size(); ++i)
    m.polygons[i].vertices.assign(mesh.triangles[i].begin(), mesh.triangles[i].end());
  int rc;
  try {
    rc = binary ? pcl::io::savePLYFileBinary(path, m) : pcl::io::savePLYFile(path, m);
  } catch (const std::exception& e) {
    if (err) *err = path + ": " + e.what();
    return false;
  }
  if (rc != 0 && err) *err = "cannot write " + path;
  return rc == 0;
}

}  // namespace

struct MapFusion::Impl {
  explicit Impl(const FusionOptions& o)
      : options(o), tree(o.octomap_resolution), registration(o.registration_options) {}

  uint64_t voxelKey(const ColoredPoint& p) const {
    // 21 bits per axis (+-2^20 leaves: +-20 km at 2 cm).
    auto q = [&](float v) {
      return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v / options.cloud_voxel)) +
                                   (int64_t(1) << 20)) &
             ((uint64_t(1) << 21) - 1);
    };
    return (q(p.x) << 42) | (q(p.y) << 21) | q(p.z);
  }

  void accumulate(const ColoredPoint& p) {
    // Incremental voxel-grid downsampling (centroid + mean colour per leaf, as
    // pcl::VoxelGrid): a hash from leaf to accumulator avoids refiltering the whole map
    // after every scan.
    const uint64_t k = voxelKey(p);
    auto it = index.find(k);
    if (it == index.end()) {
      it = index.emplace(k, voxels.size()).first;
      voxels.emplace_back();
    }
    VoxelAcc& a = voxels[it->second];
    a.x += p.x;
    a.y += p.y;
    a.z += p.z;
    a.r += p.r;
    a.g += p.g;
    a.b += p.b;
    a.i += p.intensity;
    ++a.n;
  }

  FusionOptions options;
  octomap::OcTree tree;
  ScanRegistration registration;
  std::unordered_map<uint64_t, size_t> index;
  std::vector<VoxelAcc> voxels;  ///< in creation order (deterministic exports)
  std::set<std::string> fused;
  size_t input_points = 0;
  TriangleMesh mesh;
  std::map<std::string, OccupancyGrid2D> grids;
};

MapFusion::MapFusion(const FusionOptions& options) : impl_(new Impl(options)) {}
MapFusion::~MapFusion() = default;
const FusionOptions& MapFusion::options() const { return impl_->options; }

// The task's identity: its owner master and id (the slave that scanned it does not matter).
static std::string scanKey(const std::string& owner, uint32_t task_id) {
  return owner + "#" + std::to_string(task_id);
}

static const std::string& scanOwner(const Scan& s) {
  return s.master.empty() ? s.source : s.master;
}

bool MapFusion::hasScan(const std::string& owner, uint32_t task_id) const {
  return impl_->fused.count(scanKey(owner, task_id)) != 0;
}

FuseReport MapFusion::addScan(const Scan& scan) {
  Impl& m = *impl_;
  FuseReport rep;
  rep.pose = scan.pose;
  const std::string key = scanKey(scanOwner(scan), scan.task_id);
  std::ostringstream what;
  what << "scan of task " << scan.task_id << (scan.master.empty() ? "" : " of " + scan.master)
       << (scan.source.empty() ? "" : " from " + scan.source);
  if (m.fused.count(key)) {
    rep.status = FuseStatus::DUPLICATE;
    rep.message = what.str() + " already fused; ignored";
    return rep;
  }
  if (!validPose(scan.pose)) {
    rep.message = what.str() + " rejected: scanning pose is not finite or not a rotation";
    return rep;
  }
  size_t finite = 0;
  for (const auto& p : scan.points) finite += p.finite() ? 1 : 0;
  if (finite < m.options.min_points) {
    rep.message = what.str() + " rejected: only " + std::to_string(finite) + " finite points";
    return rep;
  }

  // 6.5.4 step 2: the 4x4 homogeneous T from the scanning pose; step 3: transform.
  Eigen::Isometry3d pose = scan.pose;
  std::vector<ColoredPoint> pts = transformPoints(scan.points, homogeneousTransform(pose), true);

  // Registration against the global map (not in the thesis, see registration.h).
  if (m.options.registration && !m.voxels.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Eigen::Vector3f> src;
    src.reserve(finite);
    for (const auto& p : pts)
      if (p.finite()) src.emplace_back(p.x, p.y, p.z);
    rep.registration = m.registration.align(src, globalPoints(), pose.translation());
    if (rep.registration.accepted) {
      pose = rep.registration.correction * pose;
      pts = transformPoints(scan.points, homogeneousTransform(pose), true);
    }
    rep.register_ms = msSince(t0);
  }
  rep.pose = pose;

  // OctoMap with the true sensor origin.
  const auto t1 = std::chrono::steady_clock::now();
  octomap::Pointcloud pc;
  pc.reserve(finite);
  for (const auto& p : pts)
    if (p.finite()) pc.push_back(p.x, p.y, p.z);
  const Eigen::Vector3d o = pose.translation();
  insertScanFast(m.tree, pc, octomap::point3d(o.x(), o.y(), o.z()), m.options.insert_options);
  rep.insert_ms = msSince(t1);

  for (const auto& p : pts)
    if (p.finite()) m.accumulate(p);

  // Mesh: the scan's own triangles, else the organized range image triangulated in its scan
  // order (Fig. 6.28) in the sensor frame and carried into the map by the scan's T, else
  // (dense clouds without their layout) a greedy projection triangulation of the downsampled
  // scan.
  if (m.options.build_mesh) {
    std::vector<std::array<uint32_t, 3>> tris = scan.triangles;
    const std::vector<ColoredPoint>* verts = &pts;
    TriangleMesh own;
    if (tris.empty() && scan.height > 1) {
      tris = triangulateOrganized(scan.points, scan.width, scan.height, m.options.organized_mesh);
    } else if (tris.empty() && m.options.mesh_voxel > 0) {
      own = triangulateUnorganized(scan.points, m.options.mesh_voxel, m.options.mesh_max_edge);
      own.vertices = transformPoints(own.vertices, homogeneousTransform(pose), true);
      tris = own.triangles;
      verts = &own.vertices;
    }
    std::vector<int64_t> remap(verts->size(), -1);
    for (const auto& t : tris) {
      bool ok = true;
      for (uint32_t v : t) ok = ok && v < verts->size() && (*verts)[v].finite();
      if (!ok) continue;
      std::array<uint32_t, 3> nt;
      for (int j = 0; j < 3; ++j) {
        if (remap[t[j]] < 0) {
          remap[t[j]] = static_cast<int64_t>(m.mesh.vertices.size());
          m.mesh.vertices.push_back((*verts)[t[j]]);
        }
        nt[j] = static_cast<uint32_t>(remap[t[j]]);
      }
      m.mesh.triangles.push_back(nt);
    }
  }

  m.fused.insert(key);
  m.input_points += finite;
  rep.points = finite;
  rep.status = FuseStatus::FUSED;
  std::ostringstream msg;
  msg << what.str() << " fused: " << finite << " points";
  if (m.options.registration && rep.register_ms > 0) {
    if (rep.registration.accepted)
      msg << ", registration corrected " << rep.registration.origin_shift << " m / "
          << rep.registration.rotation * 180 / M_PI << " deg (overlap " << rep.registration.overlap
          << ")";
    else
      msg << ", registration not applied (" << rep.registration.message << ")";
  }
  rep.message = msg.str();
  return rep;
}

size_t MapFusion::scanCount() const { return impl_->fused.size(); }
size_t MapFusion::inputPointCount() const { return impl_->input_points; }
size_t MapFusion::pointCount() const { return impl_->voxels.size(); }
size_t MapFusion::meshTriangleCount() const { return impl_->mesh.triangles.size(); }

size_t MapFusion::occupiedVoxelCount() const {
  const auto& t = impl_->tree;
  const unsigned depth = t.getTreeDepth();
  size_t n = 0;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it)
    if (t.isNodeOccupied(*it)) n += size_t(1) << (3 * (depth - it.getDepth()));
  return n;
}

std::vector<ColoredPoint> MapFusion::globalCloud(double max_z) const {
  std::vector<ColoredPoint> out;
  out.reserve(impl_->voxels.size());
  for (const auto& v : impl_->voxels) {
    const ColoredPoint p = v.mean();
    if (p.z <= max_z) out.push_back(p);
  }
  return out;
}

std::vector<Eigen::Vector3f> MapFusion::globalPoints() const {
  std::vector<Eigen::Vector3f> out;
  out.reserve(impl_->voxels.size());
  for (const auto& v : impl_->voxels) {
    const ColoredPoint p = v.mean();
    out.emplace_back(p.x, p.y, p.z);
  }
  return out;
}

TriangleMesh MapFusion::globalMesh(double max_z) const {
  if (!std::isfinite(max_z)) return impl_->mesh;
  // Ceiling cut: drop triangles with a vertex above max_z, then unused vertices.
  const TriangleMesh& in = impl_->mesh;
  TriangleMesh out;
  std::vector<int64_t> remap(in.vertices.size(), -1);
  for (const auto& t : in.triangles) {
    if (in.vertices[t[0]].z > max_z || in.vertices[t[1]].z > max_z || in.vertices[t[2]].z > max_z)
      continue;
    std::array<uint32_t, 3> nt;
    for (int j = 0; j < 3; ++j) {
      if (remap[t[j]] < 0) {
        remap[t[j]] = static_cast<int64_t>(out.vertices.size());
        out.vertices.push_back(in.vertices[t[j]]);
      }
      nt[j] = static_cast<uint32_t>(remap[t[j]]);
    }
    out.triangles.push_back(nt);
  }
  return out;
}

std::vector<Voxel> MapFusion::occupiedVoxels(double max_z) const {
  std::vector<Voxel> out;
  const auto& t = impl_->tree;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) {
    if (!t.isNodeOccupied(*it) || it.getZ() > max_z) continue;
    out.push_back(
        {Eigen::Vector3f(it.getX(), it.getY(), it.getZ()), static_cast<float>(it.getSize())});
  }
  return out;
}

const octomap::OcTree& MapFusion::octree() const { return impl_->tree; }

void MapFusion::setGrid(const std::string& source, const OccupancyGrid2D& grid) {
  impl_->grids[source] = grid;
}

OccupancyGrid2D MapFusion::globalGrid() const {
  std::vector<OccupancyGrid2D> g;
  for (const auto& kv : impl_->grids) g.push_back(kv.second);
  return mergeGrids(g);
}

size_t MapFusion::gridCount() const { return impl_->grids.size(); }

bool MapFusion::saveOctomap(const std::string& path, std::string* error) const {
  if (!impl_->tree.writeBinaryConst(path)) {
    if (error) *error = "cannot write " + path;
    return false;
  }
  return true;
}

bool MapFusion::saveAll(const std::string& dir, const ExportOptions& o,
                        std::vector<std::string>* files, std::string* error) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    if (error) *error = "cannot create " + dir + ": " + ec.message();
    return false;
  }
  std::vector<std::string> written, problems;
  auto note = [&](bool ok, const std::string& path, const std::string& err) {
    if (ok)
      written.push_back(path);
    else
      problems.push_back(err);
  };
  const std::string base = dir + "/" + o.prefix;
  std::string err;
  if (impl_->voxels.empty()) {
    problems.push_back("no scans fused yet: point, mesh and OctoMap exports skipped");
  } else {
    const auto cloud = globalCloud();
    const auto cut = globalCloud(o.ceiling_cut_height);
    for (const char* ext : {".pcd", ".ply"}) {
      note(writeCloud(base + "_map" + ext, cloud, o.binary, &err), base + "_map" + ext, err);
      note(writeCloud(base + "_map_no_ceiling" + ext, cut, o.binary, &err),
           base + "_map_no_ceiling" + ext, err);
    }
    note(saveOctomap(base + "_map.bt", &err), base + "_map.bt", err);
    if (!impl_->mesh.triangles.empty()) {
      note(writeMesh(base + "_mesh.ply", impl_->mesh, o.binary, &err), base + "_mesh.ply", err);
      note(writeMesh(base + "_mesh_no_ceiling.ply", globalMesh(o.ceiling_cut_height), o.binary,
                     &err),
           base + "_mesh_no_ceiling.ply", err);
    } else {
      problems.push_back("no mesh triangles: mesh exports skipped");
    }
  }
  if (!impl_->grids.empty()) {
    const std::string pgm = dir + "/" + o.grid_name + ".pgm",
                      yaml = dir + "/" + o.grid_name + ".yaml";
    const bool ok = saveMapServer(globalGrid(), pgm, yaml, &err);
    note(ok, pgm, err);
    if (ok) written.push_back(yaml);
  } else {
    problems.push_back("no grids received: grid export skipped");
  }
  if (files) *files = written;
  if (error) {
    std::ostringstream s;
    for (size_t i = 0; i < problems.size(); ++i) s << (i ? "; " : "") << problems[i];
    *error = s.str();
  }
  return !written.empty();
}

}  // namespace fusion
}  // namespace coop_mapping
