// Cost of the lock-free hand-offs against std::mutex-protected baselines doing the same copies, in the
// same process: single-threaded (the bare cost of the protocol) and with the other side running on the
// other core (the contended case of the daemon). Prints the ratios after the table.

#include <benchmark/benchmark.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "daemon/handoff/latest_value.hpp"
#include "daemon/handoff/spsc_ring.hpp"

namespace cellguard::handoff {
namespace {

// About the size of a sensor frame: 20 spots with distance and status.
struct Frame {
  std::array<double, 20> distances{};
  std::array<std::uint8_t, 20> kinds{};
  std::uint64_t id = 0;
};

// The baseline latest-value buffer: a mutex around the copy.
class MutexLatest {
 public:
  void publish(const Frame& frame, std::int64_t t) {
    std::lock_guard lock(mutex_);
    value_ = frame;
    timestamp_ = t;
    ++sequence_;
  }
  bool try_read(Sample<Frame>& out) {
    std::lock_guard lock(mutex_);
    out.value = value_;
    out.sequence = sequence_;
    out.timestamp_ns = timestamp_;
    return true;
  }

 private:
  std::mutex mutex_;
  Frame value_;
  std::uint64_t sequence_ = 0;
  std::int64_t timestamp_ = 0;
};

// The baseline ring: the same fixed ring, every operation under one mutex.
class MutexRing {
 public:
  explicit MutexRing(std::size_t capacity) : slots_(capacity), mask_(capacity - 1) {}
  bool try_push(const Frame& f) {
    std::lock_guard lock(mutex_);
    if (tail_ - head_ == slots_.size()) return false;
    slots_[tail_++ & mask_] = f;
    return true;
  }
  bool try_pop(Frame& f) {
    std::lock_guard lock(mutex_);
    if (tail_ == head_) return false;
    f = slots_[head_++ & mask_];
    return true;
  }

 private:
  std::mutex mutex_;
  std::vector<Frame> slots_;
  std::size_t mask_;
  std::uint64_t head_ = 0, tail_ = 0;
};

template <class Buffer>
void publish_read(benchmark::State& state) {
  Buffer buffer;
  Frame frame;
  Sample<Frame> sample;
  std::int64_t t = 0;
  for (auto _ : state) {
    frame.id = static_cast<std::uint64_t>(++t);
    buffer.publish(frame, t);
    buffer.try_read(sample);
    benchmark::DoNotOptimize(sample);
  }
}

// Publish cost while a reader on the other core copies as fast as it can.
template <class Buffer>
void publish_contended(benchmark::State& state) {
  Buffer buffer;
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    Sample<Frame> sample;
    while (!stop.load(std::memory_order_relaxed)) {
      buffer.try_read(sample);
      benchmark::DoNotOptimize(sample);
    }
  });
  Frame frame;
  std::int64_t t = 0;
  for (auto _ : state) {
    frame.id = static_cast<std::uint64_t>(++t);
    buffer.publish(frame, t);
  }
  stop = true;
  reader.join();
}

// Read cost while a writer on the other core publishes back to back: the seqlock's worst case (a reader
// retries whenever a publish overlaps its copy; the daemon's writers publish every few milliseconds).
// A failed bounded read is counted, as the real-time reader would treat it as "no new value".
template <class Buffer>
void read_contended(benchmark::State& state) {
  Buffer buffer;
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    Frame frame;
    std::int64_t t = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      frame.id = static_cast<std::uint64_t>(++t);
      buffer.publish(frame, t);
    }
  });
  Sample<Frame> sample;
  std::uint64_t failed = 0;
  for (auto _ : state) {
    if (!buffer.try_read(sample)) ++failed;
    benchmark::DoNotOptimize(sample);
  }
  stop = true;
  writer.join();
  state.counters["failed"] =
      benchmark::Counter(static_cast<double>(failed), benchmark::Counter::kAvgIterations);
}

template <class Ring>
void push_pop(benchmark::State& state) {
  Ring ring(1024);
  Frame frame, out;
  for (auto _ : state) {
    ring.try_push(frame);
    ring.try_pop(out);
    benchmark::DoNotOptimize(out);
  }
}

