// model_eval: a run's figures against the true floor plan (doc/eval.md). ROS-free.
//   model_eval --world W.world.yaml [--cloud global_map.pcd] [--grid grid.yaml]
//              [--master-grid a.yaml --master-grid b.yaml] [--map-pose x,y,theta]
//              [--scan-poses scans.json|poses.txt [--urdf slave.urdf]] [--json out.json]
//              [--png truth.png]
// --scan-poses: the cloud is simulated (eval/scan_sim.h) at the given slave poses (world
// frame; coop_sim --model robots writes "scans"): a run's scan places measured without ROS.
// Prints the figures and writes them as JSON; exits 1 with a one-line reason on bad input.
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/eval/model_eval.h"
#include "coop_mapping/eval/scan_sim.h"
#include "coop_mapping/sim/world.h"

using namespace coop_mapping;

namespace {

int fail(const std::string& msg) {
  std::fprintf(stderr, "model_eval: %s\n", msg.c_str());
  return 1;
}

bool parsePose(const std::string& s, sim::Pose2* p) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(tok, &used));
      if (used != tok.size()) return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    return false;
  p->x = v[0];
  p->y = v[1];
  p->theta = v[2];
  return true;
}

bool loadGrid(const std::string& path, fusion::OccupancyGrid2D* g, std::string* err) {
  if (!std::filesystem::exists(path)) {
    *err = "no such grid file: " + path;
    return false;
  }
  if (!fusion::loadMapServer(path, g, err)) return false;
  if (!g->valid()) {
    *err = path + ": empty grid";
    return false;
  }
  return true;
}

// The map frame's pose in the world: --map-pose or master1's start. "" or the reason.
std::string mapPose(const std::string& pose_str, const sim::World& world,
                    const std::string& world_path, sim::Pose2* map_pose) {
  if (!pose_str.empty()) {
    if (!parsePose(pose_str, map_pose))
      return "bad --map-pose '" + pose_str + "': want x,y,theta (finite numbers)";
    return "";
  }
  const auto a = world.startPose("master1");
  if (!a) return "world " + world_path + " has no start pose for master1: give --map-pose";
  *map_pose = *a;
  return "";
}

// Coverage of the reachable area by the grids; *explored gets the reachable cells they have
// free. "" or the reason.
std::string gridFigures(const eval::ModelEvaluator& ev, const std::string& grid_path,
                        const std::vector<std::string>& master_grids, const sim::Pose2& map_pose,
                        nlohmann::json* j, cv::Mat* explored) {
  std::string err;
  std::vector<fusion::OccupancyGrid2D> grids, masters;
  if (!grid_path.empty()) {
    grids.emplace_back();
    if (!loadGrid(grid_path, &grids.back(), &err)) return err;
  }
  for (const auto& m : master_grids) {
    masters.emplace_back();
    if (!loadGrid(m, &masters.back(), &err)) return err;
  }
  const auto c = ev.coverage(grids, masters, map_pose);
  *explored = cv::Mat::zeros(ev.reachable().size(), CV_8U);
  for (const auto& g : grids) *explored |= ev.exploredMask(g, map_pose);
  for (const auto& g : masters) *explored |= ev.exploredMask(g, map_pose);
  (*j)["reachable_coverage"] = c.coverage;
  (*j)["reachable_coverage_free_only"] = c.coverage_free_only;
  (*j)["explored_cells"] = c.explored_cells;
  if (!masters.empty()) {
    nlohmann::json per = nlohmann::json::array();
    for (size_t k = 0; k < masters.size(); ++k)
      per.push_back(c.reachable_cells ? double(c.per_grid[k]) / double(c.reachable_cells) : 0.0);
    (*j)["master_coverage"] = per;
    (*j)["overlap"] = c.overlap;
  }
  std::printf("model_eval: reachable_coverage %.4f (free cells only %.4f)", c.coverage,
              c.coverage_free_only);
  if (!masters.empty()) std::printf(", overlap %.4f (%zu master grids)", c.overlap, masters.size());
  std::printf("\n");
  return "";
}

