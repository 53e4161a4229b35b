// Table 5.3/5.1/5.2/5.4: every descriptor and ID survives encode/decode; the header rejects
// unknown descriptors and IDs with an error that names them.
#include <gtest/gtest.h>

#include <random>

#include "coop_mapping/protocol/frame.h"

namespace p = coop_mapping::protocol;

namespace {
p::Frame sample(p::Descriptor d, p::DataKind k, uint8_t id) {
  p::Frame f;
  f.descriptor = d;
  f.kind = k;
  f.id_type = id;
  f.source = "master1";
  f.destination = "slave2";
  f.sequence = 0x0123456789ABCDEFull;
  f.stamp_ns = 1700000000123456789LL;
  f.chunk_index = 2;
  f.chunk_count = 5;
  f.payload = {1, 2, 3, 0, 255, 7};
  if (d == p::Descriptor::ERROR) f.error = "queue full";
  return f;
}

p::DataKind kindFor(p::Descriptor d, bool map) {
  switch (d) {
    case p::Descriptor::REQ_POS_TX:
    case p::Descriptor::STR_POS_TX:
      return p::DataKind::POSITION;
    case p::Descriptor::REQ_MAP_TX:
    case p::Descriptor::STR_MAP_TX:
    case p::Descriptor::COMP_MAP_TX:
      return p::DataKind::MAP;
    default:
      return map ? p::DataKind::MAP : p::DataKind::POSITION;
  }
}
}  // namespace

TEST(ProtocolFrame, RoundTripEveryDescriptorAndId) {
  int checked = 0;
  for (uint8_t d = 1; d <= 10; ++d) {
    for (bool map : {false, true}) {
      const auto desc = static_cast<p::Descriptor>(d);
      const auto kind = kindFor(desc, map);
      for (uint8_t id = 0; id <= 3; ++id) {
        p::Frame f = sample(desc, kind, id);
        ASSERT_FALSE(p::validate(f).has_value()) << *p::validate(f);
        std::string err;
        auto back = p::decode(p::encode(f), &err);
        ASSERT_TRUE(back.has_value()) << p::descriptorName(d) << " " << err;
        EXPECT_TRUE(*back == f) << p::descriptorName(d);
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 10 * 2 * 4);
}

TEST(ProtocolFrame, NamesFollowTheTables) {
  EXPECT_EQ(p::descriptorName(1), "REQ_POS_TX");
  EXPECT_EQ(p::descriptorName(5), "COMP_MAP_TX");
  EXPECT_EQ(p::descriptorName(8), "R_VERIFY");
  EXPECT_EQ(p::idTypeName(p::DataKind::MAP, 0), "EDGE_MAP");
  EXPECT_EQ(p::idTypeName(p::DataKind::MAP, 3), "RANGE_IMAGE");
  EXPECT_EQ(p::idTypeName(p::DataKind::POSITION, 1), "MASTER_DESTINATION");
  EXPECT_EQ(p::idTypeName(p::DataKind::POSITION, 3), "SCANNING_POSITION");
}

TEST(ProtocolFrame, VerifyWithoutDataKind) {
  p::Frame f = sample(p::Descriptor::VERIFY, p::DataKind::NONE, 0);
  f.payload.clear();
  std::string err;
  auto back = p::decode(p::encode(f), &err);
  ASSERT_TRUE(back) << err;
  EXPECT_EQ(back->descriptor, p::Descriptor::VERIFY);
}

TEST(ProtocolFrame, RejectsUnknownDescriptor) {
  p::Frame f = sample(p::Descriptor::VERIFY, p::DataKind::POSITION, 0);
  for (uint8_t bad : {uint8_t(0), uint8_t(11), uint8_t(200)}) {
    f.descriptor = static_cast<p::Descriptor>(bad);
    auto why = p::validate(f);
    ASSERT_TRUE(why.has_value());
    EXPECT_NE(why->find("unknown descriptor " + std::to_string(bad)), std::string::npos) << *why;
    std::string err;
    EXPECT_FALSE(p::decode(p::encode(f), &err).has_value());
    EXPECT_NE(err.find("unknown descriptor"), std::string::npos) << err;
  }
}

TEST(ProtocolFrame, RejectsUnknownIds) {
  p::Frame f = sample(p::Descriptor::REQ_MAP_TX, p::DataKind::MAP, 4);
  std::string err;
  EXPECT_FALSE(p::decode(p::encode(f), &err));
  EXPECT_NE(err.find("unknown map ID 4"), std::string::npos) << err;
  f = sample(p::Descriptor::REQ_POS_TX, p::DataKind::POSITION, 9);
  EXPECT_FALSE(p::decode(p::encode(f), &err));
  EXPECT_NE(err.find("unknown position ID 9"), std::string::npos) << err;
  // A position request that claims to carry a map is inconsistent.
  f = sample(p::Descriptor::REQ_POS_TX, p::DataKind::MAP, 1);
  auto why = p::validate(f);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("REQ_POS_TX"), std::string::npos);
}

TEST(ProtocolFrame, RejectsBadAddressesAndChunks) {
  p::Frame f = sample(p::Descriptor::DATA, p::DataKind::MAP, 1);
  f.destination = "";
  EXPECT_NE(p::validate(f)->find("destination"), std::string::npos);
  f.destination = "bad name!";
  EXPECT_NE(p::validate(f)->find("destination"), std::string::npos);
  f.destination = "slave1";
  f.chunk_index = 5;
  EXPECT_NE(p::validate(f)->find("chunk index"), std::string::npos);
}

TEST(ProtocolFrame, CorruptionIsDetected) {
  const auto bytes = p::encode(sample(p::Descriptor::DATA, p::DataKind::POSITION, 0));
  std::mt19937 rng(42);
  for (int i = 0; i < 2000; ++i) {
    auto b = bytes;
    b[rng() % b.size()] ^= static_cast<uint8_t>(1u + rng() % 255u);
    std::string err;
    EXPECT_FALSE(p::decode(b, &err).has_value());
    EXPECT_FALSE(err.empty());
  }
  std::string err;
  EXPECT_FALSE(p::decode(nullptr, 0, &err));
  EXPECT_NE(err.find("too short"), std::string::npos);
}
