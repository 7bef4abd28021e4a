#include "drivers/cyclelog/log_reader.hpp"

#include <sys/stat.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <limits>
#include <tuple>

#include "control/cycle.hpp"
#include "drivers/cyclelog/log_error.hpp"
#include "drivers/labcomm/wire.hpp"

namespace cellguard::cyclelog {
namespace {

constexpr std::size_t kInitialWindow = 1 << 20;
// No cellguard sample comes near this; a longer packet means a damaged length field.
constexpr std::size_t kMaxWindow = 16 << 20;

std::string quoted(std::string_view text) { return "'" + std::string(text.substr(0, 64)) + "'"; }

}  // namespace

LogReader::LogReader(const std::string& path) : path_(path), header_(std::make_unique<LogHeader>()) {
  header_sample_ = decoder_.add<LogHeader>();
  record_sample_ = decoder_.add<CycleRecord>();
  event_sample_ = decoder_.add<LogEvent>();
  snapshot_sample_ = decoder_.add<ConfigSnapshot>();

  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) fail(std::string("cannot be read: ") + std::strerror(errno));
  if (S_ISDIR(info.st_mode)) fail("is a directory, not a log file");
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) fail(std::string("cannot be read: ") + std::strerror(errno));
  file_bytes_ = static_cast<std::uint64_t>(info.st_size);
  std::array<std::uint8_t, kCompressedMagic.size()> head{};
  const std::size_t head_bytes = std::fread(head.data(), 1, head.size(), file_);
  if (starts_compressed(std::span<const std::uint8_t>(head.data(), head_bytes))) {
    decompressor_ = std::make_unique<BlockDecompressor>(file_, path_);
  } else {
    std::rewind(file_);
  }
  window_.resize(kInitialWindow);
  read_header();
}

const ConfigSnapshot* LogReader::config_snapshot(std::int64_t version) const noexcept {
  const auto found = snapshots_.find(version);
  return found != snapshots_.end() ? found->second.get() : nullptr;
}

std::vector<std::int64_t> LogReader::config_snapshot_versions() const {
  std::vector<std::int64_t> versions;
  for (const auto& [version, snapshot] : snapshots_) versions.push_back(version);
  return versions;
}

LogReader::~LogReader() {
  if (file_ != nullptr) std::fclose(file_);
}

std::uint64_t LogReader::valid_bytes() const noexcept {
  return decompressor_ ? decompressor_->whole_bytes() : consumed_;
}

void LogReader::fail(const std::string& what) const { throw LogError(path_ + ": " + what); }

