// ROS-free core of the responder protocol (thesis 5.2.2): the message descriptors of
// Table 5.3, the map IDs of Table 5.1, the position IDs of Table 5.2 and the data-message
// header of Table 5.4 (ID type, destination address, data), extended with source, sequence
// number, session, stream base, stamp and chunking (codec version 2). A Frame encodes to a compact
// little-endian byte string with a CRC-32 trailer so any transport (ROS topic, socket, the test's
// fault injector) can carry it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace coop_mapping {
namespace protocol {

/// Table 5.3 descriptors (numbers as in the table), plus ERROR and DATA (ours).
enum class Descriptor : uint8_t {
  REQ_POS_TX = 1,
  REQ_MAP_TX = 2,
  STR_POS_TX = 3,
  STR_MAP_TX = 4,
  COMP_MAP_TX = 5,
  ACKNOWLEDGE = 6,
  VERIFY = 7,
  R_VERIFY = 8,
  ERROR = 9,  ///< reply to a rejected request (ours; the thesis has no error message)
  DATA = 10,  ///< the "data" of Fig. 5.5: a position or one map chunk
};

/// Which ID table a frame's id_type refers to.
enum class DataKind : uint8_t { NONE = 0, POSITION = 1, MAP = 2 };

/// Table 5.1 map IDs.
enum class MapId : uint8_t { EDGE = 0, OCCUPANCY_GRID = 1, FEATURE = 2, RANGE_IMAGE = 3 };

/// Table 5.2 position IDs.
enum class PositionId : uint8_t {
  ACTUAL = 0,              ///< actual position of the sender
  MASTER_DESTINATION = 1,  ///< destination of the master: the acknowledgement
  SLAVE_DESTINATION = 2,   ///< destination of a slave: the command
  SCANNING = 3,            ///< scanning position, with edge maps or range images
};

/// Limits enforced by validate() (bounded memory on hostile input).
constexpr size_t kMaxNameLength = 64;
constexpr size_t kMaxPayloadBytes = 4u << 20;  ///< one chunk; large maps are chunked
constexpr size_t kMaxErrorLength = 512;
constexpr uint32_t kMaxChunks = 4096;

/// One protocol message: Table 5.4 header + payload.
struct Frame {
  Descriptor descriptor = Descriptor::VERIFY;
  DataKind kind = DataKind::NONE;
  uint8_t id_type = 0;  ///< MapId or PositionId, by kind
  std::string source;
  std::string destination;
  uint64_t sequence = 0;
  /// Incarnation of the source (random at start): a restarted robot opens fresh streams.
  uint64_t session = 0;
  /// Lowest sequence of stream (source, destination, session) the hop sender may still send;
  /// the receiver skips gaps below it (messages refused or given up upstream).
  uint64_t base = 0;
  int64_t stamp_ns = 0;
  uint32_t chunk_index = 0;
  uint32_t chunk_count = 1;
  std::vector<uint8_t> payload;
  std::string error;

  bool operator==(const Frame& o) const;
};

/// @brief Name of a descriptor as in Table 5.3 ("REQ_POS_TX", ...); "UNKNOWN(n)" otherwise.
std::string descriptorName(uint8_t descriptor);
/// @brief Name of a map ID (Table 5.1) or position ID (Table 5.2) for kind.
std::string idTypeName(DataKind kind, uint8_t id_type);

/// @brief True when the number is one of Table 5.3's descriptors (or ERROR/DATA).
bool isKnownDescriptor(uint8_t descriptor);
/// @brief True when id_type is a valid ID of Table 5.1 (MAP) or 5.2 (POSITION).
bool isKnownIdType(DataKind kind, uint8_t id_type);

/// @brief Checks a frame's header fields; returns an error naming the field, or nullopt.
std::optional<std::string> validate(const Frame& frame);

/// @brief Serializes a frame (header of Table 5.4 + payload + CRC-32).
std::vector<uint8_t> encode(const Frame& frame);

/// @brief Parses and validates bytes; on failure returns nullopt and a clear *error.
std::optional<Frame> decode(const std::vector<uint8_t>& bytes, std::string* error);
std::optional<Frame> decode(const uint8_t* data, size_t size, std::string* error);

/// @brief CRC-32 (IEEE 802.3, reflected) of a byte range.
uint32_t crc32(const uint8_t* data, size_t size);

}  // namespace protocol
}  // namespace coop_mapping