// The --png picture of the truth side. "" or the reason.
std::string writePicture(const sim::World& world, const eval::ModelEvaluator& ev,
                         const cv::Mat& explored, const std::vector<float>& sample_fraction,
                         const std::vector<sim::Pose2>& scans, const std::string& png_path) {
  const auto& plan = world.plan();
  cv::Mat img(plan.height, plan.width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int r = 0; r < plan.height; ++r)
    for (int c = 0; c < plan.width; ++c) {
      cv::Vec3b& px = img.at<cv::Vec3b>(plan.height - 1 - r, c);
      if (ev.reachable().at<uint8_t>(r, c))
        px = (explored.empty() || explored.at<uint8_t>(r, c)) ? cv::Vec3b(255, 255, 255)
                                                              : cv::Vec3b(0, 165, 255);
      else if (!plan.solid.at<uint8_t>(r, c))
        px = cv::Vec3b(150, 150, 150);
    }
  auto pix = [&](double x, double y) {
    const Eigen::Vector2i cl = world.cellOf(x, y);
    return cv::Point(cl.x(), plan.height - 1 - cl.y());
  };
  const auto& samples = ev.wallSamples2d();
  for (size_t k = 0; k < samples.size(); ++k) {
    const cv::Point p = pix(samples[k].x(), samples[k].y());
    if (p.x < 0 || p.y < 0 || p.x >= img.cols || p.y >= img.rows) continue;
    // red = no model point near the face; with a model, red -> green by the covered heights
    const double f = k < sample_fraction.size() ? sample_fraction[k] : 0.0;
    img.at<cv::Vec3b>(p) =
        cv::Vec3b(0, static_cast<uint8_t>(200 * f), static_cast<uint8_t>(255 * (1.0 - f)));
  }
  const int r = std::max(2, static_cast<int>(0.25 / plan.resolution));
  for (const auto& sp : scans) {
    const cv::Point c = pix(sp.x, sp.y);
    cv::circle(img, c, r, cv::Scalar(255, 0, 255), -1);
    cv::line(img, c, pix(sp.x + 0.8 * std::cos(sp.theta), sp.y + 0.8 * std::sin(sp.theta)),
             cv::Scalar(255, 0, 255), 1);
  }
  for (const auto& sp : eval::worldStarts(world))
    cv::circle(img, pix(sp.x, sp.y), std::max(2, static_cast<int>(0.4 / plan.resolution)),
               cv::Scalar(255, 0, 0), -1);
  if (!cv::imwrite(png_path, img)) return "cannot write " + png_path;
  return "";
}

// Model error and wall completeness of the fused cloud. "" or the reason.
std::string loadCloud(const std::string& cloud_path, const sim::Pose2& map_pose,
                      std::vector<Eigen::Vector3f>* pts) {
  if (!std::filesystem::exists(cloud_path)) return "no such cloud file: " + cloud_path;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (pcl::io::loadPCDFile(cloud_path, cloud) != 0) return "cannot read cloud " + cloud_path;
  pts->reserve(pts->size() + cloud.size());
  const double c = std::cos(map_pose.theta), s = std::sin(map_pose.theta);
  for (const auto& p : cloud.points) {
    pts->emplace_back(static_cast<float>(map_pose.x + c * p.x - s * p.y),
                      static_cast<float>(map_pose.y + s * p.x + c * p.y), p.z);
  }
  return "";
}

// The simulated cloud of --scan-poses (world frame). "" or the reason.
std::string simulateScans(const sim::World& world, const std::string& poses_path,
                          const std::string& urdf_path, std::vector<sim::Pose2>* poses,
                          std::vector<Eigen::Vector3f>* pts) {
  std::string err;
  if (!eval::loadScanPoses(poses_path, poses, &err)) return err;
  const auto model = RobotModel::fromFile(urdf_path, &err);
  if (!model) return "cannot load the slave URDF " + urdf_path + ": " + err;
  const auto mount = model->mount("rosi");
  if (!mount) return urdf_path + " has no 'rosi' link";
  const auto cloud = eval::simulatedScanCloud(world, *poses, *mount);
  pts->insert(pts->end(), cloud.begin(), cloud.end());
  std::printf("model_eval: %zu simulated RoSi scans (%zu points) at the poses of %s\n",
              poses->size(), cloud.size(), poses_path.c_str());
  return "";
}

