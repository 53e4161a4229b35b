#include "coop_mapping/ros/slam_ekf_node.h"

#include <geometry_msgs/TransformStamped.h>
#include <ros/package.h>
#include <tf2/utils.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <filesystem>

#include "coop_mapping/common/robot_names.h"
#include "coop_mapping/ros/slam_conversions.h"
#include "coop_mapping/slam/map_io.h"

namespace coop_mapping {
namespace {

Eigen::Vector3d compose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::cos(a(2)), s = std::sin(a(2));
  return Eigen::Vector3d(a(0) + c * b(0) - s * b(1), a(1) + s * b(0) + c * b(1),
                         slam::wrapAngle(a(2) + b(2)));
}

Eigen::Vector3d inverse(const Eigen::Vector3d& a) {
  const double c = std::cos(a(2)), s = std::sin(a(2));
  return Eigen::Vector3d(-c * a(0) - s * a(1), s * a(0) - c * a(1), -a(2));
}

geometry_msgs::Quaternion yawToQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

EkfSlamNode::EkfSlamNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  ok_ = readParameters();
  if (!ok_) return;
  tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("slam/pose", 20);
  frame_pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("slam/frame_pose", 10);
  map_pub_ = nh_.advertise<FeatureMap>("feature_map", 2, true);
  marker_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("feature_map_markers", 2, true);
  odom_sub_ = nh_.subscribe("odom", 200, &EkfSlamNode::onOdom, this);
  landmarks_sub_ = nh_.subscribe("landmarks", 50, &EkfSlamNode::onLandmarks, this);
  save_srv_ = nh_.advertiseService("save_map", &EkfSlamNode::onSaveMap, this);
  load_srv_ = nh_.advertiseService("load_map", &EkfSlamNode::onLoadMap, this);
  if (map_publish_rate_ > 0)
    map_timer_ =
        nh_.createTimer(ros::Duration(1.0 / map_publish_rate_), &EkfSlamNode::onMapTimer, this);
  ROS_INFO("%s: %s mode for %s, frames %s -> %s -> %s, D = %.3f m", nodeName().c_str(),
           ekf_.mode() == slam::Mode::kSlam ? "SLAM" : "localization", robot_.c_str(),
           map_frame_.c_str(), odom_frame_.c_str(), base_frame_.c_str(),
           ekf_.config().wheel_distance);
}

EkfSlamNode::~EkfSlamNode() = default;

