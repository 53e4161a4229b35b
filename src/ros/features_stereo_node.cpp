#include "coop_mapping/ros/features_stereo_node.h"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <opencv2/imgproc.hpp>

#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/common/robot_names.h"
#include "coop_mapping/ros/features_conversions.h"

namespace coop_mapping {

namespace {

bool readHsv(const ros::NodeHandle& pnh, const std::string& key, features::HsvReference* c) {
  pnh.param(key + "/h", c->h, c->h);
  pnh.param(key + "/s", c->s, c->s);
  pnh.param(key + "/v", c->v, c->v);
  pnh.param(key + "/tol_h", c->tol_h, c->tol_h);
  pnh.param(key + "/tol_s", c->tol_s, c->tol_s);
  pnh.param(key + "/tol_v", c->tol_v, c->tol_v);
  return c->h >= 0 && c->h < 180 && c->tol_h >= 0 && c->tol_s >= 0 && c->tol_v >= 0;
}

}  // namespace

bool readFeatureParams(const ros::NodeHandle& pnh, features::FeatureConfig* c,
                       features::RobotDetectorConfig* r, std::string* error) {
  const std::string segmentation =
      pnh.param<std::string>("segmentation", features::segmentationName(c->segmentation));
  if (const auto s = features::parseSegmentation(segmentation)) {
    c->segmentation = *s;
  } else {
    *error = "~segmentation must be region_growing or mean_shift, got '" + segmentation + "'";
    return false;
  }
  pnh.param("meanshift_spatial_radius", c->meanshift_spatial_radius, c->meanshift_spatial_radius);
  pnh.param("meanshift_colour_radius", c->meanshift_colour_radius, c->meanshift_colour_radius);
  pnh.param("canny_low", c->canny_low, c->canny_low);
  pnh.param("canny_high", c->canny_high, c->canny_high);
  pnh.param("grow_epsilon", c->grow_epsilon, c->grow_epsilon);
  pnh.param("min_region_pixels", c->min_region_pixels, c->min_region_pixels);
  pnh.param("merge_gap", c->merge_gap, c->merge_gap);
  pnh.param("reflection_gradient", c->reflection_gradient, c->reflection_gradient);
  pnh.param("reflection_margin", c->reflection_margin, c->reflection_margin);
  pnh.param("frame_search", c->frame_search, c->frame_search);
  const std::string frame_lines =
      pnh.param<std::string>("frame_lines", features::frameLinesName(c->frame_lines));
  if (const auto f = features::parseFrameLines(frame_lines)) {
    c->frame_lines = *f;
  } else {
    *error = "~frame_lines must be coverage or hough, got '" + frame_lines + "'";
    return false;
  }
  pnh.param("frame_min_coverage", c->frame_min_coverage, c->frame_min_coverage);
  pnh.param("frame_outer_min_step", c->frame_outer_min_step, c->frame_outer_min_step);
  pnh.param("cylinder_min_score", c->cylinder_min_score, c->cylinder_min_score);
  pnh.param("epipolar_tolerance", c->epipolar_tolerance, c->epipolar_tolerance);
  pnh.param("min_pixel_ratio", c->min_pixel_ratio, c->min_pixel_ratio);
  pnh.param("min_visible_fraction", c->min_visible_fraction, c->min_visible_fraction);
  pnh.param("min_range", c->min_range, c->min_range);
  pnh.param("max_range", c->max_range, c->max_range);
  pnh.param("visibility_reference_range", c->visibility_reference_range,
            c->visibility_reference_range);
  pnh.param("detect_corners", c->detect_corners, c->detect_corners);
  pnh.param("corner_roi", c->corner_roi, c->corner_roi);
  pnh.param("disparity_sigma", c->disparity_sigma, c->disparity_sigma);
  pnh.param("pixel_sigma", c->pixel_sigma, c->pixel_sigma);
  pnh.param("sojka_radius", c->sojka_radius, c->sojka_radius);
  pnh.param("sojka_min_gradient", c->sojka_min_gradient, c->sojka_min_gradient);
  pnh.param("sojka_min_apparency", c->sojka_min_apparency, c->sojka_min_apparency);
  pnh.param("sojka_min_angle_dev", c->sojka_min_angle_dev, c->sojka_min_angle_dev);
  if (!(c->min_range > 0 && c->max_range > c->min_range) || c->min_region_pixels < 1 ||
      c->grow_epsilon <= 0 || !(c->disparity_sigma > 0) || c->corner_roi < 4) {
    *error =
        "bad range/region/noise parameters (need 0 < min_range < max_range, "
        "min_region_pixels >= 1, grow_epsilon > 0, disparity_sigma > 0, corner_roi >= 4)";
    return false;
  }
  for (features::ClassPrior& p : c->classes) {
    const std::string k = "classes/" + p.name;
    if (!readHsv(pnh, k, &p.colour)) {
      *error = "~" + k + ": hue must be in [0, 180) and tolerances >= 0";
      return false;
    }
    pnh.param(k + "/width", p.width, p.width);
    pnh.param(k + "/height", p.height, p.height);
    pnh.param(k + "/size_tolerance", p.size_tolerance, p.size_tolerance);
    pnh.param(k + "/min_fill_ratio", p.min_fill_ratio, p.min_fill_ratio);
    pnh.param(k + "/needs_frame", p.needs_frame, p.needs_frame);
    pnh.param(k + "/needs_knob", p.needs_knob, p.needs_knob);
    pnh.param(k + "/needs_cylinder", p.needs_cylinder, p.needs_cylinder);
    pnh.param(k + "/recess_depth", p.recess_depth, p.recess_depth);
    if (!(p.width > 0 && p.height > 0 && p.size_tolerance > 0)) {
      *error = "~" + k + ": width, height and size_tolerance must be > 0";
      return false;
    }
    if (!(p.recess_depth >= 0 && p.recess_depth < 0.5 * p.width)) {
      *error = "~" + k + ": recess_depth must be in [0, width / 2)";
      return false;
    }
  }
  if (!readHsv(pnh, "robot_detector/axle_colour", &r->axle_colour) ||
      !readHsv(pnh, "robot_detector/head_colour", &r->head_colour)) {
    *error = "~robot_detector: bad cube colour";
    return false;
  }
  pnh.param("robot_detector/min_range", r->min_range, r->min_range);
  pnh.param("robot_detector/max_range", r->max_range, r->max_range);
  pnh.param("robot_detector/min_pixels", r->min_pixels, r->min_pixels);
  return true;
}

StereoFeaturesNode::StereoFeaturesNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), cfg_(features::FeatureConfig::defaults()) {
  const std::string me = pnh_.getNamespace();
  std::string error;
  if (!readFeatureParams(pnh_, &cfg_, &robot_cfg_, &error)) {
    ROS_FATAL("%s: %s", me.c_str(), error.c_str());
    return;
  }
  // The node handle's namespace (as a nodelet, ros::this_node is the manager's).
  const std::string robot = robotNameFromNamespace(nh_.getNamespace());
  pnh_.param("base_frame", base_frame_, prefixedFrame(robot, "base_link"));
  pnh_.param("urdf_file", urdf_file_, std::string());
  pnh_.param("detect_robots", detect_robots_, true);
  pnh_.param("robot_label", robot_label_, std::string("slave"));
  std::string slave_urdf;
  pnh_.param("slave_urdf_file", slave_urdf, std::string());
  if (!slave_urdf.empty()) {
    // Cube positions from the slave's URDF (5.3.1 target), not from constants.
    auto model = RobotModel::fromFile(slave_urdf, &error);
    if (!model) {
      ROS_FATAL("%s: ~slave_urdf_file: %s", me.c_str(), error.c_str());
      return;
    }
    auto l = model->mount("cube_left"), r = model->mount("cube_right"),
         h = model->mount("cube_head");
    if (!l || !r || !h) {
      ROS_FATAL("%s: %s has no cube_left/cube_right/cube_head links", me.c_str(),
                slave_urdf.c_str());
      return;
    }
    robot_cfg_.cube_left = l->translation();
    robot_cfg_.cube_right = r->translation();
    robot_cfg_.cube_head = h->translation();
  }
  int queue = 5;
  double slop = 0.01;
  pnh_.param("queue_size", queue, queue);
  pnh_.param("sync_slop", slop, slop);
  extractor_ = std::make_unique<features::StereoFeatureExtractor>(cfg_);
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
  landmarks_pub_ = nh_.advertise<LandmarkObservationArray>("landmarks", 10);
  robots_pub_ = nh_.advertise<RobotPoseDetection>("robot_detections", 10);
  debug_pub_ = pnh_.advertise<sensor_msgs::Image>("debug_image", 2);
  left_info_sub_ = nh_.subscribe<sensor_msgs::CameraInfo>(
      "stereo/left/camera_info", 2,
      [this](const sensor_msgs::CameraInfoConstPtr& m) { onInfo(m, true); });
  right_info_sub_ = nh_.subscribe<sensor_msgs::CameraInfo>(
      "stereo/right/camera_info", 2,
      [this](const sensor_msgs::CameraInfoConstPtr& m) { onInfo(m, false); });
  left_sub_.subscribe(nh_, "stereo/left/image_raw", queue);
  right_sub_.subscribe(nh_, "stereo/right/image_raw", queue);
  sync_ =
      std::make_unique<message_filters::Synchronizer<Policy>>(Policy(queue), left_sub_, right_sub_);
  sync_->getPolicy()->setMaxIntervalDuration(ros::Duration(slop));
  sync_->registerCallback(&StereoFeaturesNode::onPair, this);
  ok_ = true;
  ROS_INFO("%s: %s segmentation, base frame %s, robot detector %s", me.c_str(),
           features::segmentationName(cfg_.segmentation), base_frame_.c_str(),
           detect_robots_ ? "on" : "off");
}

