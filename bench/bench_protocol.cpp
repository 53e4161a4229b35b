// Protocol frame codec speed (thesis 5.2.2 header of Table 5.4).
#include <benchmark/benchmark.h>

#include "bench_main.h"
#include "coop_mapping/protocol/frame.h"

namespace p = coop_mapping::protocol;

static p::Frame positionFrame() {
  p::Frame f;
  f.descriptor = p::Descriptor::DATA;
  f.kind = p::DataKind::POSITION;
  f.id_type = static_cast<uint8_t>(p::PositionId::ACTUAL);
  f.source = "master1";
  f.destination = "slave1";
  f.sequence = 42;
  f.payload.assign(24, 7);  // a Pose2D
  return f;
}

static void protocol_encode_position_us(benchmark::State& state) {
  const p::Frame f = positionFrame();
  for (auto _ : state) benchmark::DoNotOptimize(p::encode(f));
}
BENCHMARK(protocol_encode_position_us);

static void protocol_decode_position_us(benchmark::State& state) {
  const auto bytes = p::encode(positionFrame());
  std::string err;
  for (auto _ : state) benchmark::DoNotOptimize(p::decode(bytes, &err));
}
BENCHMARK(protocol_decode_position_us);

static void protocol_decode_1mb_chunk_ms(benchmark::State& state) {
  p::Frame f = positionFrame();
  f.kind = p::DataKind::MAP;
  f.id_type = static_cast<uint8_t>(p::MapId::RANGE_IMAGE);
  f.payload.assign(1u << 20, 3);
  const auto bytes = p::encode(f);
  std::string err;
  for (auto _ : state) benchmark::DoNotOptimize(p::decode(bytes, &err));
  state.counters["protocol_decode_mb_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(protocol_decode_1mb_chunk_ms);

// ---- Responder core and payload path (ROS-free core, ROS serialization of the payload) ----
#include <sensor_msgs/point_cloud2_iterator.h>

#include "coop_mapping/ScanResult.h"
#include "coop_mapping/protocol/edge_map.h"
#include "coop_mapping/protocol/endpoint.h"
#include "coop_mapping/protocol/responder.h"
#include "coop_mapping/ros/coordinator_conversions.h"

namespace {
coop_mapping::ScanResult scan48k() {
  coop_mapping::ScanResult s;
  s.scan_pose.orientation.w = 1.0;
  sensor_msgs::PointCloud2Modifier mod(s.cloud);
  mod.setPointCloud2Fields(
      4, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
      sensor_msgs::PointField::FLOAT32, "intensity", 1, sensor_msgs::PointField::FLOAT32);
  mod.resize(48000);
  return s;
}

/// In-memory transport: packets are queued and handed to their hop by pump().
struct Loop : p::Transport {
  std::vector<std::pair<std::string, p::Packet>> q;
  void send(const std::string& to, p::Packet pk) override { q.emplace_back(to, std::move(pk)); }
};
}  // namespace

static void protocol_serialize_validate_cloud48k_ms(benchmark::State& state) {
  const auto s = scan48k();
  for (auto _ : state) {
    auto bytes = coop_mapping::serializePayload(s);
    benchmark::DoNotOptimize(coop_mapping::validatePayload(p::DataKind::MAP, 3, bytes));
  }
}
BENCHMARK(protocol_serialize_validate_cloud48k_ms)->Unit(benchmark::kMillisecond);

// The whole protocol (client -> responder -> client, every handshake) without any transport
// cost: the CPU ceiling of the core for positions.
static void protocol_core_positions(benchmark::State& state) {
  Loop net;
  p::ResponderConfig rc;
  rc.robots = {"master1", "slave1"};
  rc.queue_bound = 100000;
  p::Responder r(rc, &net);
  p::EndpointConfig ec;
  ec.self = "master1";
  ec.session = 1;
  p::Endpoint m(ec, &net);
  ec.self = "slave1";
  ec.session = 2;
  p::Endpoint s(ec, &net);
  uint64_t got = 0;
  s.onDeliver([&](const p::Message&) { ++got; });
  int64_t t = 1;
  auto pump = [&] {
    while (!net.q.empty()) {
      auto batch = std::move(net.q);
      net.q.clear();
      for (auto& [to, pk] : batch) {
        if (to == "team1") r.onPacket(pk, t), r.flush();
        if (to == "master1") m.onPacket(pk, t), m.flush();
        if (to == "slave1") s.onPacket(pk, t), s.flush();
      }
    }
  };
  for (int i = 0; i < 3; ++i)
    r.tick(t), r.flush(), m.tick(t), m.flush(), s.tick(t), s.flush(), pump();
  const std::vector<uint8_t> payload(60, 1);
  for (auto _ : state) {
    for (int i = 0; i < 200; ++i) m.send("slave1", p::DataKind::POSITION, 0, payload, t, nullptr);
    m.flush();
    pump();
    t += 1000;
  }
  state.counters["protocol_core_pos_msgs_per_s"] =
      benchmark::Counter(static_cast<double>(got), benchmark::Counter::kIsRate);
}
BENCHMARK(protocol_core_positions)->Unit(benchmark::kMillisecond);

// Edge map (5.2.1) of a 20 x 20 m lab at 0.05 m from its centre: extraction time and the size
// of the edge map relative to the occupancy grid.
static p::GridMap lab() {
  p::GridMap g;
  g.width = g.height = 400;
  g.resolution = 0.05;
  g.cells.assign(400 * 400, 0);
  for (int y = 0; y < 400; ++y) {
    for (int x = 0; x < 400; ++x) {
      const bool wall = x < 2 || y < 2 || x > 397 || y > 397 ||
                        (x == 200 && (y < 150 || y > 180)) || (y == 100 && x > 250 && x < 350) ||
                        ((x - 120) * (x - 120) + (y - 300) * (y - 300) < 100);
      if (wall) g.at(x, y) = 100;
    }
  }
  return g;
}

static void protocol_edge_map_extract_ms(benchmark::State& state) {
  const p::GridMap g = lab();
  p::EdgeMapData e;
  for (auto _ : state) e = p::extractEdgeMap(g, 9.0, 9.0, 0.0);
  coop_bench::addFigure("edge_map_size_ratio",
                        static_cast<double>(p::edgeMapWireBytes(e)) / p::gridWireBytes(g));
  coop_bench::addFigure("edge_map_bytes", static_cast<double>(p::edgeMapWireBytes(e)));
  coop_bench::addFigure("edge_map_grid_bytes", static_cast<double>(p::gridWireBytes(g)));
}
BENCHMARK(protocol_edge_map_extract_ms)->Unit(benchmark::kMillisecond);

static void protocol_edge_map_reconstruct_ms(benchmark::State& state) {
  const p::GridMap g = lab();
  const p::EdgeMapData e = p::extractEdgeMap(g, 9.0, 9.0, 0.0);
  p::GridMap r = g;
  for (auto _ : state) {
    std::fill(r.cells.begin(), r.cells.end(), -1);
    benchmark::DoNotOptimize(p::reconstructEdgeMap(e, &r));
  }
}
BENCHMARK(protocol_edge_map_reconstruct_ms)->Unit(benchmark::kMillisecond);
