#include "drivers/cyclelog/log_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "drivers/cyclelog/log_error.hpp"

namespace cellguard::cyclelog {
namespace {

template <class T>
std::size_t packet_size(std::uint32_t id, const T& value) noexcept {
  const std::size_t payload = labcomm::encoded_size(value);
  return labcomm::varint_size(id) + labcomm::varint_size(static_cast<std::uint32_t>(payload)) + payload;
}

}  // namespace

const char* to_string(WriteStatus status) noexcept {
  switch (status) {
    case WriteStatus::kOk:
      return "ok";
    case WriteStatus::kWriteFailed:
      return "write failed";
    case WriteStatus::kNotOpen:
      return "no log file open";
    case WriteStatus::kEncodeFailed:
      return "sample does not fit the write buffer";
  }
  return "unknown status";
}

std::size_t LogWriter::min_buffer_bytes() noexcept {
  return std::max(labcomm::max_packet_size<CycleRecord>(), labcomm::max_packet_size<LogEvent>());
}

LogWriter::LogWriter(std::span<std::uint8_t> buffer, WriterOptions options)
    : buffer_(buffer), options_(options) {
  if (buffer_.size() < min_buffer_bytes()) {
    throw std::invalid_argument("cyclelog: write buffer of " + std::to_string(buffer_.size()) +
                                " bytes is smaller than one record (" + std::to_string(min_buffer_bytes()) +
                                ")");
  }
  if (options_.keep_files < 0) throw std::invalid_argument("cyclelog: keep_files must not be negative");
  header_sample_ = encoder_.add<LogHeader>();
  record_sample_ = encoder_.add<CycleRecord>();
  event_sample_ = encoder_.add<LogEvent>();
  snapshot_sample_ = encoder_.add<ConfigSnapshot>();
}

LogWriter::~LogWriter() { close(); }

WriteStatus LogWriter::open(const std::string& path, const LogHeader& header) {
  close();
  header_ = std::make_unique<LogHeader>(header);
  header_->format.assign(kFormatName);
  header_->format_version = kFormatVersion;

  // Preamble and header are encoded once here; a rotation only rewrites file_index in place (an int of
  // fixed size), so rotating allocates nothing.
  std::vector<std::uint8_t> preamble(4096);
  labcomm::EncodeResult r = encoder_.write_preamble(preamble);
  while (r.error == labcomm::Error::buffer_too_small) {
    preamble.resize(preamble.size() * 2);
    r = encoder_.write_preamble(preamble);
  }
  if (!r.ok()) throw LogError(path + ": cannot encode the log preamble");
  preamble_bytes_ = r.size;
  header_bytes_.assign(preamble.begin(), preamble.begin() + static_cast<std::ptrdiff_t>(r.size));
  header_bytes_.resize(preamble_bytes_ + packet_size(header_sample_.id, *header_));
  r = encoder_.write(header_sample_, *header_,
                     std::span<std::uint8_t>(header_bytes_).subspan(preamble_bytes_));
  if (!r.ok()) throw LogError(path + ": cannot encode the log header");

  if (options_.compression_level > 0) {
    const auto shortest = std::make_unique<CycleRecord>();  // no spots: the shortest record
    compressor_ = std::make_unique<BlockCompressor>(
        std::max(buffer_.size(), header_bytes_.size()), record_sample_.id,
        packet_size(record_sample_.id, *shortest), options_.compression_level);
  }

  rotated_paths_.clear();
  for (int i = 1; i <= options_.keep_files; ++i) rotated_paths_.push_back(path + "." + std::to_string(i));

  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw LogError(path + ": cannot create the log file: " + std::strerror(errno));
  path_ = path;
  fd_ = fd;
  used_ = 0;
  records_buffered_ = events_buffered_ = 0;
  file_bytes_ = 0;
  file_samples_ = 0;
  ++stats_.files_started;
  header_pending_ = true;
  return write_header();
}

std::span<const std::uint8_t> LogWriter::file_image(std::span<const std::uint8_t> bytes) noexcept {
  if (!compressor_) return bytes;
  return compressor_->compress(bytes);
}

WriteStatus LogWriter::write_header() noexcept {
  // A compressed file starts with its magic; the header is its first block.
  std::size_t written = 0;
  bool ok = true;
  if (compressor_) {
    ok = write_all(kCompressedMagic);
    written += kCompressedMagic.size();
  }
  const std::span<const std::uint8_t> image = file_image(header_bytes_);
  ok = ok && !image.empty() && write_all(image);
  written += image.size();
  if (!ok) {
    ++stats_.write_errors;
    stats_.last_errno = errno;  // before ftruncate can change errno
    // Nothing may precede the header: start the file again at the next attempt.
    if (::ftruncate(fd_, 0) == 0) (void)::lseek(fd_, 0, SEEK_SET);
    file_bytes_ = 0;
    return WriteStatus::kWriteFailed;
  }
  header_pending_ = false;
  file_bytes_ = written;
  stats_.bytes_written += written;
  return WriteStatus::kOk;
}

bool LogWriter::write_all(std::span<const std::uint8_t> bytes) noexcept {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if (n == 0) {
      errno = EIO;
      return false;
    }
    bytes = bytes.subspan(static_cast<std::size_t>(n));
  }
  return true;
}

