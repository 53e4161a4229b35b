// rosi_capture node logic; see include/coop_mapping/ros/rosi_capture.h.
#include "coop_mapping/ros/rosi_capture.h"

#include <coop_mapping/LandmarkObservationArray.h>
#include <coop_mapping/RobotPoseDetection.h>
#include <coop_mapping/RosiScanStatus.h>
#include <coop_mapping/ScanResult.h>
#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/Marker.h>
#include <xmlrpcpp/XmlRpcException.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/common/robot_names.h"
#include "coop_mapping/ros/robot_description_publisher.h"
#include "coop_mapping/ros/rosi_conversions.h"

namespace coop_mapping {
namespace {

double xmlDouble(XmlRpc::XmlRpcValue& v, const char* key, double def) {
  if (!v.hasMember(key)) return def;
  XmlRpc::XmlRpcValue& x = v[key];
  if (x.getType() == XmlRpc::XmlRpcValue::TypeDouble) return static_cast<double>(x);
  if (x.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(x);
  throw std::runtime_error(std::string("field '") + key + "' is not a number");
}

}  // namespace

RosiCapture::RosiCapture(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh) {
  if (!readParameters(pnh)) {
    ok_ = false;
    return;
  }
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
  points_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("rosi/points", 1, true);
  mesh_pub_ = nh_.advertise<visualization_msgs::Marker>("rosi/mesh", 1, true);
  features_pub_ = nh_.advertise<coop_mapping::LandmarkObservationArray>("rosi/features", 5);
  master_pub_ = nh_.advertise<coop_mapping::RobotPoseDetection>("rosi/master_pose", 5);
  done_pub_ = nh_.advertise<coop_mapping::ScanResult>("rosi/scan_done", 5);
  status_pub_ = nh_.advertise<coop_mapping::RosiScanStatus>("rosi/scan_status", 5, true);
  start_client_ = nh_.serviceClient<coop_mapping::StartScan>("rosi/start");
  line_sub_ = nh_.subscribe("rosi/lines", 500, &RosiCapture::onLine, this);
  image_sub_ = nh_.subscribe("rosi/camera/image_raw", 2, &RosiCapture::onImage, this);
  info_sub_ = nh_.subscribe("rosi/camera/camera_info", 2, &RosiCapture::onCameraInfo, this);
  scan_srv_ = nh_.advertiseService("rosi/scan", &RosiCapture::onScan, this);
  if (replay_) {
    finished_sub_ = nh_.subscribe("rosi/scan_finished", 5, &RosiCapture::onScanFinished, this);
  }
  timer_ = nh_.createTimer(ros::Duration(0.05), &RosiCapture::onTimer, this);
  ROS_INFO("rosi_capture: ready (%s, %d points per line, %.1f s scans%s)", rosi_frame_.c_str(),
           geometry_.points_per_line, scan_time_,
           replay_ ? "; replay mode: scans from recorded lines" : "");
}

RosiCapture::~RosiCapture() = default;

namespace {
bool fail(const std::string& why) {
  ROS_FATAL("rosi_capture: %s", why.c_str());
  return false;
}
}  // namespace

bool RosiCapture::readParameters(ros::NodeHandle& pnh) {
  robot_ = robotNameFromNamespace(nh_.getNamespace());
  pnh.param<std::string>("rosi_frame", rosi_frame_, prefixedFrame(robot_, "rosi"));
  pnh.param<std::string>("base_frame", base_frame_, prefixedFrame(robot_, "base_link"));
  pnh.param<std::string>("map_frame", map_frame_, "map");
  pnh.param<std::string>("ply_dir", ply_dir_, "");
  pnh.param<std::string>("detected_robot", detected_robot_, "");
  pnh.param("scan_time", scan_time_, 6.0);
  pnh.param("line_rate", line_rate_, 20.0);
  pnh.param("timeout_margin", timeout_margin_, 2.0);
  pnh.param("range_sigma", range_sigma_, 0.005);
  pnh.param("publish_mesh", publish_mesh_, true);
  pnh.param("detect_master", detect_master_, true);
  pnh.param("wait_for_camera", wait_for_camera_, true);
  pnh.param("replay", replay_, false);
  pnh.param("points_per_line", geometry_.points_per_line, 401);
  pnh.param("min_range", geometry_.min_range, 0.05);
  pnh.param("max_range", geometry_.max_range, 0.0);
  pnh.param("texture/zbuffer_cell", texture_.zbuffer_cell, 8);
  pnh.param("texture/depth_tolerance", texture_.depth_tolerance, 0.05);
  pnh.param("texture/depth_tolerance_factor", texture_.depth_tolerance_factor, 0.03);
  pnh.param("triangulation/jump_base", triangulation_.jump_base, 0.05);
  pnh.param("triangulation/jump_factor", triangulation_.jump_factor, 0.10);
  pnh.param("features/min_region_pixels", feature_config_.min_region_pixels, 150);
  pnh.param("features/min_distance", feature_config_.min_distance, 2.0);
  pnh.param("features/max_distance", feature_config_.max_distance, 8.0);
  pnh.param("features/min_points", feature_config_.min_points, 15);
  pnh.param("features/reject_border_regions", feature_config_.reject_border_regions, true);
  double thr = beacon_config_.intensity_threshold;
  pnh.param("beacons/intensity_threshold", thr, 0.9);
  beacon_config_.intensity_threshold = static_cast<float>(thr);
  pnh.param("beacons/cluster_radius", beacon_config_.cluster_radius, 0.08);
  pnh.param("beacons/max_range", beacon_config_.max_range, 10.0);

  if (!(scan_time_ > 0.0) || !(line_rate_ > 0.0) || geometry_.points_per_line < 2 ||
      texture_.zbuffer_cell < 1 || timeout_margin_ < 0.0) {
    return fail("~scan_time, ~line_rate, ~timeout_margin must be positive, ~points_per_line >= 2");
  }

  return readFeatureClasses(pnh) && readMounts(pnh);
}

// ~features/classes (Alg. 6.4 prior knowledge): a list of dicts, defaults = door + extinguisher.
bool RosiCapture::readFeatureClasses(ros::NodeHandle& pnh) {
  XmlRpc::XmlRpcValue list;
  if (pnh.getParam("features/classes", list)) {
    if (list.getType() != XmlRpc::XmlRpcValue::TypeArray) {
      return fail("~features/classes must be a list");
    }
    try {
      for (int i = 0; i < list.size(); ++i) {
        XmlRpc::XmlRpcValue& c = list[i];
        rosi::FeatureClassSpec s;
        if (c.hasMember("name")) s.name = static_cast<std::string>(c["name"]);
        s.landmark_class = static_cast<uint8_t>(xmlDouble(c, "landmark_class", 0));
        s.hue = xmlDouble(c, "hue", s.hue);
        s.hue_tolerance = xmlDouble(c, "hue_tolerance", s.hue_tolerance);
        s.min_saturation = xmlDouble(c, "min_saturation", s.min_saturation);
        s.min_value = xmlDouble(c, "min_value", s.min_value);
        s.width = xmlDouble(c, "width", s.width);
        s.height = xmlDouble(c, "height", s.height);
        s.width_tolerance = xmlDouble(c, "width_tolerance", s.width_tolerance);
        s.height_tolerance = xmlDouble(c, "height_tolerance", s.height_tolerance);
        s.ratio_threshold = xmlDouble(c, "ratio_threshold", s.ratio_threshold);
        if (!(s.width > 0.0) || !(s.height > 0.0)) throw std::runtime_error("width/height <= 0");
        classes_.push_back(s);
      }
    } catch (const std::exception& e) {
      return fail(std::string("~features/classes: ") + e.what());
    } catch (const XmlRpc::XmlRpcException& e) {
      return fail("~features/classes: " + e.getMessage());
    }
  } else {
    classes_ = rosi::defaultFeatureClasses();
  }

  return true;
}

// Mounts from the URDF (never constants in code): base <- rosi, rosi -> camera; the master's
// beacons.
bool RosiCapture::readMounts(ros::NodeHandle& pnh) {
  std::string urdf_file, xml, err, camera_link;
  pnh.param<std::string>("urdf_file", urdf_file, "");
  pnh.param<std::string>("camera_link", camera_link, "rosi_camera_optical");
  std::optional<RobotModel> model;
  if (!urdf_file.empty()) {
    model = RobotModel::fromFile(urdf_file, &err);
  } else if (nh_.getParam("robot_description", xml)) {
    model = RobotModel::fromXml(xml, &err);
  } else {
    err = "neither ~urdf_file nor robot_description is set";
  }
  if (!model) return fail(err);
  auto rosi_mount = model->mount("rosi");
  auto cam_mount = model->mount(camera_link, "rosi");
  if (!rosi_mount || !cam_mount) {
    return fail("URDF '" + model->name() + "' has no link 'rosi' or '" + camera_link + "'");
  }
  base_from_rosi_ = *rosi_mount;
  camera_from_rosi_ = cam_mount->inverse();

  std::string master_urdf;
  pnh.param<std::string>("master_urdf_file", master_urdf, "");
  if (!master_urdf.empty()) {
    auto master = RobotModel::fromFile(master_urdf, &err);
    if (!master) return fail(err);
    auto l = master->mount("beacon_left"), r = master->mount("beacon_right"),
         h = master->mount("beacon_head");
    if (!l || !r || !h) return fail("master URDF " + master_urdf + " lacks beacon_* links");
    beacons_.left = l->translation().head<2>();
    beacons_.right = r->translation().head<2>();
    beacons_.head = h->translation().head<2>();
  } else if (detect_master_) {
    ROS_WARN("rosi_capture: ~master_urdf_file not set; using the Odete2 beacon layout");
  }
  return true;
}

bool RosiCapture::onScan(coop_mapping::StartScan::Request& req,
                         coop_mapping::StartScan::Response& res) {
  if (replay_) {
    res.accepted = false;
    res.message = "replay mode: scans come from recorded lines, not on request";
    ROS_WARN("rosi_capture: scan request for task %u refused: %s", req.task_id,
             res.message.c_str());
    return true;
  }
  if (scan_.active) {
    res.accepted = false;
    res.scan_id = scan_.scan_id;
    res.message = "busy: scan " + std::to_string(scan_.scan_id) + " is in progress";
    ROS_WARN("rosi_capture: scan request for task %u refused: %s", req.task_id,
             res.message.c_str());
    return true;
  }
  if (!std::isfinite(req.duration) || req.duration < 0.0) {
    res.accepted = false;
    res.message = "invalid scan duration";
    ROS_WARN("rosi_capture: scan request for task %u refused: invalid duration", req.task_id);
    return true;
  }
  if (line_sub_.getNumPublishers() == 0) {
    res.accepted = false;
    res.message = "not ready: no scanner publishing on " + line_sub_.getTopic() + " yet";
    ROS_WARN("rosi_capture: scan request for task %u refused: %s", req.task_id,
             res.message.c_str());
    return true;
  }
  if (wait_for_camera_ &&
      (image_sub_.getNumPublishers() == 0 || info_sub_.getNumPublishers() == 0)) {
    res.accepted = false;
    res.message = "not ready: no camera publishing on " + image_sub_.getTopic() + " and " +
                  info_sub_.getTopic() + " yet";
    ROS_WARN("rosi_capture: scan request for task %u refused: %s", req.task_id,
             res.message.c_str());
    return true;
  }
  coop_mapping::StartScan start;
  start.request = req;
  if (!start_client_.call(start)) {
    res.accepted = false;
    res.message = "scanner driver service " + start_client_.getService() + " is not available";
    ROS_ERROR("rosi_capture: %s", res.message.c_str());
    return true;
  }
  if (!start.response.accepted) {
    res = start.response;
    ROS_WARN("rosi_capture: scanner refused the scan: %s", start.response.message.c_str());
    return true;
  }
  const double duration = req.duration > 0.0 ? req.duration : scan_time_;
  scan_ = ActiveScan();
  scan_.active = true;
  scan_.task_id = req.task_id;
  scan_.scan_id = start.response.scan_id;
  scan_.start = ros::Time::now();
  scan_.deadline = scan_.start + ros::Duration(duration + timeout_margin_);
  scan_.last_line = scan_.start;
  scan_.expected_lines = static_cast<uint32_t>(std::floor(duration * line_rate_ + 1e-6));
  lookupScanPose(ros::Time(0));
  res.accepted = true;
  res.scan_id = scan_.scan_id;
  res.message = "scan " + std::to_string(scan_.scan_id) + " started, expecting " +
                std::to_string(scan_.expected_lines) + " lines";
  ROS_INFO("rosi_capture: task %u: %s", req.task_id, res.message.c_str());
  return true;
}

void RosiCapture::lookupScanPose(const ros::Time& stamp) {
  // Scanning pose: the rosi frame in the map frame at the start of the scan.
  try {
    const auto t = tf_buffer_->lookupTransform(map_frame_, rosi_frame_, stamp);
    scan_.scan_pose.position.x = t.transform.translation.x;
    scan_.scan_pose.position.y = t.transform.translation.y;
    scan_.scan_pose.position.z = t.transform.translation.z;
    scan_.scan_pose.orientation = t.transform.rotation;
    scan_.have_pose = true;
  } catch (const std::exception& e) {
    scan_.scan_pose.orientation.w = 1.0;
    ROS_WARN("rosi_capture: no scanning pose (%s -> %s) at the scan start: %s", map_frame_.c_str(),
             rosi_frame_.c_str(), e.what());
  }
}

void RosiCapture::beginReplayedScan(uint32_t scan_id, const ros::Time& stamp) {
  if (scan_.active) {
    ROS_WARN("rosi_capture: replay: scan %u began before scan %u finished; that one is dropped",
             scan_id, scan_.scan_id);
  }
  scan_ = ActiveScan();
  scan_.active = true;
  scan_.task_id = scan_id;
  scan_.scan_id = scan_id;
  scan_.start = stamp;
  // Ends with rosi/scan_finished; the timer's partial-scan check still guards a bag that
  // stops inside a scan.
  scan_.deadline = ros::Time::now() + ros::Duration(scan_time_ + timeout_margin_);
  scan_.last_line = ros::Time::now();
  scan_.expected_lines = static_cast<uint32_t>(std::floor(scan_time_ * line_rate_ + 1e-6));
  last_replayed_scan_ = scan_id;
  // The robot stands while it scans: the latest transform is the one at the scan start (as
  // live, which looks up the latest at the request).
  lookupScanPose(ros::Time(0));
  ROS_INFO("rosi_capture: replay: scan %u begins", scan_id);
}

void RosiCapture::onScanFinished(const std_msgs::UInt32::ConstPtr& msg) {
  if (!scan_.active || msg->data != scan_.scan_id) {
    ROS_WARN("rosi_capture: replay: scan_finished for scan %u, which is not being collected",
             msg->data);
    return;
  }
  // The driver has sent all its lines. A bag orders messages by their arrival at the recorder,
  // so the last line may come just after this: finish now when the nominal count is in, else
  // shortly (onTimer), expecting every index up to the highest one seen then, so a line lost
  // on the way still makes the scan partial.
  if (scan_.lines.size() >= scan_.expected_lines) {
    finish(false);
  } else {
    scan_.finish_after = ros::Time::now() + ros::Duration(0.5);
  }
}

void RosiCapture::finishReplayedScan() {
  if (!scan_.lines.empty()) scan_.expected_lines = scan_.lines.rbegin()->first + 1;
  finish(false);
}

void RosiCapture::onLine(const coop_mapping::RosiLine::ConstPtr& msg) {
  if (replay_ && msg->scan_id != scan_.scan_id && msg->scan_id != last_replayed_scan_) {
    beginReplayedScan(msg->scan_id, msg->header.stamp);
  }
  if (!scan_.active || msg->scan_id != scan_.scan_id) {
    ROS_DEBUG("rosi_capture: line %u of scan %u outside an active scan ignored", msg->line_index,
              msg->scan_id);
    return;
  }
  scan_.last_line = ros::Time::now();
  rosi::LineData line = fromMsg(*msg);
  std::string err;
  if (!rosi::validateLine(line, geometry_, &err)) {
    ++scan_.rejected;
    ROS_WARN("rosi_capture: rejected %s", err.c_str());
    return;
  }
  if (!scan_.lines.empty()) {
    const rosi::LineData& first = scan_.lines.begin()->second;
    if (first.angle_min != line.angle_min || first.angle_increment != line.angle_increment) {
      ++scan_.rejected;
      ROS_WARN("rosi_capture: rejected line %u of scan %u: scan angles differ from the scan's",
               line.line_index, line.scan_id);
      return;
    }
  }
  scan_.lines[line.line_index] = std::move(line);
  if (scan_.lines.size() >= scan_.expected_lines && (!replay_ || !scan_.finish_after.isZero())) {
    finish(false);
  }
}

void RosiCapture::onImage(const sensor_msgs::Image::ConstPtr& msg) {
  cv_bridge::CvImageConstPtr cv;
  try {
    cv = cv_bridge::toCvCopy(msg, sensor_msgs::image_encodings::BGR8);
  } catch (const std::exception& e) {
    ROS_WARN_THROTTLE(5.0, "rosi_capture: camera image rejected (encoding '%s'): %s",
                      msg->encoding.c_str(), e.what());
    image_.release();  // never texture with an older frame than the camera's latest
    return;
  }
  if (have_info_ && (msg->width != info_.width || msg->height != info_.height)) {
    ROS_WARN_THROTTLE(5.0, "rosi_capture: camera image rejected: %ux%u, camera_info says %ux%u",
                      msg->width, msg->height, info_.width, info_.height);
    image_.release();
    return;
  }
  image_ = cv->image;
  image_stamp_ = msg->header.stamp;
}

void RosiCapture::onCameraInfo(const sensor_msgs::CameraInfo::ConstPtr& msg) {
  rosi::CameraModel cam;
  std::string err;
  if (!cameraModelFromInfo(*msg, camera_from_rosi_, &cam, &err)) {
    ROS_WARN_THROTTLE(5.0, "rosi_capture: camera_info rejected: %s", err.c_str());
    return;
  }
  info_ = *msg;
  have_info_ = true;
  if (!image_.empty() && (image_.cols != static_cast<int>(info_.width) ||
                          image_.rows != static_cast<int>(info_.height))) {
    image_.release();  // an image of another size than the calibration is unusable
  }
}

void RosiCapture::onTimer(const ros::TimerEvent&) {
  // Partial when the nominal scan time plus the margin is over and the scanner has been
  // silent for the margin (a slow but working scanner is waited for).
  const ros::Time now = ros::Time::now();
  if (scan_.active && !scan_.finish_after.isZero() && now >= scan_.finish_after) {
    finishReplayedScan();
    return;
  }
  if (scan_.active && now > scan_.deadline &&
      now > scan_.last_line + ros::Duration(timeout_margin_)) {
    finish(true);
  }
}

void RosiCapture::publishStatus(bool complete, uint32_t points, uint32_t features,
                                const std::string& text) {
  coop_mapping::RosiScanStatus st;
  st.header.stamp = ros::Time::now();
  st.header.frame_id = rosi_frame_;
  st.task_id = scan_.task_id;
  st.scan_id = scan_.scan_id;
  st.complete = complete;
  st.lines_received = static_cast<uint32_t>(scan_.lines.size());
  st.lines_expected = scan_.expected_lines;
  st.lines_rejected = scan_.rejected;
  st.points = points;
  st.features = features;
  st.message = text;
  status_pub_.publish(st);
}

// Why a scan with lines missing (or timed out) is not published.
std::string RosiCapture::partialScanReason() const {
  std::ostringstream why;
  why << "scan " << scan_.scan_id << " (task " << scan_.task_id
      << ") is partial: " << scan_.lines.size() << " of " << scan_.expected_lines << " lines";
  if (scan_.rejected) why << ", " << scan_.rejected << " rejected";
  int listed = 0;
  for (uint32_t i = 0; i < scan_.expected_lines && listed < 5; ++i) {
    if (scan_.lines.count(i)) continue;
    why << (listed++ ? ", " : " (missing ") << i;
  }
  if (listed) why << (listed == 5 ? ", ...)" : ")");
  why << "; not published";
  return why.str();
}

// Texture (6.5.3) and geometric features (Alg. 6.3/6.4) of the image from the camera image;
// *texture_note says why there are none ("" when there is a texture).
std::vector<rosi::GeometricFeature> RosiCapture::textureAndFeatures(rosi::RangeImage* img,
                                                                    std::string* texture_note) {
  std::vector<rosi::GeometricFeature> features;
  std::string err;
  rosi::CameraModel cam;
  if (image_.empty() || !have_info_) {
    *texture_note = "no camera image/camera_info: cloud without texture, no features";
  } else if (!cameraModelFromInfo(info_, camera_from_rosi_, &cam, &err)) {
    *texture_note = "camera_info unusable (" + err + "): no texture";
  } else if (!rosi::applyTexture(image_, cam, texture_, img, nullptr, &err)) {
    *texture_note = "texture rejected: " + err;
  } else {
    std::vector<rosi::RegionDecision> decisions;
    features = rosi::extractGeometricFeatures(image_, classes_, feature_config_, img, &decisions);
    for (const auto& d : decisions) {
      ROS_DEBUG("rosi_capture: region %d (%s): %s %s", d.region_id,
                classes_[d.class_index].name.c_str(), d.accepted ? "accepted" : "rejected",
                d.reason.c_str());
    }
  }
  return features;
}

// The master's pose from its three beacons in the range image (5.3.2), published.
void RosiCapture::detectMaster(const rosi::RangeImage& img, const ros::Time& stamp) {
  std::string err;
  const auto centres = rosi::detectBeacons(img, base_from_rosi_, beacons_, beacon_config_);
  if (centres.size() == 3) {
    std::vector<Eigen::Vector2d> xy;
    for (const auto& c : centres) xy.push_back(c.head<2>());
    const auto pose = rosi::poseFromBeacons(xy, beacons_, beacon_config_, &err);
    if (pose) {
      coop_mapping::RobotPoseDetection det;
      det.header.stamp = stamp;
      det.header.frame_id = base_frame_;
      det.robot = detected_robot_;
      det.pose.x = pose->x;
      det.pose.y = pose->y;
      det.pose.theta = pose->theta;
      const double sp = std::max(0.005, pose->rms), sa = std::max(0.01, pose->rms / 0.22);
      det.covariance = {sp * sp, 0, 0, 0, sp * sp, 0, 0, 0, sa * sa};
      master_pub_.publish(det);
    } else {
      ROS_INFO("rosi_capture: scan %u: %s", scan_.scan_id, err.c_str());
    }
  } else if (!centres.empty()) {
    ROS_INFO("rosi_capture: scan %u: %zu beacon clusters (a master needs 3)", scan_.scan_id,
             centres.size());
  }
}

void RosiCapture::finish(bool timed_out) {
  scan_.active = false;
  if (timed_out || scan_.lines.size() < scan_.expected_lines) {
    const std::string why = partialScanReason();
    ROS_ERROR("rosi_capture: %s", why.c_str());
    publishStatus(false, 0, 0, why);
    return;
  }
  std::vector<rosi::LineData> lines;
  lines.reserve(scan_.lines.size());
  for (const auto& kv : scan_.lines) lines.push_back(kv.second);
  rosi::RangeImage img;
  rosi::AssemblyStats st;
  std::string err;
  if (!rosi::assembleRangeImage(lines, geometry_, &img, &st, &err)) {
    ROS_ERROR("rosi_capture: scan %u failed: %s", scan_.scan_id, err.c_str());
    publishStatus(false, 0, 0, "assembly failed: " + err);
    return;
  }
  const ros::Time stamp = scan_.start;

  // Texture (6.5.3) and geometric features (Alg. 6.3/6.4) need a usable camera image.
  std::string texture_note;
  const std::vector<rosi::GeometricFeature> features = textureAndFeatures(&img, &texture_note);
  if (!texture_note.empty())
    ROS_WARN("rosi_capture: scan %u: %s", scan_.scan_id, texture_note.c_str());

  sensor_msgs::PointCloud2 cloud = toPointCloud2(img, rosi_frame_, stamp);
  points_pub_.publish(cloud);

  coop_mapping::LandmarkObservationArray obs;
  obs.header.stamp = stamp;
  obs.header.frame_id = rosi_frame_;
  for (const auto& f : features)
    obs.observations.push_back(toObservation(f, base_from_rosi_, range_sigma_));
  features_pub_.publish(obs);

  if (detect_master_) detectMaster(img, stamp);

  const rosi::Mesh mesh = rosi::triangulate(img, triangulation_);
  if (publish_mesh_) mesh_pub_.publish(toMeshMarker(img, mesh, rosi_frame_, stamp));
  if (!ply_dir_.empty()) {
    const std::string path = ply_dir_ + "/" + (robot_.empty() ? "rosi" : robot_) + "_scan_" +
                             std::to_string(scan_.scan_id) + ".ply";
    if (!rosi::writePly(path, img, mesh, &err)) ROS_WARN("rosi_capture: %s", err.c_str());
  }

  coop_mapping::ScanResult done;
  done.header.stamp = stamp;
  done.header.frame_id = map_frame_;
  done.task_id = scan_.task_id;
  done.slave = robot_;
  done.scan_pose = scan_.scan_pose;
  done.cloud = std::move(cloud);
  // The range image's layout, so that map_fusion meshes the scan in its scan order.
  done.image_width = static_cast<uint32_t>(img.cols);
  done.image_height = static_cast<uint32_t>(img.rows);
  done.image_mask = validityMask(img);
  done_pub_.publish(done);

  std::ostringstream msg;
  msg << "scan " << scan_.scan_id << " complete: " << img.rows << " lines, " << st.valid_points
      << " points, " << mesh.triangles.size() << " triangles, " << features.size() << " features";
  if (!scan_.have_pose) msg << " (no scanning pose from tf)";
  if (!texture_note.empty()) msg << " (" << texture_note << ")";
  ROS_INFO("rosi_capture: task %u: %s", scan_.task_id, msg.str().c_str());
  publishStatus(true, static_cast<uint32_t>(st.valid_points),
                static_cast<uint32_t>(features.size()), msg.str());
  scan_.lines.clear();
}

}  // namespace coop_mapping
