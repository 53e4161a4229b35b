#include "coop_mapping/ros/sim_odete.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/ros/static_tf.h"

namespace coop_mapping {
namespace sim_ros {

namespace {
geometry_msgs::TransformStamped toTf(const sim::Pose2& p, const std::string& parent,
                                     const std::string& child, const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  const auto pose = toPoseMsg(p);
  t.transform.translation.x = pose.position.x;
  t.transform.translation.y = pose.position.y;
  t.transform.rotation = pose.orientation;
  return t;
}

sim::Pose2 compose(const sim::Pose2& a, const sim::Pose2& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return sim::Pose2{a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y,
                    sim::wrapAngle(a.theta + b.theta)};
}

sim::Pose2 planar(const Eigen::Isometry3d& t) {
  const Eigen::Vector3d x = t.linear().col(0);
  return sim::Pose2{t.translation().x(), t.translation().y(), std::atan2(x.y(), x.x())};
}
}  // namespace

OdeteSim::OdeteSim(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  ok_ = readParameters();
  if (!ok_) return;
  tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  cmd_sub_ = nh_.subscribe("cmd_vel", 10, &OdeteSim::onCmdVel, this);
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 20);
  gt_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("ground_truth/pose", 20);
  scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 5);
  collision_pub_ = nh_.advertise<std_msgs::String>("collision", 5, true);
  if (publish_map_to_odom_) {
    // The true map -> odom: odom starts at the robot's start pose (in the map frame).
    // On the process' one /tf_static publisher: as nodelets, a broadcaster per driver would
    // keep only the last robot's map -> odom latched (static_tf.h).
    sendStaticTransforms({toTf(anchor_.toMap(start_pose_), map_frame_, odom_frame_, ros::Time(0))});
  }
  if (publish_initial_pose_) {
    // The known start pose (position tracking: the robot knows where it starts) for a
    // localizer (ekf_slam ~initial_pose_topic), in the amcl/rviz `initialpose` convention.
    initial_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 1, true);
    geometry_msgs::PoseWithCovarianceStamped ip;
    ip.header.frame_id = map_frame_;
    ip.header.stamp = ros::Time::now();
    ip.pose.pose = toPoseMsg(anchor_.toMap(start_pose_));
    initial_pub_.publish(ip);
  }
  double odom_rate, scan_rate;
  pnh_.param("odom_rate", odom_rate, 50.0);
  pnh_.param("scan_rate", scan_rate, 10.0);
  if (!(odom_rate > 0 && odom_rate <= 1000)) odom_rate = 50.0;
  if (!(scan_rate > 0 && scan_rate <= 100)) scan_rate = 10.0;
  odom_rate_ = odom_rate;
  scan_rate_ = scan_rate;
  diag_ = std::make_unique<diagnostic_updater::Updater>(nh_, pnh_, pnh_.getNamespace());
  diag_->setHardwareID(robot_ + " (simulated " + type_ + ")");
  odom_diag_ = std::make_unique<diagnostic_updater::HeaderlessTopicDiagnostic>(
      "odom", *diag_, diagnostic_updater::FrequencyStatusParam(&odom_rate_, &odom_rate_, 0.1, 10));
  scan_diag_ = std::make_unique<diagnostic_updater::HeaderlessTopicDiagnostic>(
      "scan", *diag_, diagnostic_updater::FrequencyStatusParam(&scan_rate_, &scan_rate_, 0.1, 10));
  diag_->add("body", [this](diagnostic_updater::DiagnosticStatusWrapper& st) {
    if (in_collision_)
      st.summary(diagnostic_msgs::DiagnosticStatus::WARN, "in collision");
    else
      st.summary(diagnostic_msgs::DiagnosticStatus::OK, "free");
  });
  diag_timer_ =
      nh_.createTimer(ros::Duration(0.5), [this](const ros::TimerEvent&) { diag_->update(); });
  step_timer_ = nh_.createTimer(ros::Duration(1.0 / odom_rate), &OdeteSim::onStep, this);
  scan_period_ = 1.0 / scan_rate;
  scan_timer_ = nh_.createTimer(ros::Duration(scan_period_), &OdeteSim::onScan, this);
  if (stereo_) {
    left_pub_ = nh_.advertise<sensor_msgs::Image>("stereo/left/image_raw", 2);
    right_pub_ = nh_.advertise<sensor_msgs::Image>("stereo/right/image_raw", 2);
    left_info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("stereo/left/camera_info", 2);
    right_info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("stereo/right/camera_info", 2);
    capture_srv_ = nh_.advertiseService("stereo/capture", &OdeteSim::onCapture, this);
    double stereo_rate;
    pnh_.param("stereo_rate", stereo_rate, 2.0);
    if (stereo_rate > 30.0) {
      ROS_WARN("%s: ~stereo_rate %.1f above the Bumblebee's 30 Hz; using 30",
               pnh_.getNamespace().c_str(), stereo_rate);
      stereo_rate = 30.0;
    }
    if (stereo_rate > 0.0) {
      stereo_timer_ = nh_.createTimer(ros::Duration(1.0 / stereo_rate), &OdeteSim::onStereo, this);
    }
  }
  ROS_INFO("odete_sim %s (%s) in world '%s' at (%.2f, %.2f, %.2f) world / (%.2f, %.2f, %.2f) map",
           robot_.c_str(), type_.c_str(), world_->name().c_str(), start_pose_.x, start_pose_.y,
           start_pose_.theta, anchor_.toMap(start_pose_).x, anchor_.toMap(start_pose_).y,
           anchor_.toMap(start_pose_).theta);
}

