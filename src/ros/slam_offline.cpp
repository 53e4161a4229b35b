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
#include <optional>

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

namespace {

// One runOffline() call: the bag's messages, the filter and the outputs, in named steps.
class OfflineRun {
 public:
  OfflineRun(const OfflineOptions& opt, OfflineResult* res)
      : opt_(opt), res_(res), ekf_(opt.config) {}

  bool readBag(std::string* error);
  bool startFilter(std::string* error);
  bool openOutputs(std::string* error);
  void filter();
  void landmarkErrors();
  bool writeResults(std::clock_t c0, std::string* error);

  std::optional<RobotModel> model;

 private:
  bool offsetOf(const std::string& frame, Eigen::Vector3d* o);
  void predictTo(double t, const Eigen::Vector3d& p, double v, double w);
  void catchUpTo(double tf);
  void processFrame(const LandmarkObservationArray& f);
  void logAssociations(double tf, const Eigen::Vector3d& prior, double prior_sd,
                       const std::vector<slam::Observation>& obs, const slam::BatchResult& r);
  void writePose(size_t k);

  const OfflineOptions& opt_;
  OfflineResult* res_;
  slam::EkfSlam ekf_;
  std::vector<Stamped> odom_, gt_;
  std::vector<LandmarkObservationArray> frames_;
  std::vector<slam::MapLandmark> truth_;
  std::map<std::string, Eigen::Vector3d> offsets_;
  std::ofstream csv_, alog_;
  double se_pose_ = 0;
  size_t n_pose_ = 0;
  // Reference landmark positions from ground-truth poses: mean of the observations fused
  // into each landmark, re-projected from the true pose.
  std::map<uint32_t, std::pair<Eigen::Vector3d, int>> reference_;
  Eigen::Vector3d last_odom_;
  double last_t_ = 0;
};

bool OfflineRun::readBag(std::string* error) {
  rosbag::Bag bag;
  try {
    bag.open(opt_.bag, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    *error = "cannot open bag '" + opt_.bag + "': " + e.what();
    return false;
  }
  const std::string odom_topic = findTopic(bag, opt_.odom_topic, "odom");
  const std::string lm_topic = findTopic(bag, opt_.landmarks_topic, "landmarks");
  const std::string gt_topic = findTopic(bag, opt_.ground_truth_topic, "ground_truth/pose");
  if (odom_topic.empty() || lm_topic.empty()) {
    *error = "bag '" + opt_.bag + "' has no odometry (*odom) or landmark (*landmarks) topic";
    return false;
  }
  // Read everything (header stamps define the order; the record order may differ).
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
          ++res_->rejected;
          continue;
        }
        odom_.push_back(
            Stamped{o->header.stamp.toSec(), p, o->twist.twist.linear.x, o->twist.twist.angular.z});
      } else if (m.getTopic() == lm_topic) {
        const auto f = m.instantiate<LandmarkObservationArray>();
        if (f) frames_.push_back(*f);
      } else if (m.getTopic() == gt_topic) {
        const auto g = m.instantiate<geometry_msgs::PoseStamped>();
        if (!g) continue;
        const Eigen::Vector3d p(g->pose.position.x, g->pose.position.y,
                                tf2::getYaw(g->pose.orientation));
        if (p.allFinite()) gt_.push_back(Stamped{g->header.stamp.toSec(), p});
      }
    }
  } catch (const std::exception& e) {
    *error = "reading bag '" + opt_.bag + "': " + e.what();
    return false;
  }
  bag.close();
  if (odom_.empty()) {
    *error = "bag '" + opt_.bag + "': no odometry messages on '" + odom_topic + "'";
    return false;
  }
  auto by_t = [](const Stamped& a, const Stamped& b) { return a.t < b.t; };
  std::stable_sort(odom_.begin(), odom_.end(), by_t);
  std::stable_sort(gt_.begin(), gt_.end(), by_t);
  std::stable_sort(frames_.begin(), frames_.end(),
                   [](const auto& a, const auto& b) { return a.header.stamp < b.header.stamp; });
  res_->has_ground_truth = !gt_.empty();
  return true;
}

