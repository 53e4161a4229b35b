#include "coop_mapping/ros/coordinator_conversions.h"

#include <nav_msgs/OccupancyGrid.h>

#include <boost/make_shared.hpp>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "coop_mapping/EdgeMap.h"
#include "coop_mapping/FeatureMap.h"
#include "coop_mapping/Position.h"
#include "coop_mapping/ScanResult.h"

namespace coop_mapping {
namespace p = protocol;

p::Frame fromMsg(const ProtocolMessage& m) {
  p::Frame f;
  f.descriptor = static_cast<p::Descriptor>(m.descriptor);
  f.kind = static_cast<p::DataKind>(m.data_kind);
  f.id_type = m.id_type;
  f.source = m.source;
  f.destination = m.destination;
  f.sequence = m.sequence;
  f.session = m.session;
  f.base = m.base_sequence;
  f.stamp_ns = static_cast<int64_t>(m.stamp.toNSec());
  f.chunk_index = m.chunk_index;
  f.chunk_count = m.chunk_count;
  f.payload = m.payload;
  f.error = m.error;
  return f;
}

ProtocolMessage toMsg(const p::Frame& f) {
  ProtocolMessage m;
  m.descriptor = static_cast<uint8_t>(f.descriptor);
  m.data_kind = static_cast<uint8_t>(f.kind);
  m.id_type = f.id_type;
  m.source = f.source;
  m.destination = f.destination;
  m.sequence = f.sequence;
  m.session = f.session;
  m.base_sequence = f.base;
  if (f.stamp_ns > 0) m.stamp.fromNSec(static_cast<uint64_t>(f.stamp_ns));
  m.chunk_index = f.chunk_index;
  m.chunk_count = f.chunk_count;
  m.payload = f.payload;
  m.error = f.error;
  return m;
}

p::Packet fromMsg(ProtocolPacket&& pk) {
  p::Packet out;
  out.sender = std::move(pk.sender);
  out.frames.reserve(pk.messages.size());
  for (auto& m : pk.messages) {
    std::vector<uint8_t> payload;
    payload.swap(m.payload);
    out.frames.push_back(fromMsg(m));
    out.frames.back().payload = std::move(payload);
  }
  return out;
}

ProtocolPacket toMsg(p::Packet&& pk) {
  ProtocolPacket out;
  out.sender = std::move(pk.sender);
  out.messages.reserve(pk.frames.size());
  for (auto& f : pk.frames) {
    std::vector<uint8_t> payload;
    payload.swap(f.payload);
    out.messages.push_back(toMsg(f));
    out.messages.back().payload = std::move(payload);
  }
  return out;
}

p::Packet fromMsg(const ProtocolPacket& pk) {
  p::Packet out;
  out.sender = pk.sender;
  out.frames.reserve(pk.messages.size());
  for (const auto& m : pk.messages) out.frames.push_back(fromMsg(m));
  return out;
}

ProtocolPacket toMsg(const p::Packet& pk) {
  ProtocolPacket out;
  out.sender = pk.sender;
  out.messages.reserve(pk.frames.size());
  for (const auto& f : pk.frames) out.messages.push_back(toMsg(f));
  return out;
}

p::GridMap fromMsg(const nav_msgs::OccupancyGrid& g) {
  p::GridMap out;
  out.width = static_cast<int>(g.info.width);
  out.height = static_cast<int>(g.info.height);
  out.resolution = g.info.resolution;
  out.origin_x = g.info.origin.position.x;
  out.origin_y = g.info.origin.position.y;
  out.cells = g.data;
  return out;
}

p::EdgeMapData fromMsg(const EdgeMap& e) {
  p::EdgeMapData out;
  out.resolution = e.resolution;
  out.scan_x = e.scan_pose.x;
  out.scan_y = e.scan_pose.y;
  out.scan_theta = e.scan_pose.theta;
  out.sensor_range = e.sensor_range;
  for (const auto& q : e.obstacles) out.obstacles.push_back({q.x, q.y});
  for (const auto& q : e.free_ends) out.free_ends.push_back({q.x, q.y});
  return out;
}

EdgeMap toMsg(const p::EdgeMapData& e, const std_msgs::Header& header) {
  EdgeMap out;
  out.header = header;
  out.resolution = static_cast<float>(e.resolution);
  out.scan_pose.x = e.scan_x;
  out.scan_pose.y = e.scan_y;
  out.scan_pose.theta = e.scan_theta;
  out.sensor_range = static_cast<float>(e.sensor_range);
  auto pt = [](const p::Point2& q) {
    geometry_msgs::Point32 r;
    r.x = static_cast<float>(q.x);
    r.y = static_cast<float>(q.y);
    return r;
  };
  for (const auto& q : e.obstacles) out.obstacles.push_back(pt(q));
  for (const auto& q : e.free_ends) out.free_ends.push_back(pt(q));
  return out;
}

EdgeMap makeEdgeMap(const nav_msgs::OccupancyGrid& grid, const geometry_msgs::Pose2D& scan_pose,
                    double sensor_range) {
  p::EdgeMapOptions o;
  o.sensor_range = sensor_range;
  return toMsg(p::extractEdgeMap(fromMsg(grid), scan_pose.x, scan_pose.y, scan_pose.theta, o),
               grid.header);
}

size_t fuseEdgeMap(const EdgeMap& edges, nav_msgs::OccupancyGrid* grid) {
  if (!grid) return 0;
  p::GridMap g = fromMsg(*grid);
  const size_t n = p::reconstructEdgeMap(fromMsg(edges), &g);
  grid->data = std::move(g.cells);
  return n;
}

namespace {
bool finite(double v) { return std::isfinite(v); }

std::optional<std::string> checkPose2D(const geometry_msgs::Pose2D& p, const std::string& what) {
  if (!finite(p.x) || !finite(p.y) || !finite(p.theta)) return "NaN or infinite " + what;
  return std::nullopt;
}

std::optional<std::string> checkPose(const geometry_msgs::Pose& p, const std::string& what) {
  const auto& q = p.orientation;
  if (!finite(p.position.x) || !finite(p.position.y) || !finite(p.position.z) || !finite(q.x) ||
      !finite(q.y) || !finite(q.z) || !finite(q.w)) {
    return "NaN or infinite " + what;
  }
  const double n = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
  if (std::fabs(n - 1.0) > 1e-3) return what + " orientation is not a unit quaternion";
  return std::nullopt;
}

std::optional<std::string> checkCloud(const sensor_msgs::PointCloud2& c) {
  if (c.width == 0 || c.height == 0) return std::string("empty point cloud");
  if (c.point_step == 0) return std::string("malformed point cloud: point_step 0");
  const uint64_t row = static_cast<uint64_t>(c.width) * c.point_step;
  if (c.row_step < row)
    return "malformed point cloud: row_step " + std::to_string(c.row_step) +
           " < width*point_step " + std::to_string(row);
  const uint64_t need = static_cast<uint64_t>(c.row_step) * c.height;
  if (need != c.data.size()) {
    return "malformed point cloud: data has " + std::to_string(c.data.size()) + " bytes, " +
           std::to_string(need) + " expected (row_step*height)";
  }
  bool has[3] = {false, false, false};
  for (const auto& f : c.fields) {
    static const uint32_t kSize[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
    if (f.datatype < 1 || f.datatype > 8)
      return "malformed point cloud: field '" + f.name + "' has unknown datatype";
    const uint64_t end =
        f.offset + static_cast<uint64_t>(kSize[f.datatype]) * std::max<uint32_t>(f.count, 1);
    if (end > c.point_step)
      return "malformed point cloud: field '" + f.name + "' exceeds point_step";
    for (int i = 0; i < 3; ++i) {
      if (f.name == std::string(1, static_cast<char>('x' + i))) has[i] = true;
    }
  }
  if (!has[0] || !has[1] || !has[2]) return std::string("malformed point cloud: no x/y/z fields");
  return std::nullopt;
}

// ROS deserialization resizes a vector to the length read from the bytes before it checks
// that the bytes are there: a hostile 4-byte length could make it allocate gigabytes. This
// checker walks the wire layout given by the message definition (ros::message_traits, so it
// follows any change of the .msg files) and compares every length with the bytes left, so
// deserialization only ever sees well-formed input.
class LayoutChecker {
 public:
  LayoutChecker(const std::string& root, const std::string& definition) : root_(root) {
    std::istringstream in(definition);
    std::string line, current = root;
    while (std::getline(in, line)) {
      if (line.rfind("MSG: ", 0) == 0) {
        current = trim(line.substr(5));
        continue;
      }
      const auto hash = line.find('#');
      if (hash != std::string::npos) line = line.substr(0, hash);
      line = trim(line);
      if (line.empty() || line.find('=') != std::string::npos || line.rfind("===", 0) == 0)
        continue;
      std::istringstream ls(line);
      std::string type, name;
      if (!(ls >> type >> name)) continue;
      Field f;
      const auto br = type.find('[');
      if (br != std::string::npos) {
        const std::string n = type.substr(br + 1, type.size() - br - 2);
        f.count = n.empty() ? -1 : std::stoi(n);
        type = type.substr(0, br);
      }
      f.type = resolve(type, current);
      types_[current].push_back(f);
    }
  }
  bool check(const uint8_t* d, size_t n) const {
    size_t pos = 0;
    return walk(root_, d, n, &pos, 0) && pos == n;
  }

 private:
  struct Field {
    std::string type;
    int count = 0;  ///< 0 scalar, -1 variable-length array, N fixed array
  };
  static std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r");
    const auto e = s.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  }
  static size_t primitiveSize(const std::string& t) {
    static const std::map<std::string, size_t> k = {
        {"bool", 1},  {"int8", 1},   {"uint8", 1},   {"byte", 1},   {"char", 1},
        {"int16", 2}, {"uint16", 2}, {"int32", 4},   {"uint32", 4}, {"float32", 4},
        {"int64", 8}, {"uint64", 8}, {"float64", 8}, {"time", 8},   {"duration", 8}};
    auto it = k.find(t);
    return it == k.end() ? 0 : it->second;
  }
  static std::string resolve(const std::string& t, const std::string& current) {
    if (primitiveSize(t) || t == "string" || t.find('/') != std::string::npos) return t;
    if (t == "Header") return "std_msgs/Header";
    return current.substr(0, current.find('/')) + "/" + t;
  }
  size_t minSize(const std::string& t, int depth = 0) const {
    if (const size_t k = primitiveSize(t)) return k;
    if (t == "string" || depth > 16) return 4;
    auto it = types_.find(t);
    if (it == types_.end()) return 0;
    size_t m = 0;
    for (const Field& f : it->second) {
      m += f.count < 0 ? 4 : minSize(f.type, depth + 1) * static_cast<size_t>(std::max(f.count, 1));
    }
    return m;
  }
  bool walk(const std::string& t, const uint8_t* d, size_t n, size_t* pos, int depth) const {
    if (depth > 16) return false;
    if (const size_t k = primitiveSize(t)) {
      if (k > n - *pos) return false;
      *pos += k;
      return true;
    }
    if (t == "string") {
      uint32_t len = 0;
      if (!u32(d, n, pos, &len) || len > n - *pos) return false;
      *pos += len;
      return true;
    }
    auto it = types_.find(t);
    if (it == types_.end()) return false;  // unknown nested type: refuse
    for (const Field& f : it->second) {
      uint32_t count = 1;
      if (f.count < 0) {
        if (!u32(d, n, pos, &count)) return false;
        const size_t m = std::max<size_t>(minSize(f.type), 1);
        if (static_cast<uint64_t>(count) * m > n - *pos) return false;
      } else if (f.count > 0) {
        count = static_cast<uint32_t>(f.count);
      }
      if (const size_t k = primitiveSize(f.type)) {
        const uint64_t bytes = static_cast<uint64_t>(count) * k;
        if (bytes > n - *pos) return false;
        *pos += bytes;
        continue;
      }
      for (uint32_t i = 0; i < count; ++i) {
        if (!walk(f.type, d, n, pos, depth + 1)) return false;
      }
    }
    return true;
  }
  static bool u32(const uint8_t* d, size_t n, size_t* pos, uint32_t* v) {
    if (4 > n - *pos) return false;
    std::memcpy(v, d + *pos, 4);
    *pos += 4;
    return true;
  }
  std::string root_;
  std::map<std::string, std::vector<Field>> types_;
};

template <typename T>
bool wellFormedAs(const std::vector<uint8_t>& b) {
  static const LayoutChecker checker(ros::message_traits::DataType<T>::value(),
                                     ros::message_traits::Definition<T>::value());
  return checker.check(b.data(), b.size());
}

bool wellFormed(p::DataKind kind, uint8_t id, const std::vector<uint8_t>& b) {
  if (kind == p::DataKind::POSITION) return wellFormedAs<Position>(b);
  switch (static_cast<p::MapId>(id)) {
    case p::MapId::EDGE:
      return wellFormedAs<EdgeMap>(b);
    case p::MapId::OCCUPANCY_GRID:
      return wellFormedAs<nav_msgs::OccupancyGrid>(b);
    case p::MapId::FEATURE:
      return wellFormedAs<FeatureMap>(b);
    case p::MapId::RANGE_IMAGE:
      return wellFormedAs<ScanResult>(b);
  }
  return false;
}

template <typename T>
std::optional<std::string> parse(const std::vector<uint8_t>& payload, T* msg, const char* type) {
  std::string err;
  if (!deserializePayload(payload, msg, &err)) return std::string("not a ") + type + ": " + err;
  return std::nullopt;
}
}  // namespace

std::optional<std::string> checkMessage(const Position& pos) {
  if (auto e = checkPose2D(pos.pose, "pose")) return e;
  for (const auto& t : pos.tasks) {
    if (auto e = checkPose2D(t.place, "task place")) return e;
  }
  for (const auto& e : pos.events) {
    if (!finite(e.position.x) || !finite(e.position.y))
      return std::string("NaN strategy event position");
  }
  return std::nullopt;
}

std::optional<std::string> checkMessage(const EdgeMap& m) {
  if (!(m.resolution > 0.0f) || !std::isfinite(m.resolution))
    return std::string("edge map resolution must be > 0");
  if (auto e = checkPose2D(m.scan_pose, "scanning position")) return e;
  for (const auto* v : {&m.obstacles, &m.free_ends}) {
    for (const auto& q : *v) {
      if (!finite(q.x) || !finite(q.y) || !finite(q.z)) return std::string("NaN edge point");
    }
  }
  return std::nullopt;
}

std::optional<std::string> checkMessage(const nav_msgs::OccupancyGrid& g) {
  if (!(g.info.resolution > 0.0f) || !std::isfinite(g.info.resolution))
    return std::string("grid resolution must be > 0");
  const uint64_t n = static_cast<uint64_t>(g.info.width) * g.info.height;
  if (n != g.data.size()) {
    return "malformed grid: " + std::to_string(g.data.size()) + " cells for " +
           std::to_string(g.info.width) + "x" + std::to_string(g.info.height);
  }
  return checkPose(g.info.origin, "grid origin");
}

std::optional<std::string> checkMessage(const FeatureMap& m) {
  for (const auto& l : m.landmarks) {
    if (!finite(l.position.x) || !finite(l.position.y) || !finite(l.position.z))
      return "NaN landmark " + std::to_string(l.id);
    for (double c : l.covariance) {
      if (!finite(c)) return "NaN covariance of landmark " + std::to_string(l.id);
    }
  }
  return std::nullopt;
}

std::optional<std::string> checkMessage(const ScanResult& s) {
  if (auto e = checkPose(s.scan_pose, "scanning pose")) return e;
  return checkCloud(s.cloud);
}

namespace {
template <typename T>
std::optional<std::string> parseAndCheck(const std::vector<uint8_t>& payload, const char* type) {
  T msg;
  if (auto e = parse(payload, &msg, type)) return e;
  return checkMessage(msg);
}
}  // namespace

std::optional<std::string> validatePayload(p::DataKind kind, uint8_t id,
                                           const std::vector<uint8_t>& payload) {
  if ((kind == p::DataKind::POSITION || kind == p::DataKind::MAP) && p::isKnownIdType(kind, id) &&
      !wellFormed(kind, id, payload)) {
    return "malformed " + p::idTypeName(kind, id) + " payload (" + std::to_string(payload.size()) +
           " bytes do not match its message layout)";
  }
  if (kind == p::DataKind::POSITION) {
    if (!p::isKnownIdType(kind, id)) return "unknown position ID " + std::to_string(id);
    return parseAndCheck<Position>(payload, "coop_mapping/Position");
  }
  if (kind != p::DataKind::MAP || !p::isKnownIdType(kind, id)) {
    return "unknown data kind/ID " + std::to_string(static_cast<int>(kind)) + "/" +
           std::to_string(id);
  }
  switch (static_cast<p::MapId>(id)) {
    case p::MapId::EDGE:
      return parseAndCheck<EdgeMap>(payload, "coop_mapping/EdgeMap");
    case p::MapId::OCCUPANCY_GRID:
      return parseAndCheck<nav_msgs::OccupancyGrid>(payload, "nav_msgs/OccupancyGrid");
    case p::MapId::FEATURE:
      return parseAndCheck<FeatureMap>(payload, "coop_mapping/FeatureMap");
    case p::MapId::RANGE_IMAGE:
      return parseAndCheck<ScanResult>(payload, "coop_mapping/ScanResult");
  }
  return std::string("unknown map ID");
}

class DeferredCall::Callback : public ros::CallbackInterface {
 public:
  explicit Callback(DeferredCall* owner) : owner_(owner) {}
  CallResult call() override {
    owner_->pending_ = false;
    owner_->fn_();
    return Success;
  }

 private:
  DeferredCall* owner_;
};

DeferredCall::DeferredCall(ros::CallbackQueueInterface* queue, std::function<void()> fn)
    : queue_(queue), fn_(std::move(fn)) {}

DeferredCall::~DeferredCall() {
  // Waits for a running call and drops queued ones.
  if (queue_) queue_->removeByID(reinterpret_cast<uint64_t>(this));
}

void DeferredCall::request() {
  if (!queue_) {
    fn_();
    return;
  }
  if (pending_.exchange(true)) return;
  queue_->addCallback(boost::make_shared<Callback>(this), reinterpret_cast<uint64_t>(this));
}

int64_t steadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace coop_mapping