bool LogReader::fill() {
  if (eof_) return false;
  if (begin_ > 0) {
    std::memmove(window_.data(), window_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == window_.size()) {
    if (window_.size() >= kMaxWindow) return false;
    window_.resize(window_.size() * 2);
  }
  const std::size_t n =
      decompressor_
          ? decompressor_->read(std::span<std::uint8_t>(window_.data() + end_, window_.size() - end_))
          : std::fread(window_.data() + end_, 1, window_.size() - end_, file_);
  if (n == 0) {
    if (std::ferror(file_)) fail(std::string("read error: ") + std::strerror(errno));
    eof_ = true;
    return false;
  }
  end_ += n;
  return true;
}

LogReader::Framing LogReader::next_packet(labcomm::Packet& packet) {
  for (;;) {
    const std::span<const std::uint8_t> bytes(window_.data() + begin_, end_ - begin_);
    const labcomm::Error e = bytes.empty() ? labcomm::Error::truncated : labcomm::read_packet(bytes, packet);
    if (e == labcomm::Error::ok) {
      begin_ += packet.size;
      consumed_ += packet.size;
      return Framing::kPacket;
    }
    if (e != labcomm::Error::truncated) return Framing::kBroken;
    if (fill()) continue;
    if (!eof_) return Framing::kBroken;  // a packet longer than kMaxWindow
    const bool torn = decompressor_ && decompressor_->torn();
    return begin_ == end_ && !torn ? Framing::kEnd : Framing::kTruncated;
  }
}

// A log_header whose layout differs from this build's: its first two fields (format, format_version) keep
// their place in every version, so read them by hand to say what the file is.
void LogReader::check_header_version(const labcomm::Packet& packet) const {
  labcomm::Reader r(packet.payload);
  const std::string_view format = r.get_string();
  const auto version = static_cast<std::int32_t>(r.get_be32());
  if (r.failed() || format != kFormatName) {
    fail("not a cellguard log (its log_header is not that of " + std::string(kFormatName) + ")");
  }
  check_version(version, "");
  fail("log format version " + std::to_string(version) + " has a log_header this build cannot read");
}

void LogReader::check_version(std::int32_t version, const std::string& where) const {
  if (version >= kOldestReadVersion && version <= kFormatVersion) return;
  fail("log format version " + std::to_string(version) + where +
       " is not supported (this build reads versions " + std::to_string(kOldestReadVersion) + " to " +
       std::to_string(kFormatVersion) + ")");
}

void LogReader::read_header() {
  labcomm::Packet packet;
  labcomm::Received rx;
  bool first = true;
  for (;;) {
    const Framing framing = next_packet(packet);
    if (framing == Framing::kEnd) {
      fail(first ? "is empty, not a cellguard log"
                 : "ends before its log_header: not a complete cellguard log");
    }
    if (framing == Framing::kTruncated) {
      fail(first ? "not a cellguard log (not a LabComm2014 stream)"
                 : "truncated before the end of its log_header");
    }
    if (framing == Framing::kBroken) fail("not a cellguard log (not a LabComm2014 stream)");

    const labcomm::Error e = decoder_.process(packet, rx);
    // The older layouts' decoders see the same VERSION and SAMPLE_DEFs.
    std::apply(
        [&](auto&... layout) {
          labcomm::Received rx_old;
          ((void)layout.decoder.process(packet, rx_old), ...);
        },
        old_layouts_);
    if (first) {
      if (e != labcomm::Error::ok || rx.kind != labcomm::PacketKind::version) {
        fail("not a cellguard log (it does not start with a LabComm2014 VERSION)");
      }
      first = false;
      continue;
    }
    if (rx.kind == labcomm::PacketKind::sample_def || packet.id == labcomm::kIdSampleDef) {
      if (e == labcomm::Error::ok || e == labcomm::Error::signature_mismatch) {
        defined_names_[rx.defined_id] = std::string(rx.name);
      }
      if (e == labcomm::Error::signature_mismatch && rx.name == LogHeader::labcomm_name) {
        foreign_header_id_ = rx.defined_id;
      }
      continue;
    }
    if (foreign_header_id_ != 0 && packet.id == foreign_header_id_) check_header_version(packet);
    if (e == labcomm::Error::ok && rx.kind != labcomm::PacketKind::sample) continue;
    if (e == labcomm::Error::ok && rx.is(header_sample_)) {
      if (decoder_.decode(rx, header_sample_, *header_) != labcomm::Error::ok) {
        fail("damaged log_header");
      }
      if (header_->format.view() != kFormatName) {
        fail("not a cellguard log (format " + quoted(header_->format.view()) + ")");
      }
      check_version(header_->format_version, "");
      return;
    }
    if (packet.id >= labcomm::kFirstSampleId) {
      const auto name = defined_names_.find(packet.id);
      fail("not a cellguard log (a LabComm2014 stream whose first sample is " +
           (name != defined_names_.end() ? quoted(name->second) : "undefined") + ", not a log_header)");
    }
    // Other system packets (SAMPLE_REF, PRAGMA, ...) before the header are allowed.
  }
}

template <std::int32_t Version>
bool LogReader::take_old_record(OldLayout<Version>& layout, const labcomm::Packet& packet, std::uint64_t at) {
  labcomm::Received rx;
  if (layout.decoder.process(packet, rx) != labcomm::Error::ok || rx.kind != labcomm::PacketKind::sample ||
      !rx.is(layout.sample)) {
    return false;
  }
  const labcomm::Error d = layout.decoder.decode(rx, layout.sample, *layout.decoded);
  if (d != labcomm::Error::ok) {
    fail("damaged sample at byte " + std::to_string(at) + ": " + std::string(labcomm::message(d)));
  }
  // The fields of later versions are never decoded into `decoded`: they keep their defaults (version 4's
  // config_version 0, no controller reset, no link reference).
  record_ = layout.decoded->record;
  constexpr int version = Version;
  if (version < 2) record_.spot_sigma_m.resize(0);
  if (version < 3) {
    // Before version 3 the only reason for `limited` was the reference limiter's bounds, and the
    // simulator's truth was not recorded: absent (empty, NaN), never zero.
    record_.limit_reasons = record_.limited ? control::kLimitJoints : control::kLimitNone;
    record_.truth.resize(0);
    record_.sep_region.fill(std::numeric_limits<double>::quiet_NaN());
    record_.approach_speed_mps = std::numeric_limits<double>::quiet_NaN();
  }
  if (version < 5) record_.forced_spots_high.fill(0);     // no spot beyond the 32nd was counted at d_min
  if (version < 6) record_.truth_separation_m.resize(0);  // where a beam met a person: not recorded
  ++records_read_;
  return true;
}

LogReader::Item LogReader::next() {
  labcomm::Packet packet;
  labcomm::Received rx;
  for (;;) {
    const Framing framing = next_packet(packet);
    if (framing == Framing::kEnd) return Item::kEnd;
    if (framing == Framing::kTruncated) {
      truncated_ = true;
      return Item::kEnd;
    }
    if (framing == Framing::kBroken) {
      fail("damaged packet framing at byte " + std::to_string(consumed_) + " (reading stops there)");
    }
    const std::uint64_t at = consumed_ - packet.size;
    const labcomm::Error e = decoder_.process(packet, rx);
    // A record of an older version: this build's decoder refused its SAMPLE_DEF (another signature), the
    // decoder of that version takes it. Every decoder sees every packet, so `|`, not `||`.
    const bool old = std::apply([&](auto&... layout) { return (take_old_record(layout, packet, at) | ...); },
                                old_layouts_);
    if (e != labcomm::Error::ok && old) return Item::kRecord;
    if (e == labcomm::Error::unregistered_sample) {
      ++skipped_;
      continue;
    }
    if (e != labcomm::Error::ok) {
      if (packet.id == foreign_header_id_ && foreign_header_id_ != 0) check_header_version(packet);
      fail("damaged packet at byte " + std::to_string(at) + ": " + std::string(labcomm::message(e)));
    }
    if (rx.kind == labcomm::PacketKind::sample_def) {
      defined_names_[rx.defined_id] = std::string(rx.name);
      continue;
    }
    if (rx.kind != labcomm::PacketKind::sample) continue;
    labcomm::Error d = labcomm::Error::ok;
    if (rx.is(record_sample_)) {
      d = decoder_.decode(rx, record_sample_, record_);
      if (d == labcomm::Error::ok) {
        ++records_read_;
        return Item::kRecord;
      }
    } else if (rx.is(event_sample_)) {
      d = decoder_.decode(rx, event_sample_, event_);
      if (d == labcomm::Error::ok) {
        ++events_read_;
        return Item::kEvent;
      }
    } else if (rx.is(snapshot_sample_)) {
      auto snapshot = std::make_unique<ConfigSnapshot>();
      d = decoder_.decode(rx, snapshot_sample_, *snapshot);
      if (d == labcomm::Error::ok) {
        const std::int64_t version = snapshot->config_version;
        snapshots_[version] = std::move(snapshot);
        continue;
      }
    } else if (rx.is(header_sample_)) {
      auto next_header = std::make_unique<LogHeader>();
      d = decoder_.decode(rx, header_sample_, *next_header);
      if (d == labcomm::Error::ok) {
        check_version(next_header->format_version, " at byte " + std::to_string(at));
        header_ = std::move(next_header);
        continue;
      }
    }
    fail("damaged sample at byte " + std::to_string(at) + ": " + std::string(labcomm::message(d)));
  }
}

}  // namespace cellguard::cyclelog
