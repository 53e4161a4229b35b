#include "coop_mapping/protocol/frame.h"

namespace coop_mapping {
namespace protocol {
namespace {

bool validName(const std::string& s) {
  if (s.size() > kMaxNameLength) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '/' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

bool Frame::operator==(const Frame& o) const {
  return descriptor == o.descriptor && kind == o.kind && id_type == o.id_type &&
         source == o.source && destination == o.destination && sequence == o.sequence &&
         session == o.session && base == o.base && stamp_ns == o.stamp_ns &&
         chunk_index == o.chunk_index && chunk_count == o.chunk_count && payload == o.payload &&
         error == o.error;
}

std::string descriptorName(uint8_t d) {
  switch (d) {
    case 1:
      return "REQ_POS_TX";
    case 2:
      return "REQ_MAP_TX";
    case 3:
      return "STR_POS_TX";
    case 4:
      return "STR_MAP_TX";
    case 5:
      return "COMP_MAP_TX";
    case 6:
      return "ACKNOWLEDGE";
    case 7:
      return "VERIFY";
    case 8:
      return "R_VERIFY";
    case 9:
      return "ERROR";
    case 10:
      return "DATA";
    default:
      return "UNKNOWN(" + std::to_string(d) + ")";
  }
}

std::string idTypeName(DataKind kind, uint8_t id) {
  if (kind == DataKind::MAP) {
    switch (id) {
      case 0:
        return "EDGE_MAP";
      case 1:
        return "OCCUPANCY_GRID";
      case 2:
        return "FEATURE_MAP";
      case 3:
        return "RANGE_IMAGE";
      default:
        break;
    }
  } else if (kind == DataKind::POSITION) {
    switch (id) {
      case 0:
        return "ACTUAL_POSITION";
      case 1:
        return "MASTER_DESTINATION";
      case 2:
        return "SLAVE_DESTINATION";
      case 3:
        return "SCANNING_POSITION";
      default:
        break;
    }
  } else if (id == 0) {
    return "NONE";
  }
  return "UNKNOWN(" + std::to_string(id) + ")";
}

bool isKnownDescriptor(uint8_t d) { return d >= 1 && d <= 10; }

bool isKnownIdType(DataKind kind, uint8_t id) {
  switch (kind) {
    case DataKind::NONE:
      return id == 0;
    case DataKind::POSITION:
      return id <= 3;
    case DataKind::MAP:
      return id <= 3;
  }
  return false;
}

std::optional<std::string> validate(const Frame& f) {
  const auto d = static_cast<uint8_t>(f.descriptor);
  if (!isKnownDescriptor(d)) return "unknown descriptor " + std::to_string(d) + " (Table 5.3)";
  const auto k = static_cast<uint8_t>(f.kind);
  if (k > 2) return "unknown data kind " + std::to_string(k);
  if (!isKnownIdType(f.kind, f.id_type)) {
    return std::string("unknown ") + (f.kind == DataKind::MAP ? "map ID " : "position ID ") +
           std::to_string(f.id_type) +
           (f.kind == DataKind::MAP ? " (Table 5.1: 0..3)" : " (Table 5.2: 0..3)");
  }
  // Position/map requests and data must say what they carry.
  const bool needs_kind =
      f.descriptor == Descriptor::REQ_POS_TX || f.descriptor == Descriptor::REQ_MAP_TX ||
      f.descriptor == Descriptor::STR_POS_TX || f.descriptor == Descriptor::STR_MAP_TX ||
      f.descriptor == Descriptor::COMP_MAP_TX || f.descriptor == Descriptor::DATA;
  if (needs_kind && f.kind == DataKind::NONE) {
    return descriptorName(d) + " needs a data kind (position or map)";
  }
  if ((f.descriptor == Descriptor::REQ_POS_TX || f.descriptor == Descriptor::STR_POS_TX) &&
      f.kind != DataKind::POSITION) {
    return descriptorName(d) + " must carry a position ID";
  }
  if ((f.descriptor == Descriptor::REQ_MAP_TX || f.descriptor == Descriptor::STR_MAP_TX ||
       f.descriptor == Descriptor::COMP_MAP_TX) &&
      f.kind != DataKind::MAP) {
    return descriptorName(d) + " must carry a map ID";
  }
  if (f.source.empty()) return "empty source address";
  if (!validName(f.source)) return "invalid source address '" + f.source.substr(0, 80) + "'";
  if (f.destination.empty()) return "empty destination address";
  if (!validName(f.destination)) {
    return "invalid destination address '" + f.destination.substr(0, 80) + "'";
  }
  if (f.payload.size() > kMaxPayloadBytes) {
    return "payload of " + std::to_string(f.payload.size()) + " bytes exceeds the limit of " +
           std::to_string(kMaxPayloadBytes);
  }
  if (f.chunk_count == 0 || f.chunk_count > kMaxChunks) {
    return "chunk count " + std::to_string(f.chunk_count) + " out of range 1.." +
           std::to_string(kMaxChunks);
  }
  if (f.chunk_index >= f.chunk_count) {
    return "chunk index " + std::to_string(f.chunk_index) + " >= chunk count " +
           std::to_string(f.chunk_count);
  }
  if (f.error.size() > kMaxErrorLength) return "error text too long";
  return std::nullopt;
}

}  // namespace protocol
}  // namespace coop_mapping
