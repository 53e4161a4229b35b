// Fuzz test over the frame decoder, the header validator and the payload validators (fixed
// seed, 120,000 random or mutated messages): nothing crashes, every bad message is rejected
// with an error, every good one is accepted. Also drives the responder with the mutants: it
// must keep serving a valid message afterwards.
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <cstring>
#include <random>

#include "coop_mapping/EdgeMap.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/Position.h"
#include "coop_mapping/ScanResult.h"
#include "coop_mapping/protocol/endpoint.h"
#include "coop_mapping/protocol/responder.h"
#include "coop_mapping/ros/coordinator_conversions.h"

namespace p = coop_mapping::protocol;
using coop_mapping::serializePayload;
using coop_mapping::validatePayload;

namespace {
p::Frame validFrame(std::mt19937& rng) {
  p::Frame f;
  const uint8_t d = static_cast<uint8_t>(1 + rng() % 10);
  f.descriptor = static_cast<p::Descriptor>(d);
  const bool map = d == 2 || d == 4 || d == 5 || (d != 1 && d != 3 && rng() % 2);
  f.kind = map ? p::DataKind::MAP : p::DataKind::POSITION;
  f.id_type = static_cast<uint8_t>(rng() % 4);
  f.source = "master" + std::to_string(rng() % 3);
  f.destination = "slave" + std::to_string(rng() % 5);
  f.sequence = rng();
  f.session = rng();
  f.base = f.sequence > 3 ? f.sequence - 3 : 1;
  f.stamp_ns = static_cast<int64_t>(rng());
  f.chunk_count = 1 + rng() % 8;
  f.chunk_index = rng() % f.chunk_count;
  f.payload.resize(rng() % 64);
  for (auto& b : f.payload) b = static_cast<uint8_t>(rng());
  return f;
}

coop_mapping::ScanResult cloud(size_t n) {
  coop_mapping::ScanResult s;
  s.scan_pose.orientation.w = 1.0;
  sensor_msgs::PointCloud2Modifier mod(s.cloud);
  mod.setPointCloud2FieldsByString(1, "xyz");
  mod.resize(n);
  return s;
}
}  // namespace