bool EkfSlamNode::readParameters() {
  robot_ = pnh_.param<std::string>("robot", robotNameFromNamespace(nh_.getNamespace()));
  map_frame_ = pnh_.param<std::string>("map_frame", "map");
  odom_frame_ = pnh_.param<std::string>("odom_frame", prefixedFrame(robot_, "odom"));
  base_frame_ = pnh_.param<std::string>("base_frame", prefixedFrame(robot_, "base_link"));
  default_sensor_frame_ =
      pnh_.param<std::string>("sensor_frame", prefixedFrame(robot_, "stereo_left_optical"));
  output_dir_ = pnh_.param<std::string>("output_dir", ".");
  obs_max_delay_ = pnh_.param("obs_max_delay", 0.3);
  map_publish_rate_ = pnh_.param("map_publish_rate", 1.0);
  publish_tf_ = pnh_.param("publish_tf", true);

  // The robot's type picks the default URDF (ekf_slam.launch passes ~urdf itself).
  const std::string type = pnh_.param<std::string>("robot_type", "master");
  if (type != "master" && type != "slave") {
    ROS_FATAL("%s: ~robot_type must be master or slave, got '%s'", nodeName().c_str(),
              type.c_str());
    return false;
  }
  const std::string urdf = pnh_.param<std::string>(
      "urdf", ros::package::getPath("coop_mapping") + "/config/urdf/odete2_" + type + ".urdf");
  std::string err;
  auto model = RobotModel::fromFile(urdf, &err);
  if (!model) {
    ROS_FATAL("%s: ~urdf: %s", nodeName().c_str(), err.c_str());
    return false;
  }
  model_ = std::make_unique<RobotModel>(*model);

  slam::EkfConfig cfg;
  const std::string mode = pnh_.param<std::string>("mode", "slam");
  if (mode == "slam") {
    cfg.mode = slam::Mode::kSlam;
  } else if (mode == "localization") {
    cfg.mode = slam::Mode::kLocalization;
  } else {
    ROS_FATAL("%s: ~mode must be 'slam' or 'localization', got '%s'", nodeName().c_str(),
              mode.c_str());
    return false;
  }
  cfg.wheel_distance = pnh_.param("wheel_distance", model_->wheelDistance().value_or(0.5));
  cfg.sigma_v = pnh_.param("sigma_v", cfg.sigma_v);
  cfg.sigma_range = pnh_.param("sigma_range", cfg.sigma_range);
  cfg.sigma_bearing = pnh_.param("sigma_bearing", cfg.sigma_bearing);
  cfg.sigma_elevation = pnh_.param("sigma_elevation", cfg.sigma_elevation);
  cfg.min_range = pnh_.param("min_range", cfg.min_range);
  cfg.max_range = pnh_.param("max_range", cfg.max_range);
  cfg.gate_chi2 = pnh_.param("gate_chi2", cfg.gate_chi2);
  cfg.new_landmark_chi2 = pnh_.param("new_landmark_chi2", cfg.new_landmark_chi2);
  cfg.ambiguity_margin = pnh_.param("ambiguity_margin", cfg.ambiguity_margin);
  cfg.id_outlier_chi2 = pnh_.param("id_outlier_chi2", cfg.id_outlier_chi2);
  cfg.max_misses = pnh_.param("max_misses", cfg.max_misses);
  cfg.keep_after_observations = pnh_.param("keep_after_observations", cfg.keep_after_observations);
  cfg.visible_range = pnh_.param("visible_range", cfg.visible_range);
  cfg.visible_bearing = pnh_.param("visible_bearing", cfg.visible_bearing);
  cfg.visible_elevation = pnh_.param("visible_elevation", cfg.visible_elevation);
  cfg.min_sigma_bearing = pnh_.param("min_sigma_bearing", cfg.min_sigma_bearing);
  if (!(cfg.wheel_distance > 0) || !(cfg.sigma_v >= 0) || !(cfg.sigma_range > 0) ||
      !(cfg.sigma_bearing > 0) || !(cfg.sigma_elevation > 0) || !(cfg.gate_chi2 > 0) ||
      !(cfg.min_sigma_bearing >= 0)) {
    ROS_FATAL(
        "%s: wheel_distance, sigma_range/bearing/elevation and gate_chi2 must be > 0, "
        "sigma_v and min_sigma_bearing >= 0",
        nodeName().c_str());
    return false;
  }
  ekf_ = slam::EkfSlam(cfg);

  std::vector<double> start = pnh_.param("start_pose", std::vector<double>{0.0, 0.0, 0.0});
  std::vector<double> start_sigma = pnh_.param("start_sigma", std::vector<double>{0.0, 0.0, 0.0});
  if (start.size() != 3 || start_sigma.size() != 3 ||
      !Eigen::Vector3d(start[0], start[1], start[2]).allFinite()) {
    ROS_FATAL("%s: ~start_pose and ~start_sigma must be [x, y, theta]", nodeName().c_str());
    return false;
  }
  const Eigen::Vector3d s(start_sigma[0], start_sigma[1], start_sigma[2]);
  ekf_.reset(Eigen::Vector3d(start[0], start[1], start[2]), s.cwiseProduct(s).asDiagonal());

  const std::string map_file = pnh_.param<std::string>("map_file", "");
  if (!map_file.empty()) {
    std::string msg;
    if (!loadMapFile(map_file, &msg)) {
      ROS_FATAL("%s: ~map_file: %s", nodeName().c_str(), msg.c_str());
      return false;
    }
    ROS_INFO("%s: %s", nodeName().c_str(), msg.c_str());
  }
  const std::string initial_topic = pnh_.param<std::string>("initial_pose_topic", "");
  if (!initial_topic.empty())
    initial_sub_ = nh_.subscribe(initial_topic, 2, &EkfSlamNode::onInitialPose, this);
  const std::string map_topic = pnh_.param<std::string>("map_topic", "");
  if (!map_topic.empty()) {
    if (cfg.mode != slam::Mode::kLocalization) {
      ROS_WARN("%s: ~map_topic is only used in localization mode; ignored", nodeName().c_str());
    } else {
      map_sub_ = nh_.subscribe(map_topic, 2, &EkfSlamNode::onFeatureMap, this);
    }
  }
  return true;
}

