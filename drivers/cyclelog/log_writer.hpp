#pragma once
// Writes a cycle log (docs/log-format.md) from the recorder thread: LabComm VERSION and SAMPLE_DEFs, the
// log_header, then records and events. Records are encoded into a caller-provided buffer and written with
// write(2) when it fills or on flush(). Nothing per record allocates or throws: a failed write (a full
// disk) drops the buffered samples, counts them, cuts the file back to its last whole sample and is
// reported as a status. Optional size-based rotation keeps every file self-contained.
//
// Not thread-safe: one writer belongs to one thread.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "drivers/cyclelog/compressed_blocks.hpp"
#include "drivers/cyclelog/log_samples.hpp"
#include "drivers/labcomm/encoder.hpp"

namespace cellguard::cyclelog {

struct WriterOptions {
  // Start a new file before one would grow beyond this many bytes; 0: never rotate. A file always takes
  // at least its header and one sample, whatever the limit.
  std::uint64_t max_file_bytes = 0;
  // Rotated files kept next to the active one: PATH.1 (the newest) .. PATH.keep_files; older ones are
  // deleted. 0 with rotation: the active file is simply started again.
  int keep_files = 4;
  // Blocks of samples compressed with zstd at this level (docs/log-format.md, "Compressed logs"); 0: the
  // plain LabComm stream. A compressed file is checked against max_file_bytes by its written (compressed)
  // bytes, so it may pass the limit by the last flush's block.
  int compression_level = 0;
};

enum class WriteStatus : std::uint8_t {
  kOk,
  kWriteFailed,   // write(2) failed (errno in stats().last_errno); the buffered samples are lost
  kNotOpen,       // no file is open
  kEncodeFailed,  // the sample does not fit the buffer even when empty (cannot happen with kMinBufferBytes)
};

const char* to_string(WriteStatus status) noexcept;

struct WriterStats {
  std::uint64_t records_written = 0;  // reached the file through a successful write
  std::uint64_t events_written = 0;
  std::uint64_t records_lost = 0;  // dropped by a failed write
  std::uint64_t events_lost = 0;
  std::uint64_t write_errors = 0;   // failed write(2) calls (header, flush or rotation)
  std::uint64_t bytes_written = 0;  // over all files
  std::uint64_t files_started = 0;  // 1 + rotations
  int last_errno = 0;               // of the last failure, 0: none yet
};

class LogWriter {
 public:
  // Smallest buffer that holds any record or event.
  static std::size_t min_buffer_bytes() noexcept;

  // `buffer` must outlive the writer and hold at least min_buffer_bytes() (std::invalid_argument).
  explicit LogWriter(std::span<std::uint8_t> buffer, WriterOptions options = {});
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // Set-up: creates (truncates) `path` and writes the signatures and `header` (format and format_version
  // are set by the writer, file_index starts at header.file_index). Throws LogError when the file cannot
  // be created; a failed header write is returned as kWriteFailed and retried before the next samples.
  // Closes a file that is still open first.
  WriteStatus open(const std::string& path, const LogHeader& header);

  // Appends one sample. Flushes (and rotates) when needed.
  WriteStatus write(const CycleRecord& record) noexcept;
  WriteStatus write(const LogEvent& event) noexcept;
  // A reloaded configuration (counted with the events). Needs a buffer that holds it (up to 130 KiB).
  WriteStatus write(const ConfigSnapshot& snapshot) noexcept;

  // Writes the buffered samples to the file (not fsync).
  WriteStatus flush() noexcept;
  // Flushes, then fdatasync(2).
  WriteStatus sync() noexcept;
  // Flushes and closes; the writer can open() again. The destructor closes too.
  WriteStatus close() noexcept;

  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  [[nodiscard]] const WriterStats& stats() const noexcept { return stats_; }
  [[nodiscard]] std::size_t buffered_bytes() const noexcept { return used_; }
  [[nodiscard]] std::uint64_t file_bytes() const noexcept { return file_bytes_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  template <class T, class Sample>
  WriteStatus append(Sample sample, const T& value, bool is_record) noexcept;
  WriteStatus write_header() noexcept;
  WriteStatus rotate() noexcept;
  bool write_all(std::span<const std::uint8_t> bytes) noexcept;
  void fail_write(int error) noexcept;

  // The bytes that reach the file: the buffer's as they are, or its blocks when compressing.
  std::span<const std::uint8_t> file_image(std::span<const std::uint8_t> bytes) noexcept;

  std::span<std::uint8_t> buffer_;
  WriterOptions options_;
  std::unique_ptr<BlockCompressor> compressor_;  // with compression_level > 0
  labcomm::Encoder encoder_;
  labcomm::OutgoingSample<LogHeader> header_sample_;
  labcomm::OutgoingSample<CycleRecord> record_sample_;
  labcomm::OutgoingSample<LogEvent> event_sample_;
  labcomm::OutgoingSample<ConfigSnapshot> snapshot_sample_;

  std::string path_;
  std::vector<std::string> rotated_paths_;  // [0]: PATH.1 ...
  std::unique_ptr<LogHeader> header_;
  std::vector<std::uint8_t> header_bytes_;  // preamble + header packet of the current file
  std::size_t preamble_bytes_ = 0;
  bool header_pending_ = false;

  int fd_ = -1;
  std::size_t used_ = 0;
  std::uint64_t records_buffered_ = 0;
  std::uint64_t events_buffered_ = 0;
  std::uint64_t file_bytes_ = 0;    // bytes of whole samples in the current file
  std::uint64_t file_samples_ = 0;  // records and events in the current file (written or buffered)
  WriterStats stats_;
};

}  // namespace cellguard::cyclelog
