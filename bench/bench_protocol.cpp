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