bool EkfSlamNode::loadMapFile(const std::string& path, std::string* message) {
  std::vector<slam::MapLandmark> map;
  std::string frame, err;
  if (!slam::loadMapYaml(path, &map, &frame, &err)) {
    *message = err;
    return false;
  }
  if (!frame.empty() && frame != map_frame_) {
    *message = "map file '" + path + "' is in frame '" + frame + "', expected '" + map_frame_ + "'";
    return false;
  }
  if (ekf_.mode() == slam::Mode::kLocalization)
    ekf_.setKnownMap(map);
  else
    ekf_.loadMapIntoState(map);
  map_dirty_ = true;
  *message = "loaded " + std::to_string(map.size()) + " landmarks from '" + path + "'";
  return true;
}

// ---------------------------------------------------------------------------------------
// Odometry: buffered, applied with a lag so landmark frames are fused at their own time.
// ---------------------------------------------------------------------------------------
void EkfSlamNode::onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
  const auto& q = msg->pose.pose.orientation;
  const double qn = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  const Eigen::Vector3d pose(msg->pose.pose.position.x, msg->pose.pose.position.y, tf2::getYaw(q));
  if (!pose.allFinite() || !(qn > 0.5 && qn < 1.5)) {
    ROS_WARN_THROTTLE(1.0, "%s: odometry with non-finite pose or invalid quaternion rejected",
                      nodeName().c_str());
    return;
  }
  const ros::Time t = msg->header.stamp;
  double v = msg->twist.twist.linear.x, w = msg->twist.twist.angular.z;
  if (!std::isfinite(v) || !std::isfinite(w)) v = w = 0.0;  // unknown speeds: stamps' dt
  if (!have_odom_) {
    have_odom_ = true;
    filter_t_ = t;
    filter_odom_ = pose;
    latest_odom_ = OdomSample{t, pose, v, w};
    publishPose(t);
    processPendingFrames();
    return;
  }
  if (t < latest_odom_.t) {
    if ((latest_odom_.t - t).toSec() > 1.0) {
      // Time jumped back (bag restarted, simulation reset): re-anchor the odometry.
      ROS_WARN("%s: odometry time jumped back by %.2f s; re-anchoring odometry", nodeName().c_str(),
               (latest_odom_.t - t).toSec());
      odom_buf_.clear();
      pending_frames_.clear();
      filter_t_ = t;
      filter_odom_ = pose;
      latest_odom_ = OdomSample{t, pose, v, w};
    } else {
      ROS_WARN_THROTTLE(1.0, "%s: out-of-order odometry message dropped", nodeName().c_str());
    }
    return;
  }
  latest_odom_ = OdomSample{t, pose, v, w};
  odom_buf_.push_back(latest_odom_);
  processPendingFrames();
  // Keep obs_max_delay of odometry for late observations; near the clock's start t - delay
  // would be negative, which ros::Time cannot hold (it throws).
  const double keep_until = t.toSec() - std::max(0.0, obs_max_delay_);
  if (keep_until > 0.0) applyOdometryUntil(ros::Time(keep_until));
  publishPose(t);
}

