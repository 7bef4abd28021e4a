// libFuzzer target: arbitrary bytes as a LabComm stream and as single datagrams. Any crash, sanitizer
// report or accepted inconsistency is a bug; errors are the expected outcome for most inputs.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "drivers/labcomm/labcomm.hpp"
#include "test_samples.hpp"

namespace {

using namespace cellguard::labcomm;
using namespace cellguard::labcomm::test;

struct Decoders {
  Decoder decoder;
  IncomingSample<RobotState> state = decoder.add<RobotState>();
  IncomingSample<Session> session = decoder.add<Session>();
  IncomingSample<Nested> nested = decoder.add<Nested>();
  IncomingSample<float> data = decoder.add<float>("data");
};

// Decodes a received sample. A decoded value must survive encode -> decode -> encode unchanged (the first
// encode may differ from the input, which can use non-minimal varints or any non-zero byte for true).
template <class T>
void decode_and_check(const Decoder& decoder, const Received& rx, IncomingSample<T> sample) {
  static T value{};
  static T again{};
  static std::array<std::uint8_t, max_encoded_size<T>()> first{};
  static std::array<std::uint8_t, max_encoded_size<T>()> second{};
  if (decoder.decode(rx, sample, value) != Error::ok) return;
  const EncodeResult a = encode_value(value, first);
  if (!a.ok() || a.size > rx.payload.size()) std::abort();
  if (decode_value(std::span(first).first(a.size), again) != Error::ok) std::abort();
  const EncodeResult b = encode_value(again, second);
  if (!b.ok() || b.size != a.size || !std::equal(first.begin(), first.begin() + a.size, second.begin())) {
    std::abort();
  }
}

void handle(Decoders& d, const Received& rx) {
  if (rx.kind == PacketKind::sample_def) {
    (void)validate_signature(rx.signature);
    (void)signature_to_text(rx.signature, rx.name);
  }
  if (rx.kind != PacketKind::sample) return;
  decode_and_check(d.decoder, rx, d.state);
  decode_and_check(d.decoder, rx, d.session);
  decode_and_check(d.decoder, rx, d.nested);
  decode_and_check(d.decoder, rx, d.data);
  const auto& signature = d.decoder.sample(rx.sample_index).signature;
  (void)check_value(signature, rx.payload);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Decoders stream;
  static Decoders datagrams;
  const std::span<const std::uint8_t> input(data, size);

  // As a log file.
  stream.decoder.reset();
  StreamReader reader(input);
  Packet packet;
  Received rx;
  while (reader.next(packet) == Error::ok) {
    if (stream.decoder.process(packet, rx) == Error::ok) handle(stream, rx);
  }
  if (reader.offset() > size) std::abort();

  // As one datagram, to a decoder that keeps what earlier inputs defined.
  if (datagrams.decoder.read_datagram(input, rx) == Error::ok) handle(datagrams, rx);
  return 0;
}
