#include "coop_mapping/protocol/frame.h"

#include <array>
#include <cstring>

namespace coop_mapping {
namespace protocol {
namespace {

constexpr uint8_t kMagic0 = 'C';
constexpr uint8_t kMagic1 = 'M';
constexpr uint8_t kVersion = 2;  // 2: session + base after sequence

class Writer {
 public:
  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) { raw(&v, 2); }
  void u32(uint32_t v) { raw(&v, 4); }
  void u64(uint64_t v) { raw(&v, 8); }
  void str16(const std::string& s) {
    u16(static_cast<uint16_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
  }
  void bytes32(const std::vector<uint8_t>& b) {
    u32(static_cast<uint32_t>(b.size()));
    out_.insert(out_.end(), b.begin(), b.end());
  }
  std::vector<uint8_t>& out() { return out_; }

 private:
  // Little-endian on every host we build for (x86_64, aarch64).
  void raw(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    out_.insert(out_.end(), b, b + n);
  }
  std::vector<uint8_t> out_;
};

class Reader {
 public:
  Reader(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  bool u8(uint8_t* v) { return raw(v, 1); }
  bool u16(uint16_t* v) { return raw(v, 2); }
  bool u32(uint32_t* v) { return raw(v, 4); }
  bool u64(uint64_t* v) { return raw(v, 8); }
  bool str16(std::string* s, size_t max) {
    uint16_t len = 0;
    if (!u16(&len) || len > max || len > n_ - pos_) return false;
    s->assign(reinterpret_cast<const char*>(d_ + pos_), len);
    pos_ += len;
    return true;
  }
  bool bytes32(std::vector<uint8_t>* b, size_t max) {
    uint32_t len = 0;
    if (!u32(&len) || len > max || len > n_ - pos_) return false;
    b->assign(d_ + pos_, d_ + pos_ + len);
    pos_ += len;
    return true;
  }
  size_t pos() const { return pos_; }

 private:
  bool raw(void* v, size_t k) {
    if (k > n_ - pos_) return false;
    std::memcpy(v, d_ + pos_, k);
    pos_ += k;
    return true;
  }
  const uint8_t* d_;
  size_t n_;
  size_t pos_ = 0;
};

std::array<uint32_t, 256> makeCrcTable() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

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

uint32_t crc32(const uint8_t* data, size_t size) {
  static const std::array<uint32_t, 256> table = makeCrcTable();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = table[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::vector<uint8_t> encode(const Frame& f) {
  Writer w;
  w.u8(kMagic0);
  w.u8(kMagic1);
  w.u8(kVersion);
  w.u8(static_cast<uint8_t>(f.descriptor));
  w.u8(static_cast<uint8_t>(f.kind));
  w.u8(f.id_type);
  w.str16(f.source);
  w.str16(f.destination);
  w.u64(f.sequence);
  w.u64(f.session);
  w.u64(f.base);
  w.u64(static_cast<uint64_t>(f.stamp_ns));
  w.u32(f.chunk_index);
  w.u32(f.chunk_count);
  w.bytes32(f.payload);
  w.str16(f.error);
  const uint32_t crc = crc32(w.out().data(), w.out().size());
  w.u32(crc);
  return std::move(w.out());
}

std::optional<Frame> decode(const std::vector<uint8_t>& bytes, std::string* error) {
  return decode(bytes.data(), bytes.size(), error);
}

std::optional<Frame> decode(const uint8_t* data, size_t size, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<Frame> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (data == nullptr || size < 4 + 4)
    return fail("frame too short (" + std::to_string(size) + " bytes)");
  uint32_t crc_stored = 0;
  std::memcpy(&crc_stored, data + size - 4, 4);
  if (crc32(data, size - 4) != crc_stored) return fail("checksum mismatch (corrupted frame)");
  Reader r(data, size - 4);
  uint8_t m0 = 0, m1 = 0, ver = 0, desc = 0, kind = 0, id = 0;
  if (!r.u8(&m0) || !r.u8(&m1) || m0 != kMagic0 || m1 != kMagic1) return fail("bad magic");
  if (!r.u8(&ver) || ver != kVersion) return fail("unsupported version " + std::to_string(ver));
  if (!r.u8(&desc)) return fail("truncated header");
  if (!isKnownDescriptor(desc))
    return fail("unknown descriptor " + std::to_string(desc) + " (Table 5.3)");
  if (!r.u8(&kind) || !r.u8(&id)) return fail("truncated header");
  if (kind > 2) return fail("unknown data kind " + std::to_string(kind));
  Frame f;
  f.descriptor = static_cast<Descriptor>(desc);
  f.kind = static_cast<DataKind>(kind);
  f.id_type = id;
  uint64_t stamp = 0;
  if (!r.str16(&f.source, kMaxNameLength)) return fail("bad source field");
  if (!r.str16(&f.destination, kMaxNameLength)) return fail("bad destination field");
  if (!r.u64(&f.sequence) || !r.u64(&f.session) || !r.u64(&f.base) || !r.u64(&stamp)) {
    return fail("truncated header");
  }
  f.stamp_ns = static_cast<int64_t>(stamp);
  if (!r.u32(&f.chunk_index) || !r.u32(&f.chunk_count)) return fail("truncated header");
  if (!r.bytes32(&f.payload, kMaxPayloadBytes)) return fail("bad payload length");
  if (!r.str16(&f.error, kMaxErrorLength)) return fail("bad error field");
  if (r.pos() != size - 4) return fail("trailing bytes after frame");
  if (auto why = validate(f)) return fail(*why);
  return f;
}

}  // namespace protocol
}  // namespace coop_mapping
