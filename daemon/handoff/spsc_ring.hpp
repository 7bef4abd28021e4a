#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "daemon/handoff/cache_line.hpp"

// A fixed-capacity ring between exactly one producer thread and one consumer thread, for records and log
// messages. The storage is allocated once, at construction; try_push and try_pop never allocate, never
// block and never wait for the other side. When the ring is full the record is dropped and counted: a
// slow consumer (the recorder on a full disk) never holds up the real-time producer.
namespace cellguard::handoff {

template <class T>
class SpscRing {
  static_assert(std::is_default_constructible_v<T>, "SpscRing<T> keeps default-constructed slots");
  static_assert(std::is_nothrow_copy_assignable_v<T>, "SpscRing<T> copies elements into and out of slots");

 public:
  // capacity: a power of two >= 2 (so that an index maps to its slot with a mask). Throws
  // std::invalid_argument otherwise; construction happens at start-up, off the real-time path.
  explicit SpscRing(std::size_t capacity)
      : capacity_(checked_capacity(capacity)), mask_(capacity - 1), slots_(std::make_unique<T[]>(capacity)) {}
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }

  // Producer only. False (and one more drop counted) when the ring is full.
  bool try_push(const T& value) noexcept {
    return try_push_with([&value](T& slot) noexcept { slot = value; });
  }

  // Producer only. Lets the producer write a large record straight into its slot instead of building it
  // elsewhere and copying: fill(T&) is called on the free slot (which holds whatever it held before).
  template <class Fill>
  bool try_push_with(Fill&& fill) noexcept {
    static_assert(std::is_nothrow_invocable_v<Fill, T&>, "the fill function must be noexcept");
    const std::uint64_t tail = producer_.tail.load(std::memory_order_relaxed);
    if (tail - producer_.cached_head >= capacity_) {
      // Looks full from the last known head: refresh it (acquire: the consumer is done with the slots it
      // released before publishing that head).
      producer_.cached_head = consumer_.head.load(std::memory_order_acquire);
      if (tail - producer_.cached_head >= capacity_) {
        producer_.dropped.store(producer_.dropped.load(std::memory_order_relaxed) + 1,
                                std::memory_order_relaxed);
        return false;
      }
    }
    fill(slots_[tail & mask_]);
    // Release: the slot's contents are visible to the consumer before the new tail is.
    producer_.tail.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer only. False when the ring is empty.
  bool try_pop(T& out) noexcept {
    const std::uint64_t head = consumer_.head.load(std::memory_order_relaxed);
    if (head == consumer_.cached_tail) {
      // Acquire: pairs with the producer's release of the tail, so the slot's contents are visible.
      consumer_.cached_tail = producer_.tail.load(std::memory_order_acquire);
      if (head == consumer_.cached_tail) return false;
    }
    out = slots_[head & mask_];
    // Release: the copy out of the slot is complete before the producer may reuse it.
    consumer_.head.store(head + 1, std::memory_order_release);
    return true;
  }

  // Either side, or a third thread, as a statistic: exact only on the side that owns the counter.
  [[nodiscard]] std::uint64_t pushed() const noexcept {
    return producer_.tail.load(std::memory_order_acquire);
  }
  [[nodiscard]] std::uint64_t popped() const noexcept {
    return consumer_.head.load(std::memory_order_acquire);
  }
  [[nodiscard]] std::uint64_t dropped() const noexcept {
    return producer_.dropped.load(std::memory_order_relaxed);
  }
  // Occupancy; a snapshot that may be stale by the time it is used.
  [[nodiscard]] std::size_t size() const noexcept {
    const std::uint64_t head = consumer_.head.load(std::memory_order_acquire);
    const std::uint64_t tail = producer_.tail.load(std::memory_order_acquire);
    return tail >= head ? static_cast<std::size_t>(tail - head) : 0;
  }
  [[nodiscard]] bool empty() const noexcept { return size() == 0; }

 private:
  static std::size_t checked_capacity(std::size_t capacity) {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0) {
      throw std::invalid_argument("SpscRing capacity must be a power of two >= 2, not " +
                                  std::to_string(capacity));
    }
    return capacity;
  }

  // The indices count every push and pop since construction (64 bits do not wrap in practice);
  // tail - head is the occupancy. Each side keeps its own index and a cached copy of the other side's
  // on its own cache line, so the common case touches no line the other thread writes.
  struct alignas(kCacheLine) ProducerSide {
    std::atomic<std::uint64_t> tail{0};
    std::uint64_t cached_head = 0;
    // Written by the producer only (load + store, no read-modify-write needed); relaxed because it is
    // a statistic that orders nothing.
    std::atomic<std::uint64_t> dropped{0};
  };
  struct alignas(kCacheLine) ConsumerSide {
    std::atomic<std::uint64_t> head{0};
    std::uint64_t cached_tail = 0;
  };

  const std::size_t capacity_;
  const std::size_t mask_;
  std::unique_ptr<T[]> slots_;
  ProducerSide producer_;
  ConsumerSide consumer_;
};

}  // namespace cellguard::handoff
