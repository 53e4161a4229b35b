#include "coop_mapping/common/map_server.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace coop_mapping {

namespace {

// Every failure is reported as "<file>: <field>: <what>".
struct Ctx {
  std::string file;
  std::string* error;
  bool fail(const std::string& field, const std::string& what) const {
    if (error) *error = file + ": " + field + ": " + what;
    return false;
  }
};

bool readDouble(const Ctx& c, const YAML::Node& root, const std::string& key, double* out,
                bool required) {
  const YAML::Node v = root[key];
  if (!v) return required ? c.fail(key, "missing") : true;
  try {
    const double d = v.as<double>();
    if (!std::isfinite(d)) return c.fail(key, "not a finite number");
    *out = d;
  } catch (const std::exception&) {
    return c.fail(key, "not a number");
  }
  return true;
}

std::string resolve(const std::string& yaml_path, const std::string& image) {
  if (!image.empty() && image[0] == '/') return image;
  const auto slash = yaml_path.find_last_of('/');
  return (slash == std::string::npos ? std::string(".") : yaml_path.substr(0, slash)) + "/" + image;
}

}  // namespace

bool loadMapServer(const std::string& yaml_path, MapServerMap* map, std::string* error) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const std::exception& e) {
    if (error) *error = yaml_path + ": " + e.what();
    return false;
  }
  if (!root.IsMap()) {
    if (error) *error = yaml_path + ": expected a YAML map";
    return false;
  }
  return loadMapServer(yaml_path, root, map, error);
}

bool loadMapServer(const std::string& yaml_path, const YAML::Node& root, MapServerMap* map,
                   std::string* error) {
  const Ctx c{yaml_path, error};
  MapServerMap m;
  if (!root["image"]) return c.fail("image", "missing");
  try {
    m.image_path = resolve(yaml_path, root["image"].as<std::string>());
  } catch (const std::exception&) {
    return c.fail("image", "not a string");
  }
  if (!readDouble(c, root, "resolution", &m.resolution, true)) return false;
  if (!(m.resolution > 0.0) || m.resolution > 10.0)
    return c.fail("resolution", "must be in (0, 10] m/cell");
  if (const YAML::Node o = root["origin"]) {
    if (!o.IsSequence() || o.size() < 2 || o.size() > 3)
      return c.fail("origin", "expected a list of 2..3 numbers");
    std::vector<double> v;
    for (size_t i = 0; i < o.size(); ++i) {
      try {
        v.push_back(o[i].as<double>());
      } catch (const std::exception&) {
        return c.fail("origin", "element " + std::to_string(i) + " is not a number");
      }
      if (!std::isfinite(v.back())) return c.fail("origin", "not a finite number");
    }
    if (v.size() == 3 && std::abs(v[2]) > 1e-9)
      return c.fail("origin", "a rotated map (yaw != 0) is not supported");
    m.origin = Eigen::Vector2d(v[0], v[1]);
  }
  if (!readDouble(c, root, "occupied_thresh", &m.occupied_thresh, false)) return false;
  if (!readDouble(c, root, "free_thresh", &m.free_thresh, false)) return false;
  if (m.occupied_thresh <= 0 || m.occupied_thresh > 1)
    return c.fail("occupied_thresh", "must be in (0, 1]");
  if (m.free_thresh < 0 || m.free_thresh >= m.occupied_thresh)
    return c.fail("free_thresh", "must be in [0, occupied_thresh)");
  if (const YAML::Node n = root["negate"]) {
    try {
      m.negate = n.as<int>() != 0;
    } catch (const std::exception&) {
      try {
        m.negate = n.as<bool>();
      } catch (const std::exception&) {
        return c.fail("negate", "expected 0 or 1");
      }
    }
  }
  if (!std::ifstream(m.image_path).good())
    return c.fail("image", "file not found: " + m.image_path);
  cv::Mat img = cv::imread(m.image_path, cv::IMREAD_UNCHANGED);
  if (img.empty()) return c.fail("image", "cannot decode " + m.image_path);
  if (img.depth() == CV_16U) img.convertTo(img, CV_8U, 1.0 / 257.0);
  if (img.depth() != CV_8U) return c.fail("image", "unsupported pixel depth");
  cv::Mat grey;
  if (img.channels() == 1) {
    grey = img;
  } else {
    // map_server averages the colour channels (alpha ignored).
    std::vector<cv::Mat> ch;
    cv::split(img, ch);
    const int nc = std::min(3, img.channels());
    cv::Mat acc = cv::Mat::zeros(img.size(), CV_32F);
    for (int i = 0; i < nc; ++i) cv::accumulate(ch[i], acc);
    acc.convertTo(grey, CV_8U, 1.0 / nc);
  }
  m.width = grey.cols;
  m.height = grey.rows;
  m.cells.assign(static_cast<size_t>(m.width) * m.height, MapServerMap::kUnknown);
  for (int r = 0; r < grey.rows; ++r) {
    const uint8_t* src = grey.ptr<uint8_t>(r);
    int8_t* dst = &m.cells[static_cast<size_t>(grey.rows - 1 - r) * m.width];  // y up
    for (int x = 0; x < grey.cols; ++x) {
      const double p = m.negate ? src[x] / 255.0 : (255.0 - src[x]) / 255.0;
      dst[x] = p > m.occupied_thresh
                   ? MapServerMap::kOccupied
                   : (p < m.free_thresh ? MapServerMap::kFree : MapServerMap::kUnknown);
    }
  }
  *map = std::move(m);
  return true;
}

}  // namespace coop_mapping
