#pragma once

// The samples an encoder or decoder was set up with. Filled before the hot path starts (allocates then),
// only read afterwards.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace cellguard::labcomm {

struct SampleInfo {
  std::string name;
  std::vector<std::uint8_t> signature;
};

class SampleTable {
 public:
  // Appends a sample and returns its index. Throws std::invalid_argument for an empty or duplicate name,
  // a malformed signature or a full table (set-up errors, never on the hot path).
  std::size_t add(std::string_view name, std::vector<std::uint8_t> signature, std::size_t max_samples);

  [[nodiscard]] std::optional<std::size_t> find(std::string_view name) const noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return samples_.size(); }
  [[nodiscard]] const SampleInfo& operator[](std::size_t index) const noexcept { return samples_[index]; }

 private:
  std::vector<SampleInfo> samples_;
};

}  // namespace cellguard::labcomm
