// Predicted model of a run's scan places: see scan_sim.h.
#include "coop_mapping/eval/scan_sim.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace coop_mapping {
namespace eval {

std::vector<Eigen::Vector3f> simulatedScanCloud(const sim::World& world,
                                                const std::vector<sim::Pose2>& base_poses,
                                                const Eigen::Isometry3d& base_T_rosi,
                                                const sim::RosiConfig& cfg, uint32_t seed) {
  std::vector<Eigen::Vector3f> out;
  sim::RosiScanner scanner(cfg, seed);
  std::vector<sim::RosiLineScan> lines;
  for (const auto& b : base_poses) {
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(b.x, b.y, 0.0);
    base.linear() = Eigen::AngleAxisd(b.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Isometry3d T = base * base_T_rosi;
    scanner.fullScan(world, T, 0.0, nullptr, &lines);
    for (const auto& l : lines)
      for (size_t i = 0; i < l.ranges.size(); ++i) {
        const float r = l.ranges[i];
        if (!std::isfinite(r) || r <= 0.0f || r >= cfg.max_range) continue;
        const int k = static_cast<int>(i);
        const Eigen::Vector3d p = T * (static_cast<double>(r) *
                                       sim::RosiScanner::direction(
                                           scanner.alpha(k), scanner.betaAt(l.rotation_angle, k)));
        out.push_back(p.cast<float>());
      }
  }
  return out;
}

namespace {
bool finitePose(const std::vector<double>& v) {
  return v.size() >= 3 && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
}  // namespace

bool loadScanPoses(const std::string& path, std::vector<sim::Pose2>* poses, std::string* error) {
  poses->clear();
  std::ifstream f(path);
  if (!f) {
    *error =
        "cannot read scan poses " + path + (std::filesystem::exists(path) ? "" : ": no such file");
    return false;
  }
  std::stringstream all;
  all << f.rdbuf();
  const std::string text = all.str();
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const std::exception& e) {
      *error = path + ": not valid JSON: " + e.what();
      return false;
    }
    if (!j.contains("scans") || !j["scans"].is_array()) {
      *error = path + ": no \"scans\" array (coop_sim --model robots writes one)";
      return false;
    }
    for (size_t k = 0; k < j["scans"].size(); ++k) {
      std::vector<double> v;
      try {
        v = j["scans"][k].get<std::vector<double>>();
      } catch (const std::exception&) {
      }
      if (!finitePose(v)) {
        *error = path + ": scans[" + std::to_string(k) + "] is not [x, y, theta, ...] (finite)";
        return false;
      }
      poses->push_back(sim::Pose2{v[0], v[1], v[2]});
    }
    return true;
  }
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream ls(line);
    std::vector<double> v;
    std::string tok;
    bool bad = false;
    while (ls >> tok) {
      try {
        size_t used = 0;
        v.push_back(std::stod(tok, &used));
        bad = bad || used != tok.size();
      } catch (const std::exception&) {
        bad = true;
      }
    }
    if (v.empty() && !bad) continue;
    if (bad || v.size() != 3 || !finitePose(v)) {
      *error = path + ":" + std::to_string(n) + ": want \"x y theta\" (finite numbers)";
      return false;
    }
    poses->push_back(sim::Pose2{v[0], v[1], v[2]});
  }
  return true;
}

}  // namespace eval
}  // namespace coop_mapping
