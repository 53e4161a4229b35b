// Global occupancy grid from the masters' grids (max-evidence merge) and map_server I/O
// (PGM/PNG via OpenCV, YAML via yaml-cpp).
#include "coop_mapping/fusion/grid.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "coop_mapping/common/map_server.h"

namespace coop_mapping {
namespace fusion {

bool OccupancyGrid2D::valid() const {
  return resolution > 0 && std::isfinite(resolution) && std::isfinite(origin_x) &&
         std::isfinite(origin_y) && width > 0 && height > 0 &&
         data.size() == static_cast<size_t>(width) * height;
}

int8_t OccupancyGrid2D::valueAt(double x, double y) const {
  const double cx = std::floor((x - origin_x) / resolution);
  const double cy = std::floor((y - origin_y) / resolution);
  if (cx < 0 || cy < 0 || cx >= width || cy >= height) return -1;
  return at(static_cast<uint32_t>(cx), static_cast<uint32_t>(cy));
}

int8_t maxEvidence(int8_t a, int8_t b) {
  if (a < 0) return b;
  if (b < 0) return a;
  const int ea = std::abs(a - 50), eb = std::abs(b - 50);
  if (ea != eb) return ea > eb ? a : b;
  return std::max(a, b);
}

OccupancyGrid2D mergeGrids(const std::vector<OccupancyGrid2D>& grids) {
  OccupancyGrid2D out;
  double res = std::numeric_limits<double>::infinity();
  double x0 = res, y0 = res, x1 = -res, y1 = -res;
  std::vector<const OccupancyGrid2D*> in;
  for (const auto& g : grids) {
    if (!g.valid()) continue;
    in.push_back(&g);
    res = std::min(res, g.resolution);
    x0 = std::min(x0, g.origin_x);
    y0 = std::min(y0, g.origin_y);
    x1 = std::max(x1, g.origin_x + g.width * g.resolution);
    y1 = std::max(y1, g.origin_y + g.height * g.resolution);
  }
  if (in.empty()) return out;
  out.resolution = res;
  out.origin_x = x0;
  out.origin_y = y0;
  // A small epsilon keeps exact multiples from gaining a spurious column.
  out.width = static_cast<uint32_t>(std::ceil((x1 - x0) / res - 1e-6));
  out.height = static_cast<uint32_t>(std::ceil((y1 - y0) / res - 1e-6));
  out.data.assign(static_cast<size_t>(out.width) * out.height, -1);
  for (uint32_t r = 0; r < out.height; ++r) {
    const double y = y0 + (r + 0.5) * res;
    for (uint32_t c = 0; c < out.width; ++c) {
      const double x = x0 + (c + 0.5) * res;
      int8_t v = -1;
      for (const auto* g : in) v = maxEvidence(v, g->valueAt(x, y));
      out.data[static_cast<size_t>(r) * out.width + c] = v;
    }
  }
  return out;
}

bool saveMapServer(const OccupancyGrid2D& grid, const std::string& pgm_path,
                   const std::string& yaml_path, std::string* error,
                   const MapServerThresholds& thresholds) {
  if (!grid.valid()) {
    if (error) *error = "grid is empty or malformed";
    return false;
  }
  // map_saver's trinary values; image row 0 is the grid's top row (largest y).
  cv::Mat img(static_cast<int>(grid.height), static_cast<int>(grid.width), CV_8UC1);
  const int occ = static_cast<int>(std::lround(thresholds.occupied * 100));
  const int fre = static_cast<int>(std::lround(thresholds.free * 100));
  for (uint32_t r = 0; r < grid.height; ++r) {
    auto* row = img.ptr<uint8_t>(static_cast<int>(grid.height - 1 - r));
    for (uint32_t c = 0; c < grid.width; ++c) {
      const int v = grid.at(c, r);
      row[c] = v < 0 ? 205 : (v >= occ ? 0 : (v <= fre ? 254 : 205));
    }
  }
  try {
    if (!cv::imwrite(pgm_path, img)) {
      if (error) *error = "cannot write " + pgm_path;
      return false;
    }
  } catch (const cv::Exception& e) {
    if (error) *error = "cannot write " + pgm_path + ": " + e.what();
    return false;
  }
  YAML::Emitter y;
  std::string image = pgm_path;
  const auto slash = image.find_last_of('/');
  if (slash != std::string::npos) image = image.substr(slash + 1);
  y << YAML::BeginMap << YAML::Key << "image" << YAML::Value << image << YAML::Key << "resolution"
    << YAML::Value << grid.resolution << YAML::Key << "origin" << YAML::Value << YAML::Flow
    << YAML::BeginSeq << grid.origin_x << grid.origin_y << 0.0 << YAML::EndSeq << YAML::Key
    << "negate" << YAML::Value << 0 << YAML::Key << "occupied_thresh" << YAML::Value
    << thresholds.occupied << YAML::Key << "free_thresh" << YAML::Value << thresholds.free
    << YAML::EndMap;
  std::ofstream f(yaml_path);
  f << y.c_str() << "\n";
  if (!f) {
    if (error) *error = "cannot write " + yaml_path;
    return false;
  }
  return true;
}

bool loadMapServer(const std::string& yaml_path, OccupancyGrid2D* grid, std::string* error) {
  MapServerMap m;  // common/map_server.h: the one map_server loader
  if (!coop_mapping::loadMapServer(yaml_path, &m, error)) return false;
  grid->resolution = m.resolution;
  grid->origin_x = m.origin.x();
  grid->origin_y = m.origin.y();
  grid->width = static_cast<uint32_t>(m.width);
  grid->height = static_cast<uint32_t>(m.height);
  grid->data.assign(m.cells.begin(), m.cells.end());
  return true;
}

}  // namespace fusion
}  // namespace coop_mapping