void EkfSlamNode::predictTo(const OdomSample& s) {
  const Eigen::Vector2d inc = slam::odometryIncrement(filter_odom_, s.pose);
  // Q over the time the wheels turned (none while the robot stands; the driver's speeds when
  // its step lagged the stamps): slam::motionDuration.
  ekf_.predict(
      inc(0), inc(1),
      slam::motionDuration(inc(0), inc(1), std::max(0.0, (s.t - filter_t_).toSec()), s.v, s.w));
  filter_odom_ = s.pose;
  filter_t_ = s.t;
}

void EkfSlamNode::applyOdometryUntil(const ros::Time& t) {
  while (!odom_buf_.empty() && odom_buf_.front().t <= t) {
    predictTo(odom_buf_.front());
    odom_buf_.pop_front();
  }
  if (!odom_buf_.empty() && t > filter_t_) {
    const OdomSample& next = odom_buf_.front();
    const double a = (t - filter_t_).toSec() / (next.t - filter_t_).toSec();
    Eigen::Vector3d p = filter_odom_ + a * (next.pose - filter_odom_);
    p(2) = slam::wrapAngle(filter_odom_(2) + a * slam::wrapAngle(next.pose(2) - filter_odom_(2)));
    predictTo(OdomSample{t, p, next.v, next.w});
  }
}

// ---------------------------------------------------------------------------------------
// Landmark frames
// ---------------------------------------------------------------------------------------
void EkfSlamNode::onLandmarks(const LandmarkObservationArray::ConstPtr& msg) {
  if (!have_odom_) {
    ROS_WARN_THROTTLE(2.0, "%s: landmark frame before any odometry dropped", nodeName().c_str());
    return;
  }
  if (msg->header.stamp > latest_odom_.t) {
    pending_frames_.push_back(*msg);
    if (pending_frames_.size() > 50) {
      ROS_WARN_THROTTLE(2.0, "%s: landmark frames far ahead of odometry; dropping the oldest",
                        nodeName().c_str());
      pending_frames_.pop_front();
    }
    return;
  }
  processFrame(*msg);
  publishPose(latest_odom_.t);
}

void EkfSlamNode::processPendingFrames() {
  while (!pending_frames_.empty() && pending_frames_.front().header.stamp <= latest_odom_.t) {
    processFrame(pending_frames_.front());
    pending_frames_.pop_front();
  }
}

bool EkfSlamNode::sensorOffset(const std::string& frame_id, Eigen::Vector3d* offset) {
  const auto it = sensor_offsets_.find(frame_id);
  if (it != sensor_offsets_.end()) {
    *offset = it->second;
    return true;
  }
  std::string link = frame_id;
  while (!link.empty() && link.front() == '/') link.erase(link.begin());
  const std::string prefix = robot_ + "/";
  if (!robot_.empty() && link.rfind(prefix, 0) == 0) link = link.substr(prefix.size());
  const auto mount = model_->mount(link);
  if (!mount) return false;
  *offset = mount->translation();
  sensor_offsets_[frame_id] = *offset;
  return true;
}