OdeteSim::~OdeteSim() = default;

bool OdeteSim::readParameters() {
  const std::string me = pnh_.getNamespace();
  pnh_.param<std::string>("robot", robot_, robotNameFromNamespace(nh_.getNamespace()));
  if (robot_.empty()) robot_ = "master1";
  pnh_.param<std::string>("robot_type", type_, "");  // odete_sim.launch sets it
  if (type_ != "master" && type_ != "slave") {
    ROS_FATAL("%s: ~robot_type must be master or slave, got '%s'", me.c_str(), type_.c_str());
    return false;
  }
  std::string prefix;
  pnh_.param<std::string>("frame_prefix", prefix, robot_);
  pnh_.param<std::string>("map_frame", map_frame_, "map");
  pnh_.param<std::string>("odom_frame", odom_frame_, prefixedFrame(prefix, "odom"));
  pnh_.param<std::string>("base_frame", base_frame_, prefixedFrame(prefix, "base_link"));
  pnh_.param<std::string>("laser_frame", laser_frame_, prefixedFrame(prefix, "laser"));
  pnh_.param("publish_map_to_odom", publish_map_to_odom_, false);
  pnh_.param("publish_initial_pose", publish_initial_pose_, false);
  pnh_.param("publish_tf", publish_tf_, true);
  pnh_.param("cmd_timeout", cmd_timeout_, 0.5);
  double gt_rate;
  pnh_.param("ground_truth_rate", gt_rate, 20.0);
  gt_period_ = gt_rate > 0.0 ? 1.0 / gt_rate : 0.0;

  if (!loadWorld(pnh_, &world_, &anchor_)) return false;

  // URDF: mounts, wheel distance, collision disc.
  std::string urdf_path;
  pnh_.param<std::string>("urdf", urdf_path, defaultUrdfPath(type_));
  std::string err;
  const auto model = RobotModel::fromFile(urdf_path, &err);
  const auto shape = sim::RobotShape::fromUrdfFile(urdf_path, &err);
  if (!model || !shape) {
    ROS_FATAL("%s: %s", me.c_str(), err.c_str());
    return false;
  }
  shape_ = *shape;
  const auto D = model->wheelDistance();
  const auto laser = model->mount("laser");
  if (!D || !laser) {
    ROS_FATAL("%s: %s: needs left/right wheel joints and a 'laser' link", me.c_str(),
              urdf_path.c_str());
    return false;
  }
  laser_mount_ = *laser;
  if (!setupStereo(*model)) return false;

  // Start pose: ~start_pose [x, y, theta] in world (floor-plan) coordinates, else the world's.
  std::vector<double> sp;
  if (pnh_.getParam("start_pose", sp)) {
    if (sp.size() != 3 || !std::isfinite(sp[0]) || !std::isfinite(sp[1]) || !std::isfinite(sp[2])) {
      ROS_FATAL("%s: ~start_pose must be [x, y, theta]", me.c_str());
      return false;
    }
    start_pose_ = sim::Pose2{sp[0], sp[1], sp[2]};
  } else {
    const auto p = world_->startPose(robot_);
    if (!p) {
      ROS_FATAL("%s: world '%s' has no start pose for %s", me.c_str(), world_->name().c_str(),
                robot_.c_str());
      return false;
    }
    start_pose_ = *p;
  }
  if (!world_->isFreeDisc(shape_.collisionCentre(start_pose_).x(),
                          shape_.collisionCentre(start_pose_).y(), 0.5 * shape_.collision_radius)) {
    ROS_FATAL("%s: start pose (%.2f, %.2f) of %s is in a wall", me.c_str(), start_pose_.x,
              start_pose_.y, robot_.c_str());
    return false;
  }
  true_pose_ = start_pose_;

  int seed;
  pnh_.param("seed", seed, 1);
  const uint32_t base_seed =
      static_cast<uint32_t>(seed) * 7919u + static_cast<uint32_t>(sim::World::robotIndex(robot_));

  sim::DiffDriveConfig dc;
  dc.wheel_distance = *D;
  pnh_.param("max_speed", dc.max_speed, 1.2);
  pnh_.param("max_angular_speed", dc.max_angular, 1.5);
  pnh_.param("wheel_sigma", dc.wheel_sigma, 0.02);
  if (!(dc.max_speed > 0 && dc.max_speed <= 1.2)) {
    ROS_WARN("%s: ~max_speed %.2f outside (0, 1.2] (thesis 3.3.1); using 1.2", me.c_str(),
             dc.max_speed);
    dc.max_speed = 1.2;
  }
  if (!(dc.wheel_sigma >= 0)) dc.wheel_sigma = 0.02;
  drive_ = std::make_unique<sim::DiffDrive>(dc, base_seed);

  sim::Lms200Config lc;
  double fov_deg, res_deg;
  pnh_.param("scan_fov_deg", fov_deg, 180.0);
  pnh_.param("scan_resolution_deg", res_deg, 0.5);
  pnh_.param("scan_max_range", lc.max_range, 80.0);
  pnh_.param("scan_sigma", lc.sigma, 0.005);
  pnh_.param("scan_systematic_max", lc.systematic_max, 0.015);
  pnh_.param("scan_range_resolution", lc.range_resolution, 0.01);
  if (res_deg != 1.0 && res_deg != 0.5 && res_deg != 0.25) {
    ROS_WARN("%s: ~scan_resolution_deg %.3f: the LMS200 offers 1, 0.5 or 0.25; using 0.5",
             me.c_str(), res_deg);
    res_deg = 0.5;
  }
  if (!(fov_deg > 0 && fov_deg <= 180)) fov_deg = 180.0;
  lc.fov = fov_deg * M_PI / 180.0;
  lc.angular_resolution = res_deg * M_PI / 180.0;
  laser_ = std::make_unique<sim::Lms200>(lc, base_seed + 101u);

  return others_.init(nh_, pnh_, anchor_, robot_);
}

