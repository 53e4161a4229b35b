#include "coop_mapping/ros/slam_offline.h"

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2/utils.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "coop_mapping/LandmarkObservationArray.h"
#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/ros/slam_conversions.h"
#include "coop_mapping/slam/map_io.h"

namespace coop_mapping {
namespace slam_ros {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

geometry_msgs::Quaternion yawToQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

struct Stamped {
  double t;
  Eigen::Vector3d pose;
  double v = 0.0, w = 0.0;  ///< odometry twist (speeds of the step that ended at t)
};

// Pose at time t by linear interpolation in a time-sorted series (clamped at the ends).
Eigen::Vector3d interpolate(const std::vector<Stamped>& s, double t) {
  if (t <= s.front().t) return s.front().pose;
  if (t >= s.back().t) return s.back().pose;
  const auto it =
      std::lower_bound(s.begin(), s.end(), t, [](const Stamped& a, double v) { return a.t < v; });
  const Stamped& b = *it;
  const Stamped& a = *(it - 1);
  const double u = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
  Eigen::Vector3d p = a.pose + u * (b.pose - a.pose);
  p(2) = slam::wrapAngle(a.pose(2) + u * slam::wrapAngle(b.pose(2) - a.pose(2)));
  return p;
}

std::string findTopic(const rosbag::Bag& bag, const std::string& given, const std::string& suffix) {
  if (!given.empty()) return given;
  rosbag::View view(bag);
  std::vector<std::string> topics;
  for (const auto* c : view.getConnections()) topics.push_back(c->topic);
  std::sort(topics.begin(), topics.end());
  for (const auto& t : topics)
    if (endsWith(t, suffix)) return t;
  return "";
}

}  // namespace

bool loadEkfConfig(const std::string& path, slam::EkfConfig* c, std::string* error) {
  YAML::Node y;
  try {
    y = YAML::LoadFile(path);
  } catch (const std::exception& e) {
    if (error) *error = "cannot read config '" + path + "': " + e.what();
    return false;
  }
  std::string key;
  try {
    auto get = [&](const char* k, double* v) {
      key = k;
      if (y[k]) *v = y[k].as<double>();
    };
    auto geti = [&](const char* k, int* v) {
      key = k;
      if (y[k]) *v = y[k].as<int>();
    };
    key = "mode";
    if (y["mode"]) {
      const std::string m = y["mode"].as<std::string>();
      if (m != "slam" && m != "localization") {
        if (error) *error = "config '" + path + "': mode must be slam or localization";
        return false;
      }
      c->mode = m == "slam" ? slam::Mode::kSlam : slam::Mode::kLocalization;
    }
    get("wheel_distance", &c->wheel_distance);
    get("sigma_v", &c->sigma_v);
    get("sigma_range", &c->sigma_range);
    get("sigma_bearing", &c->sigma_bearing);
    get("sigma_elevation", &c->sigma_elevation);
    get("min_range", &c->min_range);
    get("max_range", &c->max_range);
    get("gate_chi2", &c->gate_chi2);
    get("new_landmark_chi2", &c->new_landmark_chi2);
    get("ambiguity_margin", &c->ambiguity_margin);
    get("id_outlier_chi2", &c->id_outlier_chi2);
    geti("max_misses", &c->max_misses);
    geti("keep_after_observations", &c->keep_after_observations);
    get("visible_range", &c->visible_range);
    get("visible_bearing", &c->visible_bearing);
    get("visible_elevation", &c->visible_elevation);
    get("min_sigma_bearing", &c->min_sigma_bearing);
  } catch (const std::exception& e) {
    if (error) *error = "config '" + path + "', key '" + key + "': " + e.what();
    return false;
  }
  return true;
}

bool runOffline(const OfflineOptions& opt, OfflineResult* res, std::string* error) {
  const std::clock_t c0 = std::clock();
  *res = OfflineResult();
  std::string err;
  auto model = RobotModel::fromFile(opt.urdf, &err);
  if (!model) {
    *error = err;
    return false;
  }
  rosbag::Bag bag;
  try {
    bag.open(opt.bag, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    *error = "cannot open bag '" + opt.bag + "': " + e.what();
    return false;
  }
  const std::string odom_topic = findTopic(bag, opt.odom_topic, "odom");
  const std::string lm_topic = findTopic(bag, opt.landmarks_topic, "landmarks");
  const std::string gt_topic = findTopic(bag, opt.ground_truth_topic, "ground_truth/pose");
  if (odom_topic.empty() || lm_topic.empty()) {
    *error = "bag '" + opt.bag + "' has no odometry (*odom) or landmark (*landmarks) topic";
    return false;
  }
  // Read everything (header stamps define the order; the record order may differ).
  std::vector<Stamped> odom, gt;
  std::vector<LandmarkObservationArray> frames;
  std::vector<std::string> topics = {odom_topic, lm_topic};
  if (!gt_topic.empty()) topics.push_back(gt_topic);
  try {
    rosbag::View view(bag, rosbag::TopicQuery(topics));
    for (const rosbag::MessageInstance& m : view) {
      if (m.getTopic() == odom_topic) {
        const auto o = m.instantiate<nav_msgs::Odometry>();
        if (!o) continue;
        const Eigen::Vector3d p(o->pose.pose.position.x, o->pose.pose.position.y,
                                tf2::getYaw(o->pose.pose.orientation));
        if (!p.allFinite()) {
          ++res->rejected;
          continue;
        }
        odom.push_back(
            Stamped{o->header.stamp.toSec(), p, o->twist.twist.linear.x, o->twist.twist.angular.z});
      } else if (m.getTopic() == lm_topic) {
        const auto f = m.instantiate<LandmarkObservationArray>();
        if (f) frames.push_back(*f);
      } else if (m.getTopic() == gt_topic) {
        const auto g = m.instantiate<geometry_msgs::PoseStamped>();
        if (!g) continue;
        const Eigen::Vector3d p(g->pose.position.x, g->pose.position.y,
                                tf2::getYaw(g->pose.orientation));
        if (p.allFinite()) gt.push_back(Stamped{g->header.stamp.toSec(), p});
      }
    }
  } catch (const std::exception& e) {
    *error = "reading bag '" + opt.bag + "': " + e.what();
    return false;
  }
  bag.close();
  if (odom.empty()) {
    *error = "bag '" + opt.bag + "': no odometry messages on '" + odom_topic + "'";
    return false;
  }
  auto by_t = [](const Stamped& a, const Stamped& b) { return a.t < b.t; };
  std::stable_sort(odom.begin(), odom.end(), by_t);
  std::stable_sort(gt.begin(), gt.end(), by_t);
  std::stable_sort(frames.begin(), frames.end(),
                   [](const auto& a, const auto& b) { return a.header.stamp < b.header.stamp; });
  res->has_ground_truth = !gt.empty();

  slam::EkfSlam ekf(opt.config);
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  if (opt.has_start)
    start = opt.start;
  else if (!gt.empty())
    start = interpolate(gt, odom.front().t);
  ekf.reset(start, opt.start_sigma.cwiseProduct(opt.start_sigma).asDiagonal());
  if (opt.config.mode == slam::Mode::kLocalization) {
    if (opt.truth_map.empty()) {
      *error = "localization mode needs a map (--truth-map / --map)";
      return false;
    }
  }
  std::vector<slam::MapLandmark> truth;
  if (!opt.truth_map.empty()) {
    std::string frame;
    if (!slam::loadMapYaml(opt.truth_map, &truth, &frame, &err)) {
      *error = err;
      return false;
    }
    if (opt.config.mode == slam::Mode::kLocalization) ekf.setKnownMap(truth);
  }

  std::map<std::string, Eigen::Vector3d> offsets;
  auto offsetOf = [&](const std::string& frame, Eigen::Vector3d* o) {
    const auto it = offsets.find(frame);
    if (it != offsets.end()) {
      *o = it->second;
      return true;
    }
    const auto slash = frame.find_last_of('/');
    const std::string link = slash == std::string::npos ? frame : frame.substr(slash + 1);
    const auto m = model->mount(link.empty() ? "stereo_left_optical" : link);
    if (!m) return false;
    *o = offsets[frame] = m->translation();
    return true;
  };

  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  res->trajectory_file = (std::filesystem::path(opt.out_dir) / "trajectory.csv").string();
  std::ofstream csv(res->trajectory_file);
  if (!csv) {
    *error = "cannot write '" + res->trajectory_file + "'";
    return false;
  }
  csv << "t,x,y,theta,var_x,var_y,var_theta,gt_x,gt_y,gt_theta\n";
  csv.precision(9);
  double se_pose = 0;
  size_t n_pose = 0;
  // Reference landmark positions from ground-truth poses: mean of the observations fused
  // into each landmark, re-projected from the true pose.
  std::map<uint32_t, std::pair<Eigen::Vector3d, int>> reference;
  std::ofstream alog;
  if (!opt.association_log.empty()) {
    alog.open(opt.association_log);
    if (!alog) {
      *error = "cannot write '" + opt.association_log + "'";
      return false;
    }
    alog << "t,class,outcome,landmark,d2,range,est_x,est_y,est_z,true_x,true_y,true_z,lm_x,lm_y,"
            "lm_z,pose_x,pose_y,pose_theta,sd_theta\n";
    alog.precision(6);
  }

  Eigen::Vector3d last_odom = odom.front().pose;
  double last_t = odom.front().t;
  size_t fi = 0;
  // Skip frames before the first odometry (no pose yet).
  while (fi < frames.size() && frames[fi].header.stamp.toSec() < last_t) ++fi;
  auto predictTo = [&](double t, const Eigen::Vector3d& p, double v, double w) {
    const Eigen::Vector2d inc = slam::odometryIncrement(last_odom, p);
    const double dt = std::max(0.0, t - last_t);
    ekf.predict(inc(0), inc(1),
                opt.motion_dt ? slam::motionDuration(inc(0), inc(1), dt, v, w) : dt);
    last_odom = p;
    last_t = t;
  };
  for (size_t k = 0; k < odom.size(); ++k) {
    const Stamped& o = odom[k];
    while (fi < frames.size() && frames[fi].header.stamp.toSec() <= o.t) {
      const LandmarkObservationArray& f = frames[fi++];
      const double tf = f.header.stamp.toSec();
      if (tf > last_t) {
        // the odometry sample that ends the interval holds the speeds of that interval
        const auto next = std::lower_bound(odom.begin(), odom.end(), tf,
                                           [](const Stamped& a, double v) { return a.t < v; });
        const Stamped& n = next == odom.end() ? odom.back() : *next;
        if (opt.hold_odometry) {
          // the sample at or before tf: its pose, the filter's time stays at that sample
          const Stamped& h =
              (next != odom.begin() && (next == odom.end() || next->t > tf)) ? *(next - 1) : n;
          if (h.t > last_t) predictTo(h.t, h.pose, h.v, h.w);
        } else {
          predictTo(tf, interpolate(odom, tf), n.v, n.w);
        }
      }
      Eigen::Vector3d so;
      if (!offsetOf(f.header.frame_id, &so)) {
        res->rejected += f.observations.size();
        continue;
      }
      std::vector<slam::Observation> obs;
      for (const auto& m : f.observations) {
        slam::Observation ob;
        std::string reason;
        if (toObservation(m, so, &ob, &reason))
          obs.push_back(ob);
        else
          ++res->rejected;
      }
      res->observations += f.observations.size();
      ++res->frames;
      const Eigen::Vector3d prior = ekf.pose();
      const double prior_sd = std::sqrt(std::max(0.0, ekf.poseCovariance()(2, 2)));
      const slam::BatchResult r = ekf.processObservations(obs);
      if (alog.is_open()) {
        const Eigen::Vector3d g = gt.empty() ? prior : interpolate(gt, tf);
        for (size_t i = 0; i < r.results.size(); ++i) {
          const Eigen::Vector3d pe = slam::inverseObserve(prior, obs[i].z, obs[i].sensor_offset);
          const Eigen::Vector3d pt = slam::inverseObserve(g, obs[i].z, obs[i].sensor_offset);
          const long li = r.results[i].landmark_id ? ekf.indexOfId(r.results[i].landmark_id) : -1;
          const Eigen::Vector3d pl =
              li >= 0 ? ekf.landmark(static_cast<size_t>(li)).position : Eigen::Vector3d::Zero();
          alog << tf << "," << int(obs[i].landmark_class) << ","
               << static_cast<int>(r.results[i].outcome) << "," << r.results[i].landmark_id << ","
               << r.results[i].mahalanobis2 << "," << obs[i].z(0) << "," << pe(0) << "," << pe(1)
               << "," << pe(2) << "," << pt(0) << "," << pt(1) << "," << pt(2) << "," << pl(0)
               << "," << pl(1) << "," << pl(2) << "," << prior(0) << "," << prior(1) << ","
               << prior(2) << "," << prior_sd << "\n";
        }
      }
      res->rejected += r.rejected;
      if (!gt.empty()) {
        const Eigen::Vector3d g = interpolate(gt, tf);
        for (size_t i = 0; i < r.results.size(); ++i) {
          const auto out = r.results[i].outcome;
          if (out != slam::ObsOutcome::kMatched && out != slam::ObsOutcome::kNewLandmark) continue;
          auto& ref = reference[r.results[i].landmark_id];
          if (ref.second == 0) ref.first.setZero();
          ref.first += slam::inverseObserve(g, obs[i].z, obs[i].sensor_offset);
          ++ref.second;
        }
      }
    }
    if (o.t > last_t || k == 0) predictTo(o.t, o.pose, o.v, o.w);
    ++res->odom_messages;
    // The pose at the odometry time (the filter is exactly there).
    const Eigen::Vector3d x = ekf.pose();
    const Eigen::Matrix3d P = ekf.poseCovariance();
    csv << o.t << "," << x(0) << "," << x(1) << "," << x(2) << "," << P(0, 0) << "," << P(1, 1)
        << "," << P(2, 2);
    if (!gt.empty()) {
      const Eigen::Vector3d g = interpolate(gt, o.t);
      csv << "," << g(0) << "," << g(1) << "," << g(2);
      se_pose += (x.head<2>() - g.head<2>()).squaredNorm();
      ++n_pose;
      if (k + 1 == odom.size()) {
        res->final_pose_error = (x.head<2>() - g.head<2>()).norm();
        res->final_yaw_error = std::abs(slam::wrapAngle(x(2) - g(2)));
      }
    } else {
      csv << ",,,";
    }
    csv << "\n";
  }
  if (n_pose) res->pose_rmse = std::sqrt(se_pose / n_pose);

  const auto map = ekf.landmarks();
  res->landmarks = map.size();
  if (!truth.empty() && opt.config.mode == slam::Mode::kSlam) {
    const slam::MapErrors e = slam::compareMaps(map, truth, false);
    res->landmark_rmse = e.landmark_rmse;
    res->landmarks_compared = e.matched;
  } else if (!reference.empty()) {
    double se = 0;
    size_t n = 0;
    for (const auto& l : map) {
      const auto it = reference.find(l.id);
      if (it == reference.end() || it->second.second == 0) continue;
      se += (l.position - it->second.first / it->second.second).squaredNorm();
      ++n;
    }
    if (n) {
      res->landmark_rmse = std::sqrt(se / n);
      res->landmarks_compared = n;
    }
  }
  res->map_file = (std::filesystem::path(opt.out_dir) / "feature_map.yaml").string();
  if (!slam::saveMapYaml(res->map_file, map, opt.map_frame, &err)) {
    *error = err;
    return false;
  }
  res->cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  nlohmann::json j;
  j["bag"] = opt.bag;
  j["odom_messages"] = res->odom_messages;
  j["frames"] = res->frames;
  j["observations"] = res->observations;
  j["rejected"] = res->rejected;
  j["landmarks"] = res->landmarks;
  j["has_ground_truth"] = res->has_ground_truth;
  j["final_pose_error_m"] = res->final_pose_error;
  j["final_yaw_error_rad"] = res->final_yaw_error;
  j["pose_rmse_m"] = res->pose_rmse;
  j["landmark_rmse_m"] = res->landmark_rmse;
  j["landmark_reference"] = truth.empty() ? "ground-truth poses" : opt.truth_map;
  j["landmarks_compared"] = res->landmarks_compared;
  j["cpu_seconds"] = res->cpu_seconds;
  j["innovation_not_pd"] = ekf.health().innovation_not_pd;
  j["covariance_repairs"] = ekf.health().covariance_repairs;
  res->errors_file = (std::filesystem::path(opt.out_dir) / "errors.json").string();
  std::ofstream ej(res->errors_file);
  ej << j.dump(2) << "\n";
  if (!ej) {
    *error = "cannot write '" + res->errors_file + "'";
    return false;
  }
  return true;
}

bool simulateBag(const std::string& path, const slam::LoopSimConfig& config,
                 const std::vector<slam::MapLandmark>& landmarks, const std::string& floor_plan,
                 const std::string& robot, std::string* error) {
  slam::LoopSimulation sim(config, landmarks);
  if (!floor_plan.empty() && !sim.setFloorPlan(floor_plan, error)) return false;
  const auto steps = sim.run();
  const Eigen::Vector3d s0 = sim.startPose();
  const double c = std::cos(s0(2)), s = std::sin(s0(2));
  auto toMap = [&](const Eigen::Vector3d& w) {
    const double dx = w(0) - s0(0), dy = w(1) - s0(1);
    return Eigen::Vector3d(c * dx + s * dy, -s * dx + c * dy, slam::wrapAngle(w(2) - s0(2)));
  };
  const std::string ns = robot.empty() ? "" : robot + "/";
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Write);
    const ros::Time t0(100.0);
    for (const auto& st : steps) {
      const ros::Time t = t0 + ros::Duration(st.t);
      nav_msgs::Odometry od;
      od.header.stamp = t;
      od.header.frame_id = ns + "odom";
      od.child_frame_id = ns + "base_link";
      od.pose.pose.position.x = st.odom_pose.x();
      od.pose.pose.position.y = st.odom_pose.y();
      od.pose.pose.orientation = yawToQuaternion(st.odom_pose.z());
      bag.write("/" + ns + "odom", t, od);
      geometry_msgs::PoseStamped gt;
      gt.header.stamp = t;
      gt.header.frame_id = "map";
      const Eigen::Vector3d g = toMap(st.true_pose);
      gt.pose.position.x = g.x();
      gt.pose.position.y = g.y();
      gt.pose.orientation = yawToQuaternion(g.z());
      bag.write("/" + ns + "ground_truth/pose", t, gt);
      if (!st.has_frame) continue;
      LandmarkObservationArray arr;
      arr.header.stamp = t;
      arr.header.frame_id = ns + "stereo_left_optical";
      for (const auto& o : st.observations) arr.observations.push_back(toObservationMsg(o));
      bag.write("/" + ns + "landmarks", t, arr);
    }
    bag.close();
  } catch (const std::exception& e) {
    if (error) *error = "writing bag '" + path + "': " + e.what();
    return false;
  }
  std::vector<slam::MapLandmark> truth = sim.landmarks();
  for (auto& l : truth) {
    const Eigen::Vector3d p = toMap(Eigen::Vector3d(l.position.x(), l.position.y(), 0));
    l.position.head<2>() = p.head<2>();
  }
  return slam::saveMapYaml(path + ".truth_map.yaml", truth, "map", error);
}

}  // namespace slam_ros
}  // namespace coop_mapping