// Model error and wall completeness of the cloud (world frame). "" or the reason.
std::string cloudFigures(const eval::ModelEvaluator& ev, const std::vector<Eigen::Vector3f>& pts,
                         const std::string& what, nlohmann::json* j,
                         std::vector<float>* sample_fraction) {
  auto m = ev.evaluateCloud(pts);
  if (m.points == 0) return what + " has no finite point";
  *sample_fraction = std::move(m.sample_covered_fraction);
  (*j)["fused_points"] = m.points;
  (*j)["nonfinite_points"] = m.nonfinite_points;
  (*j)["error_points"] = m.error_points;
  (*j)["model_error_mean_m"] = m.error_mean_m;
  (*j)["model_error_p95_m"] = m.error_p95_m;
  (*j)["model_error_max_m"] = m.error_max_m;
  (*j)["wall_samples"] = m.wall_samples;
  (*j)["wall_samples_covered"] = m.wall_samples_covered;
  (*j)["wall_completeness"] = m.wall_completeness;
  (*j)["wall_points"] = m.wall_points;
  (*j)["wall_area_m2"] = m.wall_area_m2;
  (*j)["wall_points_per_m2"] = m.wall_points_per_m2;
  std::printf(
      "model_eval: %zu points (%zu not finite): wall_completeness %.4f (%zu of %zu samples), "
      "model_error_mean_m %.4f, model_error_p95_m %.4f, wall_points_per_m2 %.1f\n",
      m.points, m.nonfinite_points, m.wall_completeness, m.wall_samples_covered, m.wall_samples,
      m.error_mean_m, m.error_p95_m, m.wall_points_per_m2);
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "model_eval: coverage, wall completeness and model error against the true floor plan"};
  std::string world_path, cloud_path, grid_path, pose_str, json_path;
  std::vector<std::string> master_grids;
  eval::EvalParams params;
  app.add_option("--world", world_path, "world YAML, floor-plan YAML or built-in world name")
      ->required();
  app.add_option("--cloud", cloud_path, "fused cloud (PCD, map frame)");
  app.add_option("--grid", grid_path, "merged robot grid (map_server YAML, map frame)");
  app.add_option("--master-grid", master_grids, "one master's grid (repeat for each master)");
  app.add_option("--map-pose", pose_str,
                 "pose x,y,theta of the map frame in the world "
                 "(default: master1's start pose)");
  app.add_option("--json", json_path, "write the figures to this JSON file");
  std::string png_path;
  app.add_option("--png", png_path,
                 "picture of the truth side: solid black, free grey, reachable "
                 "white (orange: not explored by the grids given), sampled wall faces red "
                 "(with a cloud: red -> green by the heights covered), scan poses magenta, "
                 "starts blue");
  app.add_option("--footprint-radius", params.footprint_radius, "robot radius (m)")
      ->capture_default_str();
  app.add_option("--match-radius", params.match_radius, "wall sample covered within (m)")
      ->capture_default_str();
  std::string scans_path, urdf_path;
  app.add_option("--scan-poses", scans_path,
                 "simulate a RoSi scan at each slave pose of this file (world frame: coop_sim's "
                 "JSON \"scans\", or lines \"x y theta\") and evaluate their cloud "
                 "(added to --cloud's)");
  app.add_option("--urdf", urdf_path,
                 "slave URDF with the 'rosi' link (default: the package's odete2_slave.urdf)");
  CLI11_PARSE(app, argc, argv);

  if (cloud_path.empty() && grid_path.empty() && master_grids.empty() && scans_path.empty())
    return fail("nothing to evaluate: give --cloud, --scan-poses, --grid or --master-grid");
  std::string err;
  auto world = sim::World::load(world_path, &err);
  if (!world) return fail("cannot load world: " + err);
  sim::Pose2 map_pose;
  if (err = mapPose(pose_str, *world, world_path, &map_pose); !err.empty()) return fail(err);
  const eval::ModelEvaluator ev(*world, params);
  if (!ev.valid()) return fail(world_path + ": " + ev.error());

  nlohmann::json j;
  j["world"] = world->name();
  j["map_pose"] = {map_pose.x, map_pose.y, map_pose.theta};
  j["reachable_cells"] = ev.reachableCells();
  j["reachable_area_m2"] = ev.reachableAreaM2();
  j["wall_face_length_m"] = ev.wallFaceLengthM();
  j["free_area_m2"] = double(world->freeCellCount()) * world->resolution() * world->resolution();
  std::printf(
      "model_eval: world %s: reachable free area %.1f m^2 of %.1f m^2 free (%zu cells), "
      "wall faces %.1f m\n",
      world->name().c_str(), ev.reachableAreaM2(), j["free_area_m2"].get<double>(),
      ev.reachableCells(), ev.wallFaceLengthM());

  cv::Mat explored;  // reachable cells the grids have free (empty: no grid given)
  if (!grid_path.empty() || !master_grids.empty()) {
    err = gridFigures(ev, grid_path, master_grids, map_pose, &j, &explored);
    if (!err.empty()) return fail(err);
  }
  std::vector<float> sample_fraction;  // per wall sample: covered heights (empty: no cloud)
  std::vector<sim::Pose2> scans;
  if (!cloud_path.empty() || !scans_path.empty()) {
    std::vector<Eigen::Vector3f> pts;
    if (!cloud_path.empty())
      if (err = loadCloud(cloud_path, map_pose, &pts); !err.empty()) return fail(err);
    if (!scans_path.empty()) {
      if (urdf_path.empty()) {
        const std::string worlds = sim::World::builtinDir();
        if (worlds.empty()) return fail("no coop_mapping package found: give --urdf");
        urdf_path =
            (std::filesystem::path(worlds).parent_path() / "urdf" / "odete2_slave.urdf").string();
      }
      err = simulateScans(*world, scans_path, urdf_path, &scans, &pts);
      if (!err.empty()) return fail(err);
      j["scans"] = scans.size();
    }
    const std::string what = cloud_path.empty() ? "the simulated scans" : "cloud " + cloud_path;
    if (err = cloudFigures(ev, pts, what, &j, &sample_fraction); !err.empty()) return fail(err);
  }
  if (!png_path.empty()) {
    err = writePicture(*world, ev, explored, sample_fraction, scans, png_path);
    if (!err.empty()) return fail(err);
  }
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << j.dump(2) << "\n";
    if (!f) return fail("cannot write " + json_path);
  }
  return 0;
}
