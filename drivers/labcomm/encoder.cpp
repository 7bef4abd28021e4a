#include "drivers/labcomm/encoder.hpp"

namespace cellguard::labcomm {

EncodeResult Encoder::write_version(std::span<std::uint8_t> out) const noexcept {
  Writer w(out);
  w.put_varint(kIdVersion);
  const auto version_size = static_cast<std::uint32_t>(kVersionString.size());
  w.put_varint(static_cast<std::uint32_t>(varint_size(version_size) + version_size));
  w.put_string(kVersionString);
  if (w.failed()) return {w.error(), 0};
  return {Error::ok, w.size()};
}

EncodeResult Encoder::write_sample_def(std::size_t index, std::span<std::uint8_t> out) const noexcept {
  if (index >= samples_.size()) return {Error::unknown_sample_id, 0};
  const SampleInfo& info = samples_[index];
  const auto id = static_cast<std::uint32_t>(kFirstSampleId + index);
  const auto name_size = static_cast<std::uint32_t>(info.name.size());
  const auto signature_size = static_cast<std::uint32_t>(info.signature.size());
  const std::size_t payload =
      varint_size(id) + varint_size(name_size) + name_size + varint_size(signature_size) + signature_size;
  Writer w(out);
  w.put_varint(kIdSampleDef);
  w.put_varint(static_cast<std::uint32_t>(payload));
  w.put_varint(id);
  w.put_string(info.name);
  w.put_varint(signature_size);
  w.put_bytes(info.signature);
  if (w.failed()) return {w.error(), 0};
  return {Error::ok, w.size()};
}

EncodeResult Encoder::write_preamble(std::span<std::uint8_t> out) const noexcept {
  EncodeResult total = write_version(out);
  if (!total.ok()) return total;
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const EncodeResult def = write_sample_def(i, out.subspan(total.size));
    if (!def.ok()) return {def.error, 0};
    total.size += def.size;
  }
  return total;
}

}  // namespace cellguard::labcomm