void EkfSlamNode::processFrame(const LandmarkObservationArray& msg) {
  const ros::Time t = msg.header.stamp;
  if (t < filter_t_) {
    ROS_WARN_THROTTLE(2.0,
                      "%s: landmark frame %.3f s older than the filter (raise "
                      "~obs_max_delay); fused at the current estimate",
                      nodeName().c_str(), (filter_t_ - t).toSec());
  } else {
    applyOdometryUntil(t);
  }
  const std::string frame =
      msg.header.frame_id.empty() ? default_sensor_frame_ : msg.header.frame_id;
  Eigen::Vector3d offset;
  if (!sensorOffset(frame, &offset)) {
    ROS_WARN_THROTTLE(2.0, "%s: landmark frame in '%s', which is not a link of the URDF; dropped",
                      nodeName().c_str(), frame.c_str());
    return;
  }
  std::vector<slam::Observation> obs;
  obs.reserve(msg.observations.size());
  for (size_t i = 0; i < msg.observations.size(); ++i) {
    slam::Observation o;
    std::string reason;
    if (!slam_ros::toObservation(msg.observations[i], offset, &o, &reason)) {
      ++rejected_;
      ROS_WARN("%s: observation %zu of frame %.3f rejected: %s", nodeName().c_str(), i, t.toSec(),
               reason.c_str());
      continue;
    }
    obs.push_back(o);
  }
  const slam::BatchResult r = ekf_.processObservations(obs);
  for (size_t i = 0; i < r.results.size(); ++i) {
    if (r.results[i].outcome == slam::ObsOutcome::kInvalid) {
      ++rejected_;
      ROS_WARN("%s: observation rejected: %s", nodeName().c_str(), r.results[i].reason.c_str());
    } else if (r.results[i].outcome != slam::ObsOutcome::kMatched &&
               r.results[i].outcome != slam::ObsOutcome::kNewLandmark) {
      ROS_DEBUG("%s: observation not used: %s", nodeName().c_str(), r.results[i].reason.c_str());
    }
  }
  if (r.deleted > 0)
    ROS_INFO("%s: deleted %d landmark(s) that failed to be re-observed", nodeName().c_str(),
             r.deleted);
  ++frames_;
  map_dirty_ = true;
  reportHealth();
  // The corrected pose at the frame (at the filter time when the frame came later than
  // ~obs_max_delay; a slave stands still while it scans): its scanning pose.
  geometry_msgs::PoseWithCovarianceStamped fp;
  fp.header.stamp = t;
  fp.header.frame_id = map_frame_;
  fp.pose = slam_ros::toPoseWithCovariance(ekf_.pose(), ekf_.poseCovariance());
  frame_pose_pub_.publish(fp);
}

void EkfSlamNode::reportHealth() {
  const slam::FilterHealth& h = ekf_.health();
  if (h.innovation_not_pd > reported_health_.innovation_not_pd)
    ROS_WARN("%s: innovation covariance not positive definite (%lu so far): %s", nodeName().c_str(),
             static_cast<unsigned long>(h.innovation_not_pd), h.last_error.c_str());
  if (h.covariance_repairs > reported_health_.covariance_repairs)
    ROS_ERROR("%s: covariance lost positive semi-definiteness and was repaired (%lu so far)",
              nodeName().c_str(), static_cast<unsigned long>(h.covariance_repairs));
  reported_health_ = h;
}

// ---------------------------------------------------------------------------------------
// Outputs
// ---------------------------------------------------------------------------------------
void EkfSlamNode::publishPose(const ros::Time& stamp) {
  // map -> odom from the estimate at filter time; the pose extrapolated with newer odometry.
  const Eigen::Vector3d map_to_odom = compose(ekf_.pose(), inverse(filter_odom_));
  const Eigen::Vector3d pose = compose(map_to_odom, latest_odom_.pose);
  // One transform per stamp: a re-publication after a landmark frame or an initial pose with
  // the same odometry stamp is ignored by tf2 listeners with a TF_REPEATED_DATA warning; the
  // correction goes out with the next odometry message.
  if (publish_tf_ && stamp != last_tf_stamp_) {
    last_tf_stamp_ = stamp;
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = stamp;
    tf.header.frame_id = map_frame_;
    tf.child_frame_id = odom_frame_;
    tf.transform.translation.x = map_to_odom(0);
    tf.transform.translation.y = map_to_odom(1);
    tf.transform.rotation = yawToQuaternion(map_to_odom(2));
    tf_->sendTransform(tf);
  }
  geometry_msgs::PoseWithCovarianceStamped p;
  p.header.stamp = stamp;
  p.header.frame_id = map_frame_;
  p.pose = slam_ros::toPoseWithCovariance(pose, ekf_.poseCovariance());
  pose_pub_.publish(p);
}

void EkfSlamNode::publishMap(const ros::Time& stamp) {
  const auto map = ekf_.landmarks();
  map_pub_.publish(slam_ros::toFeatureMap(map, map_frame_, stamp));
  if (marker_pub_.getNumSubscribers() > 0)
    marker_pub_.publish(slam_ros::toMarkers(map, map_frame_, stamp));
  map_dirty_ = false;
}

