#pragma once

// The delay line of the simulated controllers (FaultPlan delay, jitter and reordering): a fixed set of
// slots, each holding one datagram until its release time. Nothing allocates; a full line refuses the
// datagram (like a router dropping from a full queue). Due datagrams leave oldest release time first, so
// equal delays keep their order.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace cellguard::sim {

template <std::size_t Slots, std::size_t Bytes>
class DelayLine {
 public:
  // Copies `bytes` (at most Bytes of them) to leave at `release_us`. False if every slot is taken.
  bool push(std::span<const std::uint8_t> bytes, std::int64_t release_us) noexcept {
    for (Slot& s : slots_) {
      if (s.used) continue;
      s.used = true;
      s.release_us = release_us;
      s.size = std::min(bytes.size(), s.bytes.size());
      std::copy_n(bytes.begin(), s.size, s.bytes.begin());
      return true;
    }
    return false;
  }

  // The earliest release time; the largest int64 if the line is empty.
  [[nodiscard]] std::int64_t next_release_us() const noexcept {
    std::int64_t next = std::numeric_limits<std::int64_t>::max();
    for (const Slot& s : slots_) {
      if (s.used) next = std::min(next, s.release_us);
    }
    return next;
  }

  // Hands every datagram due at `now_us` to send(std::span<const std::uint8_t>), oldest first.
  template <class Send>
  void release_due(std::int64_t now_us, Send&& send) {
    for (;;) {
      Slot* due = nullptr;
      for (Slot& s : slots_) {
        if (s.used && s.release_us <= now_us && (due == nullptr || s.release_us < due->release_us)) due = &s;
      }
      if (due == nullptr) return;
      send(std::span<const std::uint8_t>(due->bytes).first(due->size));
      due->used = false;
    }
  }

 private:
  struct Slot {
    std::int64_t release_us = 0;
    std::size_t size = 0;
    bool used = false;
    std::array<std::uint8_t, Bytes> bytes{};
  };
  std::array<Slot, Slots> slots_{};
};

}  // namespace cellguard::sim