void OdeteSim::onCmdVel(const geometry_msgs::Twist::ConstPtr& msg) {
  const double v = msg->linear.x, w = msg->angular.z;
  if (!std::isfinite(v) || !std::isfinite(w)) {
    ROS_WARN_THROTTLE(2.0, "%s: ignoring non-finite cmd_vel (%f, %f)", pnh_.getNamespace().c_str(),
                      v, w);
    return;
  }
  cmd_v_ = v;
  cmd_w_ = w;
  last_cmd_ = ros::Time::now();
}

bool OdeteSim::collides(const sim::Pose2& p, std::string* what) const {
  const Eigen::Vector2d c = shape_.collisionCentre(p);
  if (!world_->isFreeDisc(c.x(), c.y(), shape_.collision_radius)) {
    *what = "wall";
    return true;
  }
  for (const auto& d : others_.discs()) {
    if ((d.first - c).norm() < d.second + shape_.collision_radius) {
      *what = "another robot";
      return true;
    }
  }
  return false;
}

void OdeteSim::onStep(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  if (last_step_.isZero() || now < last_step_) {
    last_step_ = now;  // first tick, or the clock jumped back (bag loop)
    publishOdometry(now);
    return;
  }
  const double dt = std::min((now - last_step_).toSec(), 0.2);
  last_step_ = now;
  if (dt <= 0.0) return;
  double v = cmd_v_, w = cmd_w_;
  if (last_cmd_.isZero() || (now - last_cmd_).toSec() > cmd_timeout_) v = w = 0.0;
  drive_->limit(&v, &w);
  // True motion: eq. A.5 with the limited command.
  const sim::Pose2 next = sim::integrateA5(true_pose_, v, w, dt);
  std::string what;
  sim::WheelSpeeds truth = sim::twistToWheels(v, w, drive_->config().wheel_distance);
  if ((v != 0.0 || w != 0.0) && collides(next, &what)) {
    // Stop; a command leading out of the collision is accepted again. "Out" = the deepest
    // overlap (wall or another robot's disc) shrinks: two robots that moved into each other
    // in the same step (each saw the other's last pose) must be able to back apart. With the
    // wall clearance alone they stayed locked for good (a lab run: master2 and slave2 at
    // 13.5 s sim, both stuck until the 900 s timeout).
    std::string was;
    const bool now_free = !collides(true_pose_, &was);
    const auto overlap = [this](const sim::Pose2& p) {
      const Eigen::Vector2d c = shape_.collisionCentre(p);
      double o = shape_.collision_radius - world_->clearance(c.x(), c.y());
      for (const auto& d : others_.discs())
        o = std::max(o, d.second + shape_.collision_radius - (d.first - c).norm());
      return o;
    };
    const Eigen::Vector2d c_now = shape_.collisionCentre(true_pose_),
                          c_next = shape_.collisionCentre(next);
    const bool into_wall = world_->isFreeDisc(c_now.x(), c_now.y(), shape_.collision_radius) &&
                           !world_->isFreeDisc(c_next.x(), c_next.y(), shape_.collision_radius);
    if (now_free || into_wall || overlap(next) >= overlap(true_pose_)) {
      truth = sim::WheelSpeeds{};
      if (!in_collision_) {
        std::ostringstream os;
        os << robot_ << " collision with " << what << " at (" << true_pose_.x << ", "
           << true_pose_.y << ") world; stopped";
        ROS_WARN("%s: %s", pnh_.getNamespace().c_str(), os.str().c_str());
        std_msgs::String m;
        m.data = os.str();
        collision_pub_.publish(m);
      }
      in_collision_ = true;
    } else {
      true_pose_ = next;
    }
  } else {
    true_pose_ = next;
    if (v != 0.0 || w != 0.0) in_collision_ = false;
  }
  // Odometry from the encoders: true wheel speeds + N(0, sigma_v^2) each (eq. A.8). A robot
  // standing still reports no motion (encoders do not tick).
  const sim::WheelSpeeds measured =
      (truth.left == 0.0 && truth.right == 0.0) ? truth : drive_->measure(truth);
  drive_->odometryStep(measured, dt);
  publishOdometry(now);
}

