// Scanner stand-in for the rosi_capture rostest: offers rosi/start like rosi_sim, publishes
// the RoSi lines of a known ray-cast scene (rosi_test_scene.h) on rosi/lines, the RoSi camera
// image + camera_info, and map -> <ns>/base_link as static tf. Faults by task id, to test the
// node's input checks: 900 every 10th line too short, 901 the scanner stalls after half the
// lines, 902 some lines without rotation angles (NaN), 903 camera images of the wrong size.
#include <coop_mapping/RosiLine.h>
#include <coop_mapping/StartScan.h>
#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "coop_mapping/ros/robot_description_publisher.h"
#include "rosi_test_scene.h"

namespace {

class TestScanner {
 public:
  TestScanner(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh) {
    pnh.param("publish_rate", rate_, 400.0);
    double x, y, yaw;
    pnh.param("x", x, 1.0);
    pnh.param("y", y, 2.0);
    pnh.param("yaw", yaw, 0.3);
    const std::string ns = coop_mapping::robotNameFromNamespace(nh.getNamespace());
    camera_ = coop_mapping::rosi::makeRosiCamera(rosi_test::kCameraWidth, rosi_test::kCameraHeight,
                                                 rosi_test::kCameraHfov);
    image_ = scene_.render(camera_);
    frame_ = ns + "/rosi_camera_optical";
    line_pub_ = nh_.advertise<coop_mapping::RosiLine>("rosi/lines", 500);
    image_pub_ = nh_.advertise<sensor_msgs::Image>("rosi/camera/image_raw", 2);
    info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("rosi/camera/camera_info", 2);
    start_srv_ = nh_.advertiseService("rosi/start", &TestScanner::onStart, this);
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time::now();
    t.header.frame_id = "map";
    t.child_frame_id = ns + "/base_link";
    t.transform.translation.x = x;
    t.transform.translation.y = y;
    t.transform.rotation.z = std::sin(0.5 * yaw);
    t.transform.rotation.w = std::cos(0.5 * yaw);
    tf_.sendTransform(t);
    camera_timer_ =
        nh_.createTimer(ros::Duration(0.5), [this](const ros::TimerEvent&) { publishCamera(); });
    line_timer_ =
        nh_.createTimer(ros::Duration(1.0 / rate_), &TestScanner::onLineTimer, this, false, false);
  }

 private:
  void publishCamera() {
    const bool wrong = fault_ == 903 && busy_;
    cv::Mat img = image_;
    if (wrong) cv::resize(image_, img, cv::Size(640, 480));
    std_msgs::Header h;
    h.stamp = ros::Time::now();
    h.frame_id = frame_;
    image_pub_.publish(cv_bridge::CvImage(h, "bgr8", img).toImageMsg());
    sensor_msgs::CameraInfo info;
    info.header = h;
    info.width = camera_.width;
    info.height = camera_.height;
    info.distortion_model = "plumb_bob";
    info.D.assign(5, 0.0);
    for (int k = 0; k < 9; ++k) info.K[k] = camera_.K(k / 3, k % 3);
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info.P = {info.K[0], 0, info.K[2], 0, 0, info.K[4], info.K[5], 0, 0, 0, 1, 0};
    info_pub_.publish(info);
  }

  bool onStart(coop_mapping::StartScan::Request& req, coop_mapping::StartScan::Response& res) {
    if (busy_) {
      res.accepted = false;
      res.message = "busy";
      return true;
    }
    coop_mapping::rosi::ScanSpec spec;
    if (req.duration > 0.0) spec.scan_time = req.duration;
    spec.scan_id = ++scan_id_;
    spec.noise_sigma = 0.005;
    spec.seed = scan_id_;
    lines_ = scene_.scan(spec);
    fault_ = req.task_id;
    next_ = 0;
    busy_ = true;
    if (fault_ == 903) publishCamera();  // the wrong-size image arrives before the lines
    line_timer_.start();
    res.accepted = true;
    res.scan_id = scan_id_;
    res.message = "scanning";
    return true;
  }

  void onLineTimer(const ros::TimerEvent&) {
    if (next_ >= lines_.size() || (fault_ == 901 && next_ >= lines_.size() / 2)) {
      line_timer_.stop();
      busy_ = false;
      return;
    }
    const auto& l = lines_[next_];
    coop_mapping::RosiLine m;
    m.header.stamp = ros::Time::now();
    m.header.frame_id = frame_;
    m.scan_id = l.scan_id;
    m.line_index = l.line_index;
    m.rotation_angle = l.rotation_angle;
    m.rotation_speed = l.rotation_speed;
    m.line_duration = l.line_duration;
    m.angle_min = l.angle_min;
    m.angle_increment = l.angle_increment;
    m.range_max = l.range_max;
    m.ranges = l.ranges;
    m.intensities = l.intensities;
    if (fault_ == 900 && next_ % 10 == 5) {
      m.ranges.resize(300);
      m.intensities.resize(300);
    }
    if (fault_ == 902 && next_ % 10 == 5) m.rotation_angle = std::nan("");
    line_pub_.publish(m);
    ++next_;
  }

  ros::NodeHandle nh_;
  double rate_ = 400.0;
  rosi_test::r::SyntheticScene scene_ = rosi_test::makeScene();
  coop_mapping::rosi::CameraModel camera_;
  cv::Mat image_;
  std::string frame_;
  ros::Publisher line_pub_, image_pub_, info_pub_;
  ros::ServiceServer start_srv_;
  ros::Timer camera_timer_, line_timer_;
  tf2_ros::StaticTransformBroadcaster tf_;
  std::vector<coop_mapping::rosi::LineData> lines_;
  size_t next_ = 0;
  uint32_t scan_id_ = 0, fault_ = 0;
  bool busy_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "rosi_test_scanner");
  TestScanner scanner(ros::NodeHandle(), ros::NodeHandle("~"));
  ros::spin();
  return 0;
}