void LogWriter::fail_write(int error) noexcept {
  ++stats_.write_errors;
  stats_.last_errno = error;
  stats_.records_lost += records_buffered_;
  stats_.events_lost += events_buffered_;
  file_samples_ -= records_buffered_ + events_buffered_;
  records_buffered_ = events_buffered_ = 0;
  used_ = 0;
  // A partial write left a torn sample: cut the file back to its last whole sample so that what follows
  // stays readable. (Fails harmlessly on devices such as /dev/full.)
  const auto keep = static_cast<off_t>(file_bytes_);
  if (::ftruncate(fd_, keep) == 0) (void)::lseek(fd_, keep, SEEK_SET);
}

WriteStatus LogWriter::flush() noexcept {
  if (fd_ < 0) return WriteStatus::kNotOpen;
  if (header_pending_ && write_header() != WriteStatus::kOk) {
    if (used_ > 0) {
      --stats_.write_errors;  // one failure, counted once
      fail_write(stats_.last_errno);
    }
    return WriteStatus::kWriteFailed;
  }
  if (used_ == 0) return WriteStatus::kOk;
  const std::span<const std::uint8_t> image = file_image(buffer_.first(used_));
  if (image.empty()) {
    fail_write(EINVAL);  // the compressor refused the buffer (cannot happen for whole samples)
    return WriteStatus::kWriteFailed;
  }
  if (!write_all(image)) {
    fail_write(errno);
    return WriteStatus::kWriteFailed;
  }
  file_bytes_ += image.size();
  stats_.bytes_written += image.size();
  stats_.records_written += records_buffered_;
  stats_.events_written += events_buffered_;
  records_buffered_ = events_buffered_ = 0;
  used_ = 0;
  return WriteStatus::kOk;
}

WriteStatus LogWriter::rotate() noexcept {
  const WriteStatus flushed = flush();
  ::close(fd_);
  fd_ = -1;
  if (options_.keep_files > 0) {
    // PATH.(k-1) -> PATH.k ... PATH -> PATH.1; the oldest is replaced by the rename.
    for (std::size_t i = rotated_paths_.size() - 1; i > 0; --i) {
      (void)std::rename(rotated_paths_[i - 1].c_str(), rotated_paths_[i].c_str());
    }
    (void)std::rename(path_.c_str(), rotated_paths_[0].c_str());
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    ++stats_.write_errors;
    stats_.last_errno = errno;
    return WriteStatus::kWriteFailed;
  }
  ++stats_.files_started;
  ++header_->file_index;
  const labcomm::EncodeResult r = encoder_.write(
      header_sample_, *header_, std::span<std::uint8_t>(header_bytes_).subspan(preamble_bytes_));
  if (!r.ok()) return WriteStatus::kEncodeFailed;
  file_bytes_ = 0;
  file_samples_ = 0;
  header_pending_ = true;
  const WriteStatus header = write_header();
  return flushed != WriteStatus::kOk ? flushed : header;
}

template <class T, class Sample>
WriteStatus LogWriter::append(Sample sample, const T& value, bool is_record) noexcept {
  if (fd_ < 0) return WriteStatus::kNotOpen;
  WriteStatus status = WriteStatus::kOk;
  const std::size_t size = packet_size(sample.id, value);
  // Compressed, only the written bytes are known: the buffered samples' share is not until they are.
  const std::uint64_t pending = compressor_ ? 0 : (header_pending_ ? header_bytes_.size() : 0) + used_ + size;
  if (options_.max_file_bytes > 0 && file_samples_ > 0 && file_bytes_ + pending > options_.max_file_bytes) {
    status = rotate();
    if (fd_ < 0) return status;
  }
  if (used_ + size > buffer_.size()) {
    const WriteStatus flushed = flush();
    if (status == WriteStatus::kOk) status = flushed;
  }
  const labcomm::EncodeResult r = encoder_.write(sample, value, buffer_.subspan(used_));
  if (!r.ok()) return WriteStatus::kEncodeFailed;
  used_ += r.size;
  ++file_samples_;
  if (is_record) {
    ++records_buffered_;
  } else {
    ++events_buffered_;
  }
  return status;
}

WriteStatus LogWriter::write(const CycleRecord& record) noexcept {
  return append(record_sample_, record, true);
}

WriteStatus LogWriter::write(const LogEvent& event) noexcept { return append(event_sample_, event, false); }

WriteStatus LogWriter::write(const ConfigSnapshot& snapshot) noexcept {
  return append(snapshot_sample_, snapshot, false);
}

WriteStatus LogWriter::sync() noexcept {
  const WriteStatus status = flush();
  if (status != WriteStatus::kOk) return status;
  if (::fdatasync(fd_) != 0 && errno != EINVAL && errno != EROFS) {
    ++stats_.write_errors;
    stats_.last_errno = errno;
    return WriteStatus::kWriteFailed;
  }
  return WriteStatus::kOk;
}

WriteStatus LogWriter::close() noexcept {
  if (fd_ < 0) return WriteStatus::kNotOpen;
  const WriteStatus status = flush();
  ::close(fd_);
  fd_ = -1;
  return status;
}

}  // namespace cellguard::cyclelog
