// rostest: tf resolves master1/base_link -> master1/stereo_left_optical and
// slave1/base_link -> slave1/rosi to the values of the URDF (read with the same loader).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "coop_mapping/common/robot_model.h"

namespace {

void expectTfMatchesUrdf(tf2_ros::Buffer& buffer, const std::string& urdf_param,
                         const std::string& ns, const std::string& link) {
  ros::NodeHandle pnh("~");
  std::string path, err;
  ASSERT_TRUE(pnh.getParam(urdf_param, path));
  auto model = coop_mapping::RobotModel::fromFile(path, &err);
  ASSERT_TRUE(model) << err;
  auto expected = model->mount(link);
  ASSERT_TRUE(expected) << link;

  geometry_msgs::TransformStamped t;
  try {
    t = buffer.lookupTransform(ns + "/base_link", ns + "/" + link, ros::Time(0),
                               ros::Duration(20.0));
  } catch (const tf2::TransformException& e) {
    FAIL() << e.what();
  }
  EXPECT_NEAR(t.transform.translation.x, expected->translation().x(), 1e-6);
  EXPECT_NEAR(t.transform.translation.y, expected->translation().y(), 1e-6);
  EXPECT_NEAR(t.transform.translation.z, expected->translation().z(), 1e-6);
  const Eigen::Quaterniond q(expected->rotation());
  const Eigen::Quaterniond got(t.transform.rotation.w, t.transform.rotation.x,
                               t.transform.rotation.y, t.transform.rotation.z);
  EXPECT_NEAR(std::abs(q.dot(got)), 1.0, 1e-6);
}

}  // namespace

TEST(RobotDescriptionTf, MasterStereoLeftOptical) {
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  expectTfMatchesUrdf(buffer, "master_urdf", "master1", "stereo_left_optical");
  expectTfMatchesUrdf(buffer, "master_urdf", "master1", "laser");
}

TEST(RobotDescriptionTf, SlaveRosi) {
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  expectTfMatchesUrdf(buffer, "slave_urdf", "slave1", "rosi");
  expectTfMatchesUrdf(buffer, "slave_urdf", "slave1", "rosi_camera_optical");
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_robot_description_tf");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