void EkfSlamNode::onMapTimer(const ros::TimerEvent&) {
  if (map_dirty_) publishMap(have_odom_ ? latest_odom_.t : ros::Time::now());
}

void EkfSlamNode::onFeatureMap(const FeatureMap::ConstPtr& msg) {
  if (!msg->header.frame_id.empty() && msg->header.frame_id != map_frame_) {
    ROS_WARN("%s: feature map in frame '%s' ignored (expected '%s')", nodeName().c_str(),
             msg->header.frame_id.c_str(), map_frame_.c_str());
    return;
  }
  size_t skipped = 0;
  const auto map = slam_ros::fromFeatureMap(*msg, &skipped);
  if (skipped)
    ROS_WARN("%s: %zu invalid landmarks of the feature map skipped", nodeName().c_str(), skipped);
  const bool first = ekf_.numLandmarks() == 0;
  if (map.empty()) {
    // E.g. a master without perception: the pose is odometry from the initial pose only.
    if (first)
      ROS_WARN_ONCE(
          "%s: feature map without landmarks; localizing by odometry only until one "
          "with landmarks arrives",
          nodeName().c_str());
    else
      ROS_WARN("%s: empty feature map ignored; keeping the %zu known landmarks", nodeName().c_str(),
               ekf_.numLandmarks());
    if (!first) return;
  }
  ekf_.setKnownMap(map);
  publishMap(have_odom_ ? latest_odom_.t : ros::Time::now());
  if (first && !map.empty())
    ROS_INFO("%s: localizing against %zu landmarks", nodeName().c_str(), map.size());
}

void EkfSlamNode::onInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  if (!msg->header.frame_id.empty() && msg->header.frame_id != map_frame_) {
    ROS_WARN("%s: initial pose in frame '%s' ignored (expected '%s')", nodeName().c_str(),
             msg->header.frame_id.c_str(), map_frame_.c_str());
    return;
  }
  Eigen::Vector3d pose;
  Eigen::Matrix3d cov;
  std::string reason;
  if (!slam_ros::fromPoseWithCovariance(msg->pose, &pose, &cov, &reason)) {
    ROS_WARN("%s: initial pose rejected: %s", nodeName().c_str(), reason.c_str());
    return;
  }
  // Like amcl's initialpose: the robot is at `pose` now (at the filter time, the odometry
  // since then is extrapolated as usual).
  ekf_.setPose(pose, &cov);
  ROS_INFO("%s: pose initialised to (%.3f, %.3f, %.3f) in %s", nodeName().c_str(), pose(0), pose(1),
           pose(2), map_frame_.c_str());
  if (have_odom_) publishPose(latest_odom_.t);
}

bool EkfSlamNode::onSaveMap(SaveMap::Request& req, SaveMap::Response& res) {
  std::string path = req.path.empty() ? output_dir_ : req.path;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    path = (std::filesystem::path(path) / (robot_ + "_feature_map.yaml")).string();
  } else if (!endsWith(path, ".yaml") && !endsWith(path, ".yml")) {
    path += "_feature_map.yaml";
  }
  std::string err;
  if (!slam::saveMapYaml(path, ekf_.landmarks(), map_frame_, &err)) {
    res.success = false;
    res.message = err;
    ROS_WARN("%s: save_map: %s", nodeName().c_str(), err.c_str());
    return true;
  }
  res.success = true;
  res.message = "saved " + std::to_string(ekf_.numLandmarks()) + " landmarks";
  res.files.push_back(path);
  return true;
}

bool EkfSlamNode::onLoadMap(SaveMap::Request& req, SaveMap::Response& res) {
  std::string msg;
  res.success = loadMapFile(req.path, &msg);
  res.message = msg;
  if (res.success) {
    res.files.push_back(req.path);
    publishMap(have_odom_ ? latest_odom_.t : ros::Time::now());
  } else {
    ROS_WARN("%s: load_map: %s", nodeName().c_str(), msg.c_str());
  }
  return true;
}

}  // namespace coop_mapping
