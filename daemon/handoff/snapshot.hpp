#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "daemon/handoff/cache_line.hpp"

// An immutable configuration snapshot handed from the supervisor to one real-time reader, swapped at a
// cycle boundary. The supervisor builds each snapshot on the heap, owns it, and frees it only once the
// reader has moved past it; the reader never allocates, frees or waits.
//
//   supervisor (one thread)                     real-time reader (one thread), at a cycle boundary
//   publish(new snapshot, version v+1)          view = acquire():
//     entry = new Entry{value, v+1}               e = current.load(acquire)  -- sees a complete entry
//     retained.push_back(entry)                    in_use.store(e->version, release)
//     current.store(entry, release)                use *e until the next acquire()
//   collect():
//     u = in_use.load(acquire)
//     delete every retained entry with version < u
//
// Why nothing is freed while the reader may use it:
// - The reader uses the entry it acknowledged in `in_use` and, between loading `current` and storing
//   the acknowledgement, an entry at least as new as the previous acknowledgement (current only moves
//   forward). collect() frees only entries strictly older than the acknowledgement it reads, and that
//   acknowledgement only grows, so neither entry is freed.
// - The reader stops touching an old entry before it publishes a newer acknowledgement (release); the
//   supervisor reads the acknowledgement with acquire before deleting, so the reader's last reads of the
//   old entry happen before the delete.
// - The current entry is never freed (its version is >= any acknowledgement).
// Snapshots pile up only while the reader does not reach a cycle boundary; retained() tells how many.
namespace cellguard::handoff {

template <class T>
struct SnapshotView {
  const T* value = nullptr;   // nullptr: nothing published yet
  std::uint64_t version = 0;  // 1, 2, ... in publish order; 0 with value == nullptr

  [[nodiscard]] explicit operator bool() const noexcept { return value != nullptr; }
  const T& operator*() const noexcept { return *value; }
  const T* operator->() const noexcept { return value; }
};

template <class T>
class SnapshotExchange {
 public:
  SnapshotExchange() = default;
  SnapshotExchange(const SnapshotExchange&) = delete;
  SnapshotExchange& operator=(const SnapshotExchange&) = delete;
  // Only after the reader thread has stopped.
  ~SnapshotExchange() = default;

  // --- Supervisor side (one thread; allocates). ---

  // Makes `value` the snapshot the reader picks up at its next acquire(); returns its version. Frees the
  // snapshots the reader has moved past.
  std::uint64_t publish(T value) {
    const std::uint64_t version = next_version_++;
    auto entry = std::make_unique<Entry>(std::move(value), version);
    Entry* raw = entry.get();
    retained_.push_back(std::move(entry));
    current_.store(raw, std::memory_order_release);
    collect();
    return version;
  }

  // Frees every snapshot older than the one the reader acknowledged; returns how many were freed. Called
  // by publish() and, to release memory without a new publish, from the supervisor's housekeeping.
  std::size_t collect() {
    const std::uint64_t in_use = in_use_.value.load(std::memory_order_acquire);
    const std::size_t before = retained_.size();
    std::erase_if(retained_, [in_use](const std::unique_ptr<Entry>& e) { return e->version < in_use; });
    return before - retained_.size();
  }

  // Snapshots still held (the current one, the one the reader uses, and any in between).
  [[nodiscard]] std::size_t retained() const noexcept { return retained_.size(); }
  [[nodiscard]] std::uint64_t published_version() const noexcept { return next_version_ - 1; }

  // --- Either side: the version the reader last acknowledged (0: none yet). ---
  [[nodiscard]] std::uint64_t reader_version() const noexcept {
    return in_use_.value.load(std::memory_order_acquire);
  }

  // --- Reader side (one real-time thread): no allocation, no lock, no wait. ---

  // At a cycle boundary: the newest snapshot, valid until the next acquire() by this thread. It also tells
  // the supervisor that older snapshots are no longer used.
  SnapshotView<T> acquire() noexcept {
    const Entry* entry = current_.load(std::memory_order_acquire);
    if (entry == nullptr) return {};
    if (entry->version != acknowledged_) {
      in_use_.value.store(entry->version, std::memory_order_release);
      acknowledged_ = entry->version;
    }
    return {&entry->value, entry->version};
  }

 private:
  struct Entry {
    Entry(T v, std::uint64_t ver) : value(std::move(v)), version(ver) {}
    const T value;
    const std::uint64_t version;
  };

  // Written by the reader, read by the supervisor: its own cache line.
  struct alignas(kCacheLine) Acknowledgement {
    std::atomic<std::uint64_t> value{0};
  };

  std::atomic<const Entry*> current_{nullptr};
  Acknowledgement in_use_;
  std::uint64_t acknowledged_ = 0;  // reader's private copy, to skip redundant stores

  // Supervisor only.
  std::uint64_t next_version_ = 1;
  std::vector<std::unique_ptr<Entry>> retained_;
};

}  // namespace cellguard::handoff
