// Pure conversions between the allocation library and the ROS messages (no NodeHandle).
//
// Slave-to-slave messages of the distributed strategy travel as positions (Table 5.2):
//   RESERVE -> id SLAVE_DESTINATION, tasks in state RESERVED (assigned_slave = sender, epoch)
//   DONE    -> id SLAVE_DESTINATION, tasks in state DONE
//   HANDOVER-> id SLAVE_DESTINATION, tasks in state ASSIGNED (assigned_slave = the idle slave
//              the sender hands them to, epoch)
//   ACK     -> id MASTER_DESTINATION ("acknowledgement"), no tasks
// header.seq carries the sender's message number (the acknowledged one for an ACK) and pose
// the sender's position.
#pragma once

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <sensor_msgs/LaserScan.h>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "coop_mapping/Position.h"
#include "coop_mapping/RobotStatus.h"
#include "coop_mapping/Task.h"
#include "coop_mapping/allocation/negotiation.h"
#include "coop_mapping/allocation/slave_task_executor.h"
#include "coop_mapping/protocol/frame.h"

namespace coop_mapping {

/// @brief Task.msg -> AllocTask (detection time in seconds). Returns nullopt for a non-finite
/// place.
std::optional<allocation::AllocTask> toAllocTask(const Task& task);

/// @brief Task.msg -> the executor's task (place.theta is the heading; state DONE / FAILED
/// map to the finished states, every other to OPEN). A non-finite place is kept (the
/// executor drops it with a warning).
allocation::ExecTask toExecTask(const Task& task);

/// @brief The acknowledgement (position ID 1) of `ack`: `task` (the master's message for it,
/// or a default one) with its id, `self` as the slave and the outcome (DONE / FAILED); the
/// pose is the acknowledged place.
Position toAckPosition(const allocation::ExecAck& ack, Task task, const std::string& self,
                       const std::string& frame, const ros::Time& stamp);

/// @brief The executor's status as RobotStatus (role slave; pose and header left to the caller).
RobotStatus toStatusMsg(const allocation::ExecStatus& status, const std::string& robot);

/// @brief Laser end points in the robot frame (x forward), the laser `offset_x` m ahead of the
/// base; returns outside [range_min, range_max) and non-finite ones are skipped.
std::vector<exploration::Point2D> laserObstacles(const sensor_msgs::LaserScan& scan,
                                                 double offset_x);

/// @brief A negotiation message as a Position with its Table 5.2 id.
Position toPosition(const allocation::AllocationMessage& m, protocol::PositionId* id);

/// @brief Position from `source` to `self` -> negotiation message; nullopt (with *error) when it
/// is not one (wrong id, tasks in states that mean nothing here, mixed states).
std::optional<allocation::AllocationMessage> fromPosition(const std::string& source,
                                                          const std::string& self,
                                                          protocol::PositionId id,
                                                          const Position& p, std::string* error);

/// @brief Planar pose (x, y, yaw) of a pose message; nullopt (with *error) for a non-finite
/// pose or a quaternion far from unit length.
std::optional<std::array<double, 3>> planarPose(const geometry_msgs::Pose& pose,
                                                std::string* error = nullptr);

/// @brief Pose of a sensor in the map from the robot's planar pose (x, y, yaw; base on the
/// floor) and the base -> sensor mount (e.g. the RoSi frame: the scanning pose of 4.3.3).
geometry_msgs::Pose sensorPoseInMap(const std::array<double, 3>& base_in_map,
                                    const geometry_msgs::Transform& base_to_sensor);

}  // namespace coop_mapping
