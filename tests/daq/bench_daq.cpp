// Per-scan cost of the Comedi source's read path (alignment, conversion, timestamps, lateness) without the
// system calls: the fake hands over 20-channel scans from memory.

#include <benchmark/benchmark.h>

#include "source_fixture.hpp"

namespace cellguard::daq::test {
namespace {

void read_scans(benchmark::State& state, std::size_t chunk_bytes) {
  SourceFixture f;
  f.fake->stream = true;
  f.fake->stream_chunk_bytes = chunk_bytes;
  if (f.source->start() != DaqError::ok) {
    state.SkipWithError("start failed");
    return;
  }
  Scan scan;
  for (auto _ : state) {
    if (f.source->read_scan(scan) != DaqError::ok) {
      state.SkipWithError("read_scan failed");
      break;
    }
    benchmark::DoNotOptimize(scan);
  }
}

void BM_ReadScanWholeScans(benchmark::State& state) { read_scans(state, 40); }
void BM_ReadScanPartialReads(benchmark::State& state) { read_scans(state, 37); }

BENCHMARK(BM_ReadScanWholeScans);
BENCHMARK(BM_ReadScanPartialReads);

}  // namespace
}  // namespace cellguard::daq::test

BENCHMARK_MAIN();
