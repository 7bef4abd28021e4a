#include "drivers/labcomm/sample_table.hpp"

#include <stdexcept>

#include "drivers/labcomm/error.hpp"
#include "drivers/labcomm/signature.hpp"

namespace cellguard::labcomm {

std::size_t SampleTable::add(std::string_view name, std::vector<std::uint8_t> signature,
                             std::size_t max_samples) {
  const std::string what = "labcomm sample '" + std::string(name) + "': ";
  if (name.empty()) throw std::invalid_argument("labcomm: sample without a name");
  if (find(name)) throw std::invalid_argument(what + "registered twice");
  if (validate_signature(signature) != Error::ok) throw std::invalid_argument(what + "malformed signature");
  if (samples_.size() >= max_samples) throw std::invalid_argument(what + "too many samples");
  samples_.push_back({std::string(name), std::move(signature)});
  return samples_.size() - 1;
}

std::optional<std::size_t> SampleTable::find(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    if (samples_[i].name == name) return i;
  }
  return std::nullopt;
}

}  // namespace cellguard::labcomm
