// Encode + decode of the ORCA-style link samples (target: well under 2 us each).

#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>

#include "drivers/labcomm/labcomm.hpp"
#include "test_samples.hpp"

namespace cellguard::labcomm::test {
namespace {

template <class T>
void encode_decode(benchmark::State& bench, const T& value) {
  Encoder encoder;
  const auto tx = encoder.add<T>();
  Decoder decoder;
  const auto rx_sample = decoder.add<T>();
  std::array<std::uint8_t, max_packet_size<T>()> buffer{};
  Received rx;
  (void)decoder.read_datagram(std::span(buffer).first(encoder.write_version(buffer).size), rx);
  (void)decoder.read_datagram(std::span(buffer).first(encoder.write_sample_def(tx, buffer).size), rx);
  T out{};
  for (auto _ : bench) {
    const EncodeResult written = encoder.write(tx, value, buffer);
    benchmark::DoNotOptimize(buffer.data());
    const Error framed = decoder.read_datagram(std::span(buffer).first(written.size), rx);
    const Error decoded = decoder.decode(rx, rx_sample, out);
    if (framed != Error::ok || decoded != Error::ok) bench.SkipWithError("codec failed");
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
}

void BM_RobotStateEncodeDecode(benchmark::State& bench) {
  RobotState state;
  for (std::size_t j = 0; j < 6; ++j) state.q[j] = 0.1 * static_cast<double>(j);
  encode_decode(bench, state);
}
BENCHMARK(BM_RobotStateEncodeDecode);

void BM_JointCommandEncodeDecode(benchmark::State& bench) {
  JointCommand command;
  command.speed_scale = 1.0;
  encode_decode(bench, command);
}
BENCHMARK(BM_JointCommandEncodeDecode);

void BM_SessionEncodeDecode(benchmark::State& bench) {
  Session session;
  (void)session.text.assign("reject: unsupported protocol version");
  encode_decode(bench, session);
}
BENCHMARK(BM_SessionEncodeDecode);

}  // namespace
}  // namespace cellguard::labcomm::test

BENCHMARK_MAIN();