// Start pose and, in localization mode, the known map; the truth map for the landmark error.
bool OfflineRun::startFilter(std::string* error) {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  if (opt_.has_start)
    start = opt_.start;
  else if (!gt_.empty())
    start = interpolate(gt_, odom_.front().t);
  ekf_.reset(start, opt_.start_sigma.cwiseProduct(opt_.start_sigma).asDiagonal());
  if (opt_.config.mode == slam::Mode::kLocalization) {
    if (opt_.truth_map.empty()) {
      *error = "localization mode needs a map (--truth-map / --map)";
      return false;
    }
  }
  if (!opt_.truth_map.empty()) {
    std::string frame, err;
    if (!slam::loadMapYaml(opt_.truth_map, &truth_, &frame, &err)) {
      *error = err;
      return false;
    }
    if (opt_.config.mode == slam::Mode::kLocalization) ekf_.setKnownMap(truth_);
  }
  return true;
}

bool OfflineRun::openOutputs(std::string* error) {
  std::error_code ec;
  std::filesystem::create_directories(opt_.out_dir, ec);
  res_->trajectory_file = (std::filesystem::path(opt_.out_dir) / "trajectory.csv").string();
  csv_.open(res_->trajectory_file);
  if (!csv_) {
    *error = "cannot write '" + res_->trajectory_file + "'";
    return false;
  }
  csv_ << "t,x,y,theta,var_x,var_y,var_theta,gt_x,gt_y,gt_theta\n";
  csv_.precision(9);
  if (!opt_.association_log.empty()) {
    alog_.open(opt_.association_log);
    if (!alog_) {
      *error = "cannot write '" + opt_.association_log + "'";
      return false;
    }
    alog_ << "t,class,outcome,landmark,d2,range,est_x,est_y,est_z,true_x,true_y,true_z,lm_x,lm_y,"
             "lm_z,pose_x,pose_y,pose_theta,sd_theta\n";
    alog_.precision(6);
  }
  return true;
}

// Sensor offset of a frame id from the URDF mounts (cached).
bool OfflineRun::offsetOf(const std::string& frame, Eigen::Vector3d* o) {
  const auto it = offsets_.find(frame);
  if (it != offsets_.end()) {
    *o = it->second;
    return true;
  }
  const auto slash = frame.find_last_of('/');
  const std::string link = slash == std::string::npos ? frame : frame.substr(slash + 1);
  const auto m = model->mount(link.empty() ? "stereo_left_optical" : link);
  if (!m) return false;
  *o = offsets_[frame] = m->translation();
  return true;
}

void OfflineRun::predictTo(double t, const Eigen::Vector3d& p, double v, double w) {
  const Eigen::Vector2d inc = slam::odometryIncrement(last_odom_, p);
  const double dt = std::max(0.0, t - last_t_);
  ekf_.predict(inc(0), inc(1),
               opt_.motion_dt ? slam::motionDuration(inc(0), inc(1), dt, v, w) : dt);
  last_odom_ = p;
  last_t_ = t;
}

// Prediction up to a frame's stamp tf (after the last prediction).
void OfflineRun::catchUpTo(double tf) {
  // the odometry sample that ends the interval holds the speeds of that interval
  const auto next = std::lower_bound(odom_.begin(), odom_.end(), tf,
                                     [](const Stamped& a, double v) { return a.t < v; });
  const Stamped& n = next == odom_.end() ? odom_.back() : *next;
  if (opt_.hold_odometry) {
    // the sample at or before tf: its pose, the filter's time stays at that sample
    const Stamped& h =
        (next != odom_.begin() && (next == odom_.end() || next->t > tf)) ? *(next - 1) : n;
    if (h.t > last_t_) predictTo(h.t, h.pose, h.v, h.w);
  } else {
    predictTo(tf, interpolate(odom_, tf), n.v, n.w);
  }
}

