#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "daemon/handoff/cache_line.hpp"

// A single-writer latest-value buffer: the writer overwrites, readers copy the newest complete value.
// The writer never waits (wait-free: a fixed number of stores); a reader retries while a write is in
// progress. Every publish carries a sequence number (1, 2, ...) and the writer's timestamp, so the
// consumer tells a fresh value from one it has already seen, and a stale one by its age.
namespace cellguard::handoff {

// Types whose value is exactly their bytes may travel through a LatestValue. That is every trivially
// copyable type; a type that is not (fixed-size Eigen matrices have user-provided copy constructors, but
// hold their coefficients inline and no pointers) may opt in by specialising this trait.
template <class T>
struct bitwise_copyable : std::is_trivially_copyable<T> {};

template <class T>
struct Sample {
  T value{};
  std::uint64_t sequence = 0;     // 0: nothing published yet; otherwise the publish count (1, 2, ...)
  std::int64_t timestamp_ns = 0;  // the timestamp given to publish()

  [[nodiscard]] bool valid() const noexcept { return sequence != 0; }
  [[nodiscard]] std::int64_t age_ns(std::int64_t now_ns) const noexcept { return now_ns - timestamp_ns; }
};

// Retries of a bounded read before the reader gives up; a write takes well under a microsecond, so
// running out of attempts means the writer was preempted in the middle of a publish.
inline constexpr int kDefaultReadAttempts = 64;

// Seqlock. The sequence counter is odd while a write is in progress; it advances by 2 per publish, so
// counter / 2 is the publish count. The payload lives in std::atomic words accessed with relaxed
// ordering (so concurrent reading and writing is not a data race in the C++ memory model) and is
// ordered by the fences below:
//
//   writer                                     reader
//   s = seq (relaxed; only this thread writes) s1 = seq.load(acquire)      -- odd: retry
//   seq.store(s + 1, relaxed)                  words.load(relaxed) ...
//   fence(release)                             fence(acquire)
//   words.store(relaxed) ...                   s2 = seq.load(relaxed)      -- s1 != s2: retry
//   seq.store(s + 2, release)
//
// - If s1 is even and was written by publish n, the acquire load synchronises with that release store:
//   every word of publish n is visible, and older words are not.
// - If any word loaded by the reader was stored by a later publish n+1, that store follows the writer's
//   release fence, and the reader's acquire fence follows the load: the fences synchronise, so the
//   writer's odd store (s + 1) happens before the reader's second load, which therefore sees a value
//   other than s1 and the copy is discarded.
// Hence an accepted copy holds exactly one publish. On x86-64 the fences cost nothing at run time (they
// only keep the compiler from reordering) and the relaxed word accesses are plain moves.
//
// Priority: a reader spinning on a writer that is preempted mid-write, on the same CPU and at lower
// priority, would spin forever. Real-time readers therefore use try_read() with bounded attempts and
// treat a failure like "no new value" (the consumer's staleness check then fails safe); read() is for
// readers the writer cannot be starved by (the writer has the higher priority or its own CPU).
template <class T>
class LatestValue {
  static_assert(bitwise_copyable<T>::value, "LatestValue<T> copies T as bytes (see bitwise_copyable)");
  static_assert(std::is_default_constructible_v<T>, "LatestValue<T> needs a default-constructible T");

 public:
  LatestValue() noexcept {
    for (auto& word : words_) word.store(0, std::memory_order_relaxed);
  }
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  // Writer only (one thread). Wait-free.
  void publish(const T& value, std::int64_t timestamp_ns) noexcept {
    std::array<std::uint64_t, kWords> buffer;  // only the padding of a partial last word needs clearing
    if constexpr (sizeof(T) % sizeof(std::uint64_t) != 0) buffer[kWords - 2] = 0;
    std::memcpy(static_cast<void*>(buffer.data()), static_cast<const void*>(&value), sizeof(T));
    buffer[kWords - 1] = static_cast<std::uint64_t>(timestamp_ns);

    const std::uint64_t s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buffer[i], std::memory_order_relaxed);
    sequence_.store(s + 2, std::memory_order_release);
  }

  // Any number of readers. Copies the newest complete publish into `out` and returns true, or returns
  // false (leaving `out` unchanged) when every attempt overlapped a write. Before the first publish it
  // succeeds with out.sequence == 0 and a default-constructed value.
  bool try_read(Sample<T>& out, int attempts = kDefaultReadAttempts) const noexcept {
    std::array<std::uint64_t, kWords> buffer;
    for (int attempt = 0; attempt < attempts; ++attempt) {
      const std::uint64_t s1 = sequence_.load(std::memory_order_acquire);
      if (s1 & 1U) continue;  // a write is in progress
      for (std::size_t i = 0; i < kWords; ++i) buffer[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sequence_.load(std::memory_order_relaxed) != s1) continue;  // overwritten while copying
      if (s1 == 0) {
        out = Sample<T>{};
        return true;
      }
      std::memcpy(static_cast<void*>(&out.value), static_cast<const void*>(buffer.data()), sizeof(T));
      out.sequence = s1 / 2;
      out.timestamp_ns = static_cast<std::int64_t>(buffer[kWords - 1]);
      return true;
    }
    return false;
  }

  // Retries until it succeeds: only for readers the writer cannot be starved by (see above).
  [[nodiscard]] Sample<T> read() const noexcept {
    Sample<T> out;
    while (!try_read(out)) {
    }
    return out;
  }

  // Completed publishes so far; a consumer compares it with the sequence it last used to learn whether
  // something new arrived without copying the value.
  [[nodiscard]] std::uint64_t sequence() const noexcept {
    return sequence_.load(std::memory_order_acquire) / 2;
  }

 private:
  // The value's bytes rounded up to whole words, then one word for the timestamp.
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t) + 1;

  alignas(kCacheLine) std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_;
};

}  // namespace cellguard::handoff