StereoFeaturesNode::~StereoFeaturesNode() = default;

void StereoFeaturesNode::onInfo(const sensor_msgs::CameraInfoConstPtr& msg, bool left) {
  (left ? left_info_ : right_info_) = msg;
}

bool StereoFeaturesNode::cameraMount(const std::string& camera_frame, const ros::Time& stamp,
                                     Eigen::Isometry3d* out) {
  if (mount_ && mount_frame_ == camera_frame) {
    *out = *mount_;
    return true;
  }
  std::string tf_error;
  try {
    const geometry_msgs::TransformStamped t =
        tf_buffer_->lookupTransform(base_frame_, camera_frame, ros::Time(0), ros::Duration(0.05));
    const auto& q = t.transform.rotation;
    const auto& v = t.transform.translation;
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
    m.translation() = Eigen::Vector3d(v.x, v.y, v.z);
    mount_ = m;
    mount_frame_ = camera_frame;
    *out = *mount_;
    return true;
  } catch (const tf2::TransformException& e) {
    tf_error = e.what();
  }
  if (!urdf_file_.empty()) {
    // Fallback: the mount from the URDF (frames without the robot prefix).
    std::string err;
    auto model = RobotModel::fromFile(urdf_file_, &err);
    const std::string link = camera_frame.substr(camera_frame.find_last_of('/') + 1);
    if (model) {
      auto m = model->mount(link);
      if (m) {
        mount_ = *m;
        mount_frame_ = camera_frame;
        *out = *m;
        ROS_INFO("%s: camera mount of %s from %s (tf: %s)", pnh_.getNamespace().c_str(),
                 link.c_str(), urdf_file_.c_str(), tf_error.c_str());
        return true;
      }
    }
  }
  ROS_WARN_THROTTLE(5.0, "%s: no transform %s -> %s (%s); frame skipped",
                    pnh_.getNamespace().c_str(), camera_frame.c_str(), base_frame_.c_str(),
                    tf_error.c_str());
  return false;
}

