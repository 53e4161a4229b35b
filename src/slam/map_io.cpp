#include "coop_mapping/slam/map_io.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>

namespace coop_mapping {
namespace slam {

bool saveMapYaml(const std::string& path, const std::vector<MapLandmark>& map,
                 const std::string& frame_id, std::string* error) {
  YAML::Emitter out;
  out.SetDoublePrecision(9);
  out << YAML::BeginMap << YAML::Key << "frame_id" << YAML::Value << frame_id;
  out << YAML::Key << "landmarks" << YAML::Value << YAML::BeginSeq;
  for (const auto& l : map) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << l.id;
    out << YAML::Key << "class" << YAML::Value << static_cast<int>(l.landmark_class);
    out << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginSeq << l.position(0)
        << l.position(1) << l.position(2) << YAML::EndSeq;
    out << YAML::Key << "covariance" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out << l.covariance(r, c);
    out << YAML::EndSeq;
    out << YAML::Key << "times_observed" << YAML::Value << l.times_observed;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  std::ofstream f(path);
  if (!f) {
    if (error) *error = "cannot write map file '" + path + "'";
    return false;
  }
  f << out.c_str() << "\n";
  if (!f) {
    if (error) *error = "write error on map file '" + path + "'";
    return false;
  }
  return true;
}

bool loadMapYaml(const std::string& path, std::vector<MapLandmark>* map, std::string* frame_id,
                 std::string* error) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const std::exception& e) {
    if (error) *error = "cannot read map file '" + path + "': " + e.what();
    return false;
  }
  try {
    if (frame_id) *frame_id = root["frame_id"] ? root["frame_id"].as<std::string>() : "map";
    const YAML::Node lms = root["landmarks"];
    if (!lms || !lms.IsSequence()) {
      if (error) *error = "map file '" + path + "': missing sequence 'landmarks'";
      return false;
    }
    std::vector<MapLandmark> out;
    for (size_t i = 0; i < lms.size(); ++i) {
      const YAML::Node n = lms[i];
      const std::string where = "map file '" + path + "', landmark " + std::to_string(i);
      MapLandmark l;
      if (!n["position"] || !n["position"].IsSequence() || n["position"].size() != 3) {
        if (error) *error = where + ": 'position' must be [x, y, z]";
        return false;
      }
      for (int k = 0; k < 3; ++k) l.position(k) = n["position"][k].as<double>();
      if (!l.position.allFinite()) {
        if (error) *error = where + ": non-finite position";
        return false;
      }
      l.id = n["id"] ? n["id"].as<uint32_t>() : static_cast<uint32_t>(i + 1);
      const int cls = n["class"] ? n["class"].as<int>() : 0;
      if (!isLandmarkClass(static_cast<uint8_t>(cls)) || cls < 0 || cls > 255) {
        if (error) *error = where + ": 'class' " + std::to_string(cls) + " is not a landmark class";
        return false;
      }
      l.landmark_class = static_cast<uint8_t>(cls);
      if (n["covariance"]) {
        if (!n["covariance"].IsSequence() || n["covariance"].size() != 9) {
          if (error) *error = where + ": 'covariance' must have 9 values";
          return false;
        }
        for (int k = 0; k < 9; ++k) l.covariance(k / 3, k % 3) = n["covariance"][k].as<double>();
        if (!l.covariance.allFinite()) {
          if (error) *error = where + ": non-finite covariance";
          return false;
        }
      } else {
        l.covariance = Eigen::Matrix3d::Identity() * 1e-4;
      }
      l.times_observed = n["times_observed"] ? n["times_observed"].as<uint32_t>() : 0;
      out.push_back(l);
    }
    *map = std::move(out);
  } catch (const std::exception& e) {
    if (error) *error = "map file '" + path + "': " + e.what();
    return false;
  }
  return true;
}

}  // namespace slam
}  // namespace coop_mapping
