// rostest node playing slave1 for a real master_explorer (exploration_failed_task.test): a
// FAILED acknowledgement (position ID 1, the task's state FAILED) marks the master's task
// failed in its task_list; one naming another master's task changes nothing.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <mutex>

#include "coop_mapping/Position.h"
#include "coop_mapping/TaskList.h"
#include "coop_mapping/ros/coordinator_client.h"
#include "coop_test/ros_wait.h"

using namespace coop_mapping;

namespace {
const Task* find(const TaskList& l, uint32_t id) {
  for (const auto& t : l.tasks)
    if (t.id == id) return &t;
  return nullptr;
}
}  // namespace

TEST(ExplorationFailedTask, MasterMarksAFailedTask) {
  ros::NodeHandle nh;
  std::mutex mu;
  TaskList last;
  int lists = 0;
  auto sub = nh.subscribe<TaskList>("/master1/task_list", 10, [&](const TaskList::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mu);
    last = *m;
    ++lists;
  });
  CoordinatorClient client(nh, "slave1", "/team1");
  // master1 records a task where it sweeps at its start (exploration domain).
  ASSERT_TRUE(coop_test::waitFor(
      [&] {
        std::lock_guard<std::mutex> l(mu);
        return !last.tasks.empty();
      },
      90.0))
      << "master1 published no task";
  Task task;
  {
    std::lock_guard<std::mutex> l(mu);
    task = last.tasks.front();
  }
  ASSERT_NE(task.state, Task::STATE_FAILED);
  const auto report = [&](Task t) {
    Position ack;
    ack.header.stamp = ros::Time::now();
    ack.header.frame_id = "map";
    ack.pose.x = t.place.x;
    ack.pose.y = t.place.y;
    t.assigned_slave = "slave1";
    t.state = Task::STATE_FAILED;
    ack.tasks.push_back(t);
    std::string err;
    EXPECT_TRUE(client.sendPosition("master1", protocol::PositionId::MASTER_DESTINATION, ack, &err))
        << err;
  };
  // Another master's task with the same id: not ours, nothing changes.
  Task foreign = task;
  foreign.master = "master2";
  report(foreign);
  int seen = 0;
  {
    std::lock_guard<std::mutex> l(mu);
    seen = lists;
  }
  coop_test::waitFor([] { return false; }, 3.0);  // the report is delivered (or not) meanwhile
  {
    std::lock_guard<std::mutex> l(mu);
    const Task* t = find(last, task.id);
    ASSERT_NE(t, nullptr);
    EXPECT_NE(t->state, Task::STATE_FAILED)
        << "a FAILED report for master2's task " << task.id << " was applied";
  }
  // Ours: the next task list shows it FAILED.
  report(task);
  EXPECT_TRUE(coop_test::waitFor(
      [&] {
        std::lock_guard<std::mutex> l(mu);
        const Task* t = find(last, task.id);
        return lists > seen && t && t->state == Task::STATE_FAILED;
      },
      30.0))
      << "master1's task_list does not show task " << task.id << " failed";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "exploration_failed_task_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