void OdeteSim::publishOdometry(const ros::Time& now) {
  const sim::Pose2& o = drive_->odomPose();
  nav_msgs::Odometry odom;
  odom.header.stamp = now;
  odom.header.frame_id = odom_frame_;
  odom.child_frame_id = base_frame_;
  odom.pose.pose = toPoseMsg(o);
  const Eigen::Matrix3d& P = drive_->odomCovariance();
  const int idx[3] = {0, 1, 5};  // x, y, yaw in the 6x6 row-major covariance
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) odom.pose.covariance[idx[r] * 6 + idx[c]] = P(r, c);
  }
  odom.pose.covariance[2 * 6 + 2] = odom.pose.covariance[3 * 6 + 3] =
      odom.pose.covariance[4 * 6 + 4] = 1e-6;
  odom.twist.twist.linear.x = drive_->odomV();
  odom.twist.twist.angular.z = drive_->odomW();
  odom_pub_.publish(odom);
  odom_diag_->tick();
  if (publish_tf_) tf_->sendTransform(toTf(o, odom_frame_, base_frame_, now));
  // Ground truth at ~ground_truth_rate (the other robots' drivers subscribe to it).
  if (!last_gt_.isZero() && now >= last_gt_ && (now - last_gt_).toSec() < gt_period_ - 1e-9) return;
  last_gt_ = now;
  geometry_msgs::PoseStamped gt;
  gt.header.stamp = now;
  gt.header.frame_id = map_frame_;
  gt.pose = toPoseMsg(anchor_.toMap(true_pose_));
  gt_pub_.publish(gt);
}