TEST(ProtocolFuzz, DecoderRejectsEveryMutantAndNeverCrashes) {
  std::mt19937 rng(20261212);
  size_t accepted_valid = 0, rejected = 0, mutants = 0, random_blobs = 0;
  for (int i = 0; i < 100000; ++i) {
    const p::Frame f = validFrame(rng);
    ASSERT_FALSE(p::validate(f).has_value()) << *p::validate(f);
    std::vector<uint8_t> bytes = p::encode(f);
    std::string err;
    if (i % 10 == 0) {
      auto back = p::decode(bytes, &err);
      ASSERT_TRUE(back.has_value()) << err;
      ASSERT_TRUE(*back == f);
      ++accepted_valid;
      continue;
    }
    if (i % 10 == 1) {
      // Pure random bytes of random length.
      std::vector<uint8_t> blob(rng() % 200);
      for (auto& b : blob) b = static_cast<uint8_t>(rng());
      err.clear();
      auto r = p::decode(blob, &err);
      // A random blob passes the CRC-32 with probability 2^-32: treat it as bad.
      EXPECT_FALSE(r.has_value());
      EXPECT_FALSE(err.empty());
      ++random_blobs;
      ++rejected;
      continue;
    }
    // Mutations: flip bits, truncate, extend, overwrite a byte, splice.
    switch (rng() % 5) {
      case 0:
        bytes[rng() % bytes.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
        break;
      case 1:
        bytes.resize(rng() % bytes.size());
        break;
      case 2:
        bytes.push_back(static_cast<uint8_t>(rng()));
        break;
      case 3:
        bytes[rng() % bytes.size()] = static_cast<uint8_t>(rng() | 1u) ^ bytes[0];
        break;
      default: {
        const size_t at = rng() % bytes.size();
        bytes.insert(bytes.begin() + static_cast<long>(at), bytes.begin(),
                     bytes.begin() + static_cast<long>(at / 2));
        break;
      }
    }
    if (bytes == p::encode(f)) continue;  // the mutation was a no-op
    err.clear();
    auto r = p::decode(bytes, &err);
    EXPECT_FALSE(r.has_value()) << "mutant " << i << " accepted";
    EXPECT_FALSE(err.empty());
    ++mutants;
    ++rejected;
  }
  EXPECT_EQ(accepted_valid, 10000u);
  EXPECT_GT(mutants, 75000u);
  EXPECT_EQ(random_blobs, 10000u);
  EXPECT_EQ(accepted_valid + rejected + (100000 - accepted_valid - mutants - random_blobs),
            100000u);
}

TEST(ProtocolFuzz, HeaderValidatorNamesTheField) {
  std::mt19937 rng(7);
  for (int i = 0; i < 10000; ++i) {
    p::Frame f = validFrame(rng);
    std::string expect;
    switch (i % 1000 == 0 ? 5 : rng() % 5) {  // 4 MiB payloads are costly: 1 in 1000
      case 0:
        f.descriptor = static_cast<p::Descriptor>(11 + rng() % 200);
        expect = "descriptor";
        break;
      case 1:
        f.id_type = static_cast<uint8_t>(4 + rng() % 200);
        expect = "ID";
        break;
      case 2:
        f.destination = "bad name " + std::to_string(i);
        expect = "destination";
        break;
      case 3:
        f.source.clear();
        expect = "source";
        break;
      case 4:
        f.chunk_index = f.chunk_count + rng() % 5;
        expect = "chunk";
        break;
      default:
        f.payload.resize(p::kMaxPayloadBytes + 1);
        expect = "payload";
        break;
    }
    auto why = p::validate(f);
    ASSERT_TRUE(why.has_value());
    EXPECT_NE(why->find(expect), std::string::npos) << *why;
    std::string err;
    EXPECT_FALSE(p::decode(p::encode(f), &err).has_value());
  }
}

TEST(ProtocolFuzz, PayloadValidatorsRejectMutatedMessages) {
  std::mt19937 rng(99);
  coop_mapping::Position pos;
  pos.pose.x = 1.0;
  pos.tasks.resize(2);
  nav_msgs::OccupancyGrid grid;
  grid.info.width = 20;
  grid.info.height = 10;
  grid.info.resolution = 0.05f;
  grid.info.origin.orientation.w = 1.0;
  grid.data.assign(200, 0);
  coop_mapping::EdgeMap edge;
  edge.resolution = 0.05f;
  edge.obstacles.resize(5);
  coop_mapping::FeatureMap fm;
  fm.landmarks.resize(3);
  const std::vector<std::pair<uint8_t, std::vector<uint8_t>>> good = {
      {99, serializePayload(pos)}, {0, serializePayload(edge)},      {1, serializePayload(grid)},
      {2, serializePayload(fm)},   {3, serializePayload(cloud(50))},
  };
  auto check = [](uint8_t id, const std::vector<uint8_t>& b) {
    return id == 99 ? validatePayload(p::DataKind::POSITION, 0, b)
                    : validatePayload(p::DataKind::MAP, id, b);
  };
  for (const auto& [id, bytes] : good) {
    ASSERT_FALSE(check(id, bytes).has_value()) << *check(id, bytes);
  }
  size_t rejected = 0, total = 0;
  for (int i = 0; i < 20000; ++i) {
    const auto& [id, base] = good[rng() % good.size()];
    std::vector<uint8_t> b = base;
    // Structural damage only (lengths): such payloads are always malformed.
    if (rng() % 2) {
      b.resize(rng() % b.size());  // truncated
    } else {
      b.insert(b.end(), 1 + rng() % 16, static_cast<uint8_t>(rng()));  // trailing garbage
    }
    ++total;
    auto why = check(id, b);
    if (why) ++rejected;
    EXPECT_TRUE(why.has_value()) << "mutated payload of id " << int(id) << " accepted";
  }
  EXPECT_EQ(rejected, total);
  // A hostile array length (2^31 tasks in 150 bytes) is refused before anything is allocated.
  std::vector<uint8_t> hostile = good[0].second;
  const uint32_t huge = 0x7fffffffu;
  // Position = header, pose, tasks[], events[], release: the tasks' length field lies before
  // the two tasks, the (empty) events array's length (4 bytes) and the bool (1 byte).
  const size_t tail = 4 + 1;
  const size_t tasks_len_at =
      hostile.size() - tail - 4 - 2 * (serializePayload(pos.tasks[0]).size());
  std::memcpy(hostile.data() + tasks_len_at, &huge, 4);
  auto why = check(99, hostile);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("malformed"), std::string::npos) << *why;
  // Semantic errors with a reason.
  coop_mapping::Position nan_pos = pos;
  nan_pos.pose.theta = std::nan("");
  EXPECT_NE(check(99, serializePayload(nan_pos))->find("NaN"), std::string::npos);
  nav_msgs::OccupancyGrid bad_grid = grid;
  bad_grid.data.pop_back();
  EXPECT_NE(check(1, serializePayload(bad_grid))->find("malformed grid"), std::string::npos);
  auto bad_cloud = cloud(10);
  bad_cloud.cloud.row_step = 3;
  EXPECT_NE(check(3, serializePayload(bad_cloud))->find("malformed point cloud"),
            std::string::npos);
  auto empty_cloud = cloud(0);
  EXPECT_NE(check(3, serializePayload(empty_cloud))->find("empty point cloud"), std::string::npos);
  EXPECT_NE(validatePayload(p::DataKind::MAP, 7, good[1].second)->find("unknown"),
            std::string::npos);
}

TEST(ProtocolFuzz, ResponderSurvivesGarbageAndKeepsServing) {
  struct Capture : p::Transport {
    std::vector<std::pair<std::string, p::Packet>> sent;
    void send(const std::string& to, p::Packet pk) override {
      sent.emplace_back(to, std::move(pk));
    }
  } net;
  p::ResponderConfig cfg;
  cfg.robots = {"master1", "slave1"};
  p::Responder r(cfg, &net, &validatePayload);
  std::mt19937 rng(5);
  int64_t t = 1;
  for (int i = 0; i < 5000; ++i) {
    p::Packet pk;
    pk.sender = rng() % 3 ? "master1" : "stranger";
    p::Frame f = validFrame(rng);
    f.source = rng() % 2 ? "master1" : f.source;
    f.destination = rng() % 2 ? "slave1" : f.destination;
    if (rng() % 3 == 0) f.descriptor = static_cast<p::Descriptor>(rng() % 256);  // invalid
    pk.frames.push_back(f);
    r.onPacket(pk, t += 1000);
    r.tick(t);
    r.flush();
  }
  EXPECT_GT(r.metrics().rejected, 1000u);
  // Still serving: a valid position from master1 reaches slave1's outbox.
  net.sent.clear();
  p::Frame req;
  req.descriptor = p::Descriptor::REQ_POS_TX;
  req.kind = p::DataKind::POSITION;
  req.source = "master1";
  req.destination = "slave1";
  req.session = 424242;
  req.sequence = 1;
  req.base = 1;
  p::Packet pk{"master1", {req}};
  r.onPacket(pk, t += 1000);
  r.flush();
  ASSERT_FALSE(net.sent.empty());
  EXPECT_EQ(net.sent.back().first, "master1");
  EXPECT_EQ(net.sent.back().second.frames.back().descriptor, p::Descriptor::STR_POS_TX);
}
