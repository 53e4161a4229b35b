// Negotiation messages <-> Position (Table 5.2 ids) and Task.msg -> AllocTask, including the
// malformed inputs the node must reject.
#include <gtest/gtest.h>

#include <cmath>

#include "coop_mapping/ros/allocation_conversions.h"

using namespace coop_mapping;
namespace a = coop_mapping::allocation;

TEST(AllocationConversions, ReserveDoneAckRoundTrip) {
  for (auto type : {a::AllocationMessage::Type::RESERVE, a::AllocationMessage::Type::DONE,
                    a::AllocationMessage::Type::ACK, a::AllocationMessage::Type::HANDOVER}) {
    a::AllocationMessage m;
    m.type = type;
    m.from = "slave2";
    m.to = "slave1";
    m.seq = 77;
    m.epoch = type == a::AllocationMessage::Type::RESERVE || type == a::AllocationMessage::Type::HANDOVER ? 3 : 0;
    if (type == a::AllocationMessage::Type::HANDOVER) m.assignee = "slave3";
    m.position = {1.5, -2.0};
    if (type != a::AllocationMessage::Type::ACK) m.task_ids = {4, 9};
    protocol::PositionId id;
    const Position p = toPosition(m, &id);
    EXPECT_EQ(id, type == a::AllocationMessage::Type::ACK ? protocol::PositionId::MASTER_DESTINATION
                                                          : protocol::PositionId::SLAVE_DESTINATION);
    std::string err;
    const auto back = fromPosition("slave2", "slave1", id, p, &err);
    ASSERT_TRUE(back.has_value()) << err;
    EXPECT_EQ(back->type, m.type);
    EXPECT_EQ(back->seq, 77u);
    EXPECT_EQ(back->epoch, m.epoch);
    EXPECT_EQ(back->task_ids, m.task_ids);
    EXPECT_DOUBLE_EQ(back->position.x, 1.5);
    EXPECT_EQ(back->from, "slave2");
    EXPECT_EQ(back->to, "slave1");
    EXPECT_EQ(back->assignee, m.assignee);
  }
}

TEST(AllocationConversions, MalformedReservationsAreRejected) {
  std::string err;
  Position p;
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SLAVE_DESTINATION, p, &err));
  EXPECT_NE(err.find("without tasks"), std::string::npos);
  Task t;
  t.id = 1;
  t.state = Task::STATE_OPEN;
  p.tasks.push_back(t);
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SLAVE_DESTINATION, p, &err));
  EXPECT_NE(err.find("state"), std::string::npos);
  p.tasks[0].state = Task::STATE_RESERVED;
  t.state = Task::STATE_DONE;
  p.tasks.push_back(t);
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SLAVE_DESTINATION, p, &err));
  EXPECT_NE(err.find("mixes"), std::string::npos);
  // A handover must name its assignee, the same one for every task.
  Position h;
  Task ht;
  ht.id = 3;
  ht.state = Task::STATE_ASSIGNED;
  h.tasks.push_back(ht);
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SLAVE_DESTINATION, h, &err));
  EXPECT_NE(err.find("assignee"), std::string::npos);
  h.tasks[0].assigned_slave = "s1";
  ht.assigned_slave = "s3";
  h.tasks.push_back(ht);
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SLAVE_DESTINATION, h, &err));
  EXPECT_NE(err.find("mixes"), std::string::npos);
  EXPECT_FALSE(fromPosition("s2", "s1", protocol::PositionId::SCANNING, p, &err));
  EXPECT_NE(err.find("position id 3"), std::string::npos);
}

TEST(AllocationConversions, TaskToAllocTask) {
  Task t;
  t.id = 12;
  t.place.x = 3.0;
  t.place.y = 4.0;
  t.group = 2;
  t.detection_time = ros::Time(17, 500000000);
  const auto at = toAllocTask(t);
  ASSERT_TRUE(at.has_value());
  EXPECT_EQ(at->id, 12u);
  EXPECT_EQ(at->group, 2u);
  EXPECT_DOUBLE_EQ(at->detection_time, 17.5);
  EXPECT_DOUBLE_EQ(at->place.y, 4.0);
  t.place.x = std::nan("");
  EXPECT_FALSE(toAllocTask(t).has_value());
}