void OdeteSim::onScan(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  const sim::Pose2 sensor = compose(true_pose_, planar(laser_mount_));
  const auto prims = others_.primitives();
  sensor_msgs::LaserScan scan;
  scan.header.stamp = now;
  scan.header.frame_id = laser_frame_;
  laser_->scan(*world_, sensor, laser_mount_.translation().z(), &prims, &scan.ranges,
               &scan.intensities);
  const auto& c = laser_->config();
  scan.angle_min = static_cast<float>(-0.5 * c.fov);
  scan.angle_increment = static_cast<float>(c.angular_resolution);
  scan.angle_max = static_cast<float>(-0.5 * c.fov + (c.beams() - 1) * c.angular_resolution);
  scan.range_min = static_cast<float>(c.min_range);
  scan.range_max = static_cast<float>(c.max_range);
  scan.time_increment = 0.0f;
  scan.scan_time = static_cast<float>(scan_period_);
  scan_pub_.publish(scan);
  scan_diag_->tick();
}

}  // namespace sim_ros
}  // namespace coop_mapping

namespace coop_mapping {
namespace sim_ros {

bool OdeteSim::setupStereo(const RobotModel& model) {
  const std::string me = pnh_.getNamespace();
  std::string prefix;
  pnh_.param<std::string>("frame_prefix", prefix, robot_);
  std::string left_link, right_link;
  pnh_.param<std::string>("stereo_left_link", left_link, "stereo_left_optical");
  pnh_.param<std::string>("stereo_right_link", right_link, "stereo_right_optical");
  const auto left = model.mount(left_link);
  const auto baseline = model.baseline(left_link, right_link);
  bool enabled;
  pnh_.param("stereo_enabled", enabled, true);
  if (!enabled) return true;
  if (!left || !baseline) {
    ROS_INFO("%s: the URDF has no %s/%s: no stereo camera", me.c_str(), left_link.c_str(),
             right_link.c_str());
    return true;
  }
  left_mount_ = *left;
  pnh_.param<std::string>("stereo_left_frame", left_frame_, prefixedFrame(prefix, left_link));
  pnh_.param<std::string>("stereo_right_frame", right_frame_, prefixedFrame(prefix, right_link));
  int width, height;
  double f;
  pnh_.param("image_width", width, 640);
  pnh_.param("image_height", height, 480);
  pnh_.param("focal_length", f, 500.0);
  if (width < 16 || height < 16 || width > 4096 || height > 4096 || !(f > 1.0)) {
    ROS_FATAL("%s: bad ~image_width/~image_height/~focal_length (%d, %d, %f)", me.c_str(), width,
              height, f);
    return false;
  }
  const sim::CameraIntrinsics K = sim::CameraIntrinsics::centred(width, height, f);
  stereo_ = std::make_unique<sim::StereoRig>(*world_, K, *baseline);
  std::string illumination;
  pnh_.param<std::string>("illumination", illumination, "day");
  render_opt_.night = illumination == "night";
  pnh_.param("brightness", render_opt_.brightness, 1.0);
  pnh_.param("image_noise", render_opt_.noise_sigma, 2.0);
  const sim::StereoProjection P = sim::stereoProjection(K, *baseline);
  for (sensor_msgs::CameraInfo* info : {&left_info_, &right_info_}) {
    info->width = static_cast<uint32_t>(width);
    info->height = static_cast<uint32_t>(height);
    info->distortion_model = "plumb_bob";
    info->D.assign(5, 0.0);
    info->K = {K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1};
    info->R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  }
  std::copy(P.left.begin(), P.left.end(), left_info_.P.begin());
  std::copy(P.right.begin(), P.right.end(), right_info_.P.begin());
  left_info_.header.frame_id = left_frame_;
  right_info_.header.frame_id = right_frame_;
  return true;
}

void OdeteSim::onStereo(const ros::TimerEvent&) {
  // Lazy: render only for subscribers.
  if (left_pub_.getNumSubscribers() + right_pub_.getNumSubscribers() +
          left_info_pub_.getNumSubscribers() + right_info_pub_.getNumSubscribers() ==
      0) {
    return;
  }
  publishStereo(ros::Time::now());
}

bool OdeteSim::onCapture(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const ros::Time now = ros::Time::now();
  publishStereo(now);
  res.success = true;
  std::ostringstream os;
  os << "frame " << frame_count_ << " at " << now.toSec();
  res.message = os.str();
  return true;
}

void OdeteSim::publishStereo(const ros::Time& stamp) {
  Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();
  world_T_base.translation() = Eigen::Vector3d(true_pose_.x, true_pose_.y, 0.0);
  world_T_base.linear() =
      Eigen::AngleAxisd(true_pose_.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto prims = others_.primitives();
  render_opt_.noise_seed =
      static_cast<uint32_t>(std::hash<std::string>()(robot_)) + 7919u * ++frame_count_;
  stereo_->renderPair(world_T_base * left_mount_, render_opt_, &prims, &left_img_, &right_img_);
  auto toMsg = [&](const cv::Mat& img, const std::string& frame) {
    sensor_msgs::Image m;
    m.header.stamp = stamp;
    m.header.frame_id = frame;
    m.height = static_cast<uint32_t>(img.rows);
    m.width = static_cast<uint32_t>(img.cols);
    m.encoding = "bgr8";
    m.is_bigendian = 0;
    m.step = static_cast<uint32_t>(img.cols * 3);
    m.data.resize(static_cast<size_t>(m.step) * img.rows);
    for (int r = 0; r < img.rows; ++r) {
      std::memcpy(&m.data[static_cast<size_t>(r) * m.step], img.ptr<uint8_t>(r), m.step);
    }
    return m;
  };
  left_info_.header.stamp = right_info_.header.stamp = stamp;
  left_pub_.publish(toMsg(left_img_.image, left_frame_));
  right_pub_.publish(toMsg(right_img_.image, right_frame_));
  left_info_pub_.publish(left_info_);
  right_info_pub_.publish(right_info_);
}

}  // namespace sim_ros
}  // namespace coop_mapping