void OfflineRun::logAssociations(double tf, const Eigen::Vector3d& prior, double prior_sd,
                                 const std::vector<slam::Observation>& obs,
                                 const slam::BatchResult& r) {
  const Eigen::Vector3d g = gt_.empty() ? prior : interpolate(gt_, tf);
  for (size_t i = 0; i < r.results.size(); ++i) {
    const Eigen::Vector3d pe = slam::inverseObserve(prior, obs[i].z, obs[i].sensor_offset);
    const Eigen::Vector3d pt = slam::inverseObserve(g, obs[i].z, obs[i].sensor_offset);
    const long li = r.results[i].landmark_id ? ekf_.indexOfId(r.results[i].landmark_id) : -1;
    const Eigen::Vector3d pl =
        li >= 0 ? ekf_.landmark(static_cast<size_t>(li)).position : Eigen::Vector3d::Zero();
    alog_ << tf << "," << int(obs[i].landmark_class) << ","
          << static_cast<int>(r.results[i].outcome) << "," << r.results[i].landmark_id << ","
          << r.results[i].mahalanobis2 << "," << obs[i].z(0) << "," << pe(0) << "," << pe(1) << ","
          << pe(2) << "," << pt(0) << "," << pt(1) << "," << pt(2) << "," << pl(0) << "," << pl(1)
          << "," << pl(2) << "," << prior(0) << "," << prior(1) << "," << prior(2) << ","
          << prior_sd << "\n";
  }
}

void OfflineRun::processFrame(const LandmarkObservationArray& f) {
  const double tf = f.header.stamp.toSec();
  if (tf > last_t_) catchUpTo(tf);
  Eigen::Vector3d so;
  if (!offsetOf(f.header.frame_id, &so)) {
    res_->rejected += f.observations.size();
    return;
  }
  std::vector<slam::Observation> obs;
  for (const auto& m : f.observations) {
    slam::Observation ob;
    std::string reason;
    if (toObservation(m, so, &ob, &reason))
      obs.push_back(ob);
    else
      ++res_->rejected;
  }
  res_->observations += f.observations.size();
  ++res_->frames;
  const Eigen::Vector3d prior = ekf_.pose();
  const double prior_sd = std::sqrt(std::max(0.0, ekf_.poseCovariance()(2, 2)));
  const slam::BatchResult r = ekf_.processObservations(obs);
  if (alog_.is_open()) logAssociations(tf, prior, prior_sd, obs, r);
  res_->rejected += r.rejected;
  if (!gt_.empty()) {
    const Eigen::Vector3d g = interpolate(gt_, tf);
    for (size_t i = 0; i < r.results.size(); ++i) {
      const auto out = r.results[i].outcome;
      if (out != slam::ObsOutcome::kMatched && out != slam::ObsOutcome::kNewLandmark) continue;
      auto& ref = reference_[r.results[i].landmark_id];
      if (ref.second == 0) ref.first.setZero();
      ref.first += slam::inverseObserve(g, obs[i].z, obs[i].sensor_offset);
      ++ref.second;
    }
  }
}

// The pose at the odometry time k (the filter is exactly there): a trajectory row.
void OfflineRun::writePose(size_t k) {
  const Stamped& o = odom_[k];
  const Eigen::Vector3d x = ekf_.pose();
  const Eigen::Matrix3d P = ekf_.poseCovariance();
  csv_ << o.t << "," << x(0) << "," << x(1) << "," << x(2) << "," << P(0, 0) << "," << P(1, 1)
       << "," << P(2, 2);
  if (!gt_.empty()) {
    const Eigen::Vector3d g = interpolate(gt_, o.t);
    csv_ << "," << g(0) << "," << g(1) << "," << g(2);
    se_pose_ += (x.head<2>() - g.head<2>()).squaredNorm();
    ++n_pose_;
    if (k + 1 == odom_.size()) {
      res_->final_pose_error = (x.head<2>() - g.head<2>()).norm();
      res_->final_yaw_error = std::abs(slam::wrapAngle(x(2) - g(2)));
    }
  } else {
    csv_ << ",,,";
  }
  csv_ << "\n";
}