// Transfer through the ring to a consumer on the other core: the producer retries while the ring is
// full, so the time per iteration is the cost of moving one record across (throughput), and "full" is
// the share of pushes that found the ring full.
template <class Ring>
void transfer(benchmark::State& state) {
  Ring ring(1024);
  std::atomic<bool> stop{false};
  std::thread consumer([&] {
    Frame out;
    while (!stop.load(std::memory_order_relaxed)) {
      if (ring.try_pop(out)) benchmark::DoNotOptimize(out);
    }
  });
  Frame frame;
  std::uint64_t refused = 0;
  for (auto _ : state) {
    while (!ring.try_push(frame)) ++refused;
  }
  stop = true;
  consumer.join();
  state.counters["full"] =
      benchmark::Counter(static_cast<double>(refused), benchmark::Counter::kAvgIterations);
}

void BM_LatestValue_PublishRead(benchmark::State& s) { publish_read<LatestValue<Frame>>(s); }
void BM_Mutex_PublishRead(benchmark::State& s) { publish_read<MutexLatest>(s); }
void BM_LatestValue_PublishContended(benchmark::State& s) { publish_contended<LatestValue<Frame>>(s); }
void BM_Mutex_PublishContended(benchmark::State& s) { publish_contended<MutexLatest>(s); }
void BM_LatestValue_ReadContended(benchmark::State& s) { read_contended<LatestValue<Frame>>(s); }
void BM_Mutex_ReadContended(benchmark::State& s) { read_contended<MutexLatest>(s); }
void BM_SpscRing_PushPop(benchmark::State& s) { push_pop<SpscRing<Frame>>(s); }
void BM_MutexRing_PushPop(benchmark::State& s) { push_pop<MutexRing>(s); }
void BM_SpscRing_Transfer(benchmark::State& s) { transfer<SpscRing<Frame>>(s); }
void BM_MutexRing_Transfer(benchmark::State& s) { transfer<MutexRing>(s); }

BENCHMARK(BM_LatestValue_PublishRead);
BENCHMARK(BM_Mutex_PublishRead);
BENCHMARK(BM_LatestValue_PublishContended)->UseRealTime();
BENCHMARK(BM_Mutex_PublishContended)->UseRealTime();
BENCHMARK(BM_LatestValue_ReadContended)->UseRealTime();
BENCHMARK(BM_Mutex_ReadContended)->UseRealTime();
BENCHMARK(BM_SpscRing_PushPop);
BENCHMARK(BM_MutexRing_PushPop);
BENCHMARK(BM_SpscRing_Transfer)->UseRealTime();
BENCHMARK(BM_MutexRing_Transfer)->UseRealTime();

// Keeps each run's time per iteration (ns) for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Iteration && !run.error_occurred) {
        times_ns_[run.benchmark_name()] = run.GetAdjustedRealTime() * to_ns(run.time_unit);
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void print_ratios() const {
    const std::pair<const char*, const char*> pairs[] = {
        {"BM_Mutex_PublishRead", "BM_LatestValue_PublishRead"},
        {"BM_Mutex_PublishContended/real_time", "BM_LatestValue_PublishContended/real_time"},
        {"BM_Mutex_ReadContended/real_time", "BM_LatestValue_ReadContended/real_time"},
        {"BM_MutexRing_PushPop", "BM_SpscRing_PushPop"},
        {"BM_MutexRing_Transfer/real_time", "BM_SpscRing_Transfer/real_time"},
    };
    std::printf("\nmutex baseline / lock-free (above 1: the lock-free hand-off is faster)\n");
    for (const auto& [baseline, lock_free] : pairs) {
      const auto b = times_ns_.find(baseline);
      const auto l = times_ns_.find(lock_free);
      if (b == times_ns_.end() || l == times_ns_.end() || l->second <= 0.0) continue;
      std::printf("  %-40s %8.1f ns vs %8.1f ns  ratio %6.2f\n", lock_free, l->second, b->second,
                  b->second / l->second);
    }
  }

 private:
  static double to_ns(benchmark::TimeUnit unit) {
    switch (unit) {
      case benchmark::kNanosecond:
        return 1.0;
      case benchmark::kMicrosecond:
        return 1e3;
      case benchmark::kMillisecond:
        return 1e6;
      case benchmark::kSecond:
        return 1e9;
    }
    return 1.0;
  }
  std::map<std::string, double> times_ns_;
};

}  // namespace
}  // namespace cellguard::handoff

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  cellguard::handoff::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  benchmark::Shutdown();
  return 0;
}