void StereoFeaturesNode::onPair(const sensor_msgs::ImageConstPtr& left,
                                const sensor_msgs::ImageConstPtr& right) {
  const std::string me = pnh_.getNamespace();
  ++frames_;
  auto skip = [&](const std::string& why) {
    ++skipped_;
    ROS_WARN_THROTTLE(2.0, "%s: stereo pair at %.3f skipped: %s", me.c_str(),
                      left->header.stamp.toSec(), why.c_str());
  };
  if (!left_info_ || !right_info_)
    return skip("no camera_info received yet on stereo/{left,right}/camera_info");
  features::StereoCamera cam;
  std::string error;
  if (!features_ros::cameraFromInfo(*left_info_, *right_info_, &cam, &error))
    return skip("camera_info: " + error);
  namespace enc = sensor_msgs::image_encodings;
  for (const auto* m : {left.get(), right.get()}) {
    if (m->encoding != enc::BGR8 && m->encoding != enc::RGB8 && m->encoding != enc::BGRA8 &&
        m->encoding != enc::RGBA8)
      return skip("unexpected encoding '" + m->encoding + "' (need bgr8/rgb8)");
    if (m->width == 0 || m->height == 0 || m->data.empty()) return skip("empty image");
  }
  cv_bridge::CvImageConstPtr l, r;
  try {
    l = cv_bridge::toCvShare(left, enc::BGR8);
    r = cv_bridge::toCvShare(right, enc::BGR8);
  } catch (const cv_bridge::Exception& e) {
    return skip(std::string("cv_bridge: ") + e.what());
  }
  if (!features::validatePair(l->image, r->image, cam, &error)) return skip(error);
  Eigen::Isometry3d base_T_cam;
  if (!cameraMount(left->header.frame_id, left->header.stamp, &base_T_cam)) {
    ++skipped_;
    return;
  }
  const features::ExtractionResult res = extractor_->process(l->image, r->image, cam, &error);
  landmarks_pub_.publish(features_ros::toMessage(res, base_T_cam, left->header));
  std::vector<features::RobotDetection> robots;
  if (detect_robots_) {
    const features::RobotDetector det(robot_cfg_, base_T_cam);
    robots = det.detect(l->image, r->image, cam);
    for (const features::RobotDetection& d : robots)
      robots_pub_.publish(
          features_ros::toMessage(d, base_frame_, left->header.stamp, robot_label_));
  }
  if (debug_pub_.getNumSubscribers() > 0) {
    cv_bridge::CvImage dbg(left->header, enc::BGR8, l->image.clone());
    features::drawResult(&dbg.image, res);
    for (const features::RobotDetection& d : robots)
      for (const features::CubeObservation& c : d.cubes)
        cv::drawMarker(dbg.image, cv::Point(cvRound(c.left.x), cvRound(c.left.y)),
                       cv::Scalar(255, 0, 255), cv::MARKER_CROSS, 12, 2);
    debug_pub_.publish(dbg.toImageMsg());
  }
}

}  // namespace coop_mapping