void OfflineRun::filter() {
  last_odom_ = odom_.front().pose;
  last_t_ = odom_.front().t;
  size_t fi = 0;
  // Skip frames before the first odometry (no pose yet).
  while (fi < frames_.size() && frames_[fi].header.stamp.toSec() < last_t_) ++fi;
  for (size_t k = 0; k < odom_.size(); ++k) {
    const Stamped& o = odom_[k];
    while (fi < frames_.size() && frames_[fi].header.stamp.toSec() <= o.t)
      processFrame(frames_[fi++]);
    if (o.t > last_t_ || k == 0) predictTo(o.t, o.pose, o.v, o.w);
    ++res_->odom_messages;
    writePose(k);
  }
  if (n_pose_) res_->pose_rmse = std::sqrt(se_pose_ / n_pose_);
}

void OfflineRun::landmarkErrors() {
  const auto map = ekf_.landmarks();
  res_->landmarks = map.size();
  if (!truth_.empty() && opt_.config.mode == slam::Mode::kSlam) {
    const slam::MapErrors e = slam::compareMaps(map, truth_, false);
    res_->landmark_rmse = e.landmark_rmse;
    res_->landmarks_compared = e.matched;
  } else if (!reference_.empty()) {
    double se = 0;
    size_t n = 0;
    for (const auto& l : map) {
      const auto it = reference_.find(l.id);
      if (it == reference_.end() || it->second.second == 0) continue;
      se += (l.position - it->second.first / it->second.second).squaredNorm();
      ++n;
    }
    if (n) {
      res_->landmark_rmse = std::sqrt(se / n);
      res_->landmarks_compared = n;
    }
  }
}

bool OfflineRun::writeResults(std::clock_t c0, std::string* error) {
  std::string err;
  res_->map_file = (std::filesystem::path(opt_.out_dir) / "feature_map.yaml").string();
  if (!slam::saveMapYaml(res_->map_file, ekf_.landmarks(), opt_.map_frame, &err)) {
    *error = err;
    return false;
  }
  res_->cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  nlohmann::json j;
  j["bag"] = opt_.bag;
  j["odom_messages"] = res_->odom_messages;
  j["frames"] = res_->frames;
  j["observations"] = res_->observations;
  j["rejected"] = res_->rejected;
  j["landmarks"] = res_->landmarks;
  j["has_ground_truth"] = res_->has_ground_truth;
  j["final_pose_error_m"] = res_->final_pose_error;
  j["final_yaw_error_rad"] = res_->final_yaw_error;
  j["pose_rmse_m"] = res_->pose_rmse;
  j["landmark_rmse_m"] = res_->landmark_rmse;
  j["landmark_reference"] = truth_.empty() ? "ground-truth poses" : opt_.truth_map;
  j["landmarks_compared"] = res_->landmarks_compared;
  j["cpu_seconds"] = res_->cpu_seconds;
  j["innovation_not_pd"] = ekf_.health().innovation_not_pd;
  j["covariance_repairs"] = ekf_.health().covariance_repairs;
  res_->errors_file = (std::filesystem::path(opt_.out_dir) / "errors.json").string();
  std::ofstream ej(res_->errors_file);
  ej << j.dump(2) << "\n";
  if (!ej) {
    *error = "cannot write '" + res_->errors_file + "'";
    return false;
  }
  return true;
}

}  // namespace

bool runOffline(const OfflineOptions& opt, OfflineResult* res, std::string* error) {
  const std::clock_t c0 = std::clock();
  *res = OfflineResult();
  OfflineRun run(opt, res);
  std::string err;
  run.model = RobotModel::fromFile(opt.urdf, &err);
  if (!run.model) {
    *error = err;
    return false;
  }
  if (!run.readBag(error) || !run.startFilter(error) || !run.openOutputs(error)) return false;
  run.filter();
  run.landmarkErrors();
  return run.writeResults(c0, error);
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
