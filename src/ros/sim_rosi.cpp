#include "coop_mapping/ros/sim_rosi.h"

#include <coop_mapping/RosiLine.h>
#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/UInt32.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "coop_mapping/common/robot_model.h"

namespace coop_mapping {
namespace sim_ros {

RosiSim::RosiSim(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  ok_ = readParameters();
  if (!ok_) return;
  tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  pose_sub_ = nh_.subscribe("ground_truth/pose", 5, &RosiSim::onPose, this);
  lines_pub_ = nh_.advertise<coop_mapping::RosiLine>("rosi/lines", 200);
  image_pub_ = nh_.advertise<sensor_msgs::Image>("rosi/camera/image_raw", 2);
  info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("rosi/camera/camera_info", 2);
  done_pub_ = nh_.advertise<std_msgs::UInt32>("rosi/scan_finished", 5);
  start_srv_ = nh_.advertiseService("rosi/start", &RosiSim::onStart, this);
  line_timer_ =
      nh_.createTimer(ros::Duration(1.0 / cfg_.line_rate), &RosiSim::onLine, this, false, false);
  idle_timer_ = nh_.createTimer(ros::Duration(0.1), &RosiSim::onIdle, this);
  ROS_INFO("rosi_sim %s: %d points x %d lines per scan (%.1f s), cone %.0f deg", robot_.c_str(),
           cfg_.pointsPerLine(), cfg_.linesPerScan(), cfg_.scanDuration(), cfg_.cone * 180 / M_PI);
}

RosiSim::~RosiSim() = default;

bool RosiSim::readParameters() {
  const std::string me = pnh_.getNamespace();
  pnh_.param<std::string>("robot", robot_, robotNameFromNamespace(nh_.getNamespace()));
  if (robot_.empty()) robot_ = "slave1";
  std::string prefix;
  pnh_.param<std::string>("frame_prefix", prefix, robot_);
  pnh_.param<std::string>("rosi_frame", rosi_frame_, prefixedFrame(prefix, "rosi"));
  pnh_.param<std::string>("scanner_frame", scanner_frame_, prefixedFrame(prefix, "rosi_scanner"));
  pnh_.param<std::string>("camera_frame", camera_frame_,
                          prefixedFrame(prefix, "rosi_camera_optical"));
  pnh_.param("publish_scanner_tf", publish_joint_, true);
  if (!loadWorld(pnh_, &world_, &anchor_)) return false;

  std::string urdf;
  pnh_.param<std::string>("urdf", urdf, defaultUrdfPath("slave"));
  std::string err;
  const auto model = RobotModel::fromFile(urdf, &err);
  if (!model) {
    ROS_FATAL("%s: %s", me.c_str(), err.c_str());
    return false;
  }
  const auto rosi = model->mount("rosi");
  const auto cam = model->mount("rosi_camera_optical");
  if (!rosi || !cam) {
    ROS_FATAL("%s: %s has no 'rosi' / 'rosi_camera_optical' link", me.c_str(), urdf.c_str());
    return false;
  }
  rosi_mount_ = *rosi;
  camera_mount_ = *cam;

  double cone_deg, res_deg;
  pnh_.param("cone_deg", cone_deg, 100.0);
  pnh_.param("resolution_deg", res_deg, 0.25);
  if (cone_deg != 100.0 && cone_deg != 180.0) {
    ROS_WARN("%s: ~cone_deg %.1f: RoSi uses 100 (or 180); using 100", me.c_str(), cone_deg);
    cone_deg = 100.0;
  }
  if (res_deg != 0.25 && res_deg != 0.5 && res_deg != 1.0) {
    ROS_WARN("%s: ~resolution_deg %.3f: the LMS200 offers 1, 0.5, 0.25; using 0.25", me.c_str(),
             res_deg);
    res_deg = 0.25;
  }
  cfg_.cone = cone_deg * M_PI / 180.0;
  cfg_.resolution = res_deg * M_PI / 180.0;
  pnh_.param("line_rate", cfg_.line_rate, 20.0);
  pnh_.param("line_duration", cfg_.line_duration, 0.02);
  pnh_.param("rotation_speed", cfg_.rotation_speed, M_PI / 6.0);
  pnh_.param("scan_angle", cfg_.scan_angle, M_PI);
  pnh_.param("max_range", cfg_.max_range, 80.0);
  pnh_.param("range_sigma", cfg_.sigma, 0.01);
  pnh_.param("range_systematic_max", cfg_.systematic_max, 0.015);
  pnh_.param("range_resolution", cfg_.range_resolution, 0.01);
  pnh_.param("start_angle", beta0_, 0.0);
  if (!(cfg_.line_rate > 0 && cfg_.line_rate <= 100) || !(cfg_.line_duration > 0) ||
      cfg_.line_duration > 1.0 / cfg_.line_rate || !(std::abs(cfg_.rotation_speed) > 1e-3) ||
      !(cfg_.scan_angle > 0 && cfg_.scan_angle <= 2 * M_PI)) {
    ROS_FATAL("%s: bad ~line_rate / ~line_duration / ~rotation_speed / ~scan_angle", me.c_str());
    return false;
  }
  beta_ = beta0_;
  int seed;
  pnh_.param("seed", seed, 1);
  scanner_ = std::make_unique<sim::RosiScanner>(
      cfg_, static_cast<uint32_t>(seed) * 7919u + 503u +
                static_cast<uint32_t>(sim::World::robotIndex(robot_)));

  // RoSi camera (Sony DFW-SX900, Table B.2: 1280 x 960).
  int w, h;
  double f;
  pnh_.param("camera_width", w, 1280);
  pnh_.param("camera_height", h, 960);
  pnh_.param("camera_focal_length", f, 1100.0);
  if (w < 16 || h < 16 || w > 4096 || h > 4096 || !(f > 1.0)) {
    ROS_FATAL("%s: bad ~camera_width/~camera_height/~camera_focal_length", me.c_str());
    return false;
  }
  cam_K_ = sim::CameraIntrinsics::centred(w, h, f);
  renderer_ = std::make_unique<sim::Renderer>(*world_);
  cam_info_.width = static_cast<uint32_t>(w);
  cam_info_.height = static_cast<uint32_t>(h);
  cam_info_.distortion_model = "plumb_bob";
  cam_info_.D.assign(5, 0.0);
  cam_info_.K = {cam_K_.fx, 0, cam_K_.cx, 0, cam_K_.fy, cam_K_.cy, 0, 0, 1};
  cam_info_.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  cam_info_.P = {cam_K_.fx, 0, cam_K_.cx, 0, 0, cam_K_.fy, cam_K_.cy, 0, 0, 0, 1, 0};
  cam_info_.header.frame_id = camera_frame_;
  return others_.init(nh_, pnh_, anchor_, robot_);
}

void RosiSim::onPose(const geometry_msgs::PoseStamped::ConstPtr& msg) {
  sim::Pose2 p;
  if (!fromPoseMsg(msg->pose, &p)) {
    ROS_WARN_THROTTLE(5.0, "%s: ignoring non-finite ground_truth/pose",
                      pnh_.getNamespace().c_str());
    return;
  }
  pose_ = anchor_.toWorld(p);
  have_pose_ = true;
}

Eigen::Isometry3d RosiSim::worldTRosi() const {
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(pose_.x, pose_.y, 0.0);
  base.linear() = Eigen::AngleAxisd(pose_.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return base * rosi_mount_;
}

bool RosiSim::onStart(coop_mapping::StartScan::Request& req,
                      coop_mapping::StartScan::Response& res) {
  res.scan_id = scan_id_;
  if (scanning_) {
    res.accepted = false;
    std::ostringstream os;
    os << "busy: scan " << scan_id_ << " in progress (line " << line_ << " of " << lines_total_
       << ")";
    res.message = os.str();
    return true;
  }
  if (!have_pose_) {
    res.accepted = false;
    res.message = "no ground_truth/pose received yet (is odete_sim running?)";
    return true;
  }
  double duration = cfg_.scanDuration();
  if (req.duration != 0.0) {
    if (!std::isfinite(req.duration) || req.duration < 0.5 || req.duration > 600.0) {
      res.accepted = false;
      res.message = "duration must be 0 (default) or in [0.5, 600] s";
      return true;
    }
    duration = req.duration;
  }
  lines_total_ = std::max(1, static_cast<int>(std::lround(duration * cfg_.line_rate)));
  speed_ =
      cfg_.scan_angle / (lines_total_ / cfg_.line_rate) * (cfg_.rotation_speed < 0 ? -1.0 : 1.0);
  sim::RosiConfig c = cfg_;
  c.rotation_speed = speed_;
  scanner_ = std::make_unique<sim::RosiScanner>(
      c, static_cast<uint32_t>(scan_id_ + 1) * 2654435761u +
             static_cast<uint32_t>(sim::World::robotIndex(robot_)));
  ++scan_id_;
  task_id_ = req.task_id;
  line_ = 0;
  beta_ = beta0_;
  scanning_ = true;
  scan_start_ = ros::Time::now();
  publishCamera(scan_start_);
  line_timer_.setPeriod(ros::Duration(1.0 / cfg_.line_rate));
  line_timer_.start();
  res.accepted = true;
  res.scan_id = scan_id_;
  std::ostringstream os;
  os << "scan " << scan_id_ << " started: " << lines_total_ << " lines in "
     << lines_total_ / cfg_.line_rate << " s";
  res.message = os.str();
  ROS_INFO("%s: %s (task %u)", pnh_.getNamespace().c_str(), res.message.c_str(), task_id_);
  return true;
}

void RosiSim::onLine(const ros::TimerEvent&) {
  if (!scanning_) {
    line_timer_.stop();
    return;
  }
  // Line k starts at scan_start + k / line_rate with beta = beta0 + RG k / line_rate.
  const ros::Time stamp = scan_start_ + ros::Duration(line_ / cfg_.line_rate);
  beta_ = beta0_ + speed_ * line_ / cfg_.line_rate;
  const auto prims = others_.primitives();
  sim::RosiLineScan scan;
  scanner_->scanLine(*world_, worldTRosi(), beta_, &prims, &scan);
  coop_mapping::RosiLine msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = rosi_frame_;
  msg.scan_id = scan_id_;
  msg.line_index = static_cast<uint32_t>(line_);
  msg.rotation_angle = beta_;
  msg.rotation_speed = speed_;
  msg.line_duration = cfg_.line_duration;
  msg.angle_min = static_cast<float>(-0.5 * cfg_.cone);
  msg.angle_increment = static_cast<float>(cfg_.resolution);
  msg.range_max = static_cast<float>(cfg_.max_range);
  msg.ranges = std::move(scan.ranges);
  msg.intensities = std::move(scan.intensities);
  lines_pub_.publish(msg);
  publishJoint(stamp, beta_);
  ++line_;
  if (line_ >= lines_total_) {
    scanning_ = false;
    line_timer_.stop();
    std_msgs::UInt32 done;
    done.data = scan_id_;
    done_pub_.publish(done);
    ROS_INFO("%s: scan %u finished (%d lines)", pnh_.getNamespace().c_str(), scan_id_,
             lines_total_);
  }
}

void RosiSim::onIdle(const ros::TimerEvent&) {
  if (!scanning_) publishJoint(ros::Time::now(), beta_);
}

void RosiSim::publishJoint(const ros::Time& stamp, double beta) {
  if (!publish_joint_) return;
  // A timer catching up under load, or the first line of a scan started in the idle tick,
  // would repeat a stamp: tf2 warns TF_REPEATED_DATA and ignores it, so send each stamp once.
  if (!last_joint_stamp_.isZero() && stamp <= last_joint_stamp_) return;
  last_joint_stamp_ = stamp;
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = rosi_frame_;
  t.child_frame_id = scanner_frame_;
  t.transform.rotation.x = std::sin(0.5 * beta);
  t.transform.rotation.w = std::cos(0.5 * beta);
  tf_->sendTransform(t);
}

void RosiSim::publishCamera(const ros::Time& stamp) {
  if (image_pub_.getNumSubscribers() == 0 && info_pub_.getNumSubscribers() == 0) return;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(pose_.x, pose_.y, 0.0);
  base.linear() = Eigen::AngleAxisd(pose_.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  sim::RenderOptions o;
  o.noise_seed = scan_id_ * 7919u + 17u;
  const auto prims = others_.primitives();
  renderer_->render(base * camera_mount_, cam_K_, o, &prims, &cam_img_);
  sensor_msgs::Image m;
  m.header.stamp = stamp;
  m.header.frame_id = camera_frame_;
  m.height = static_cast<uint32_t>(cam_img_.image.rows);
  m.width = static_cast<uint32_t>(cam_img_.image.cols);
  m.encoding = "bgr8";
  m.step = m.width * 3;
  m.data.resize(static_cast<size_t>(m.step) * m.height);
  for (int r = 0; r < cam_img_.image.rows; ++r) {
    std::memcpy(&m.data[static_cast<size_t>(r) * m.step], cam_img_.image.ptr<uint8_t>(r), m.step);
  }
  image_pub_.publish(m);
  cam_info_.header.stamp = stamp;
  info_pub_.publish(cam_info_);
}

}  // namespace sim_ros
}  // namespace coop_mapping
