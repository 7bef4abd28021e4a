#pragma once
// The compressed container of a cycle log (docs/log-format.md, "Compressed logs"): the same LabComm2014
// byte stream, cut into blocks of whole samples, each compressed with zstd on its own. A block of cycle
// records of one length is stored as a table: each record XOR the one before it, then byte column by
// byte column, which puts the slowly changing high bytes of every double next to each other. Decoding
// gives back the stream bit for bit. A writer that stops in the middle of a block loses that block only.
//
//   file   := magic (8 bytes) block...
//   block  := kind (1 byte) 0 (3 bytes) decoded_bytes (u32) stored_bytes (u32) rows (u32)  [big-endian]
//             zstd frame of stored_bytes (with its content checksum)
//   kind 0 (bytes):   the frame holds decoded_bytes of the stream as they are
//   kind 1 (records): rows records of decoded_bytes / rows bytes each (whole LabComm packets)

#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace cellguard::cyclelog {

// "CGLZ", container version 1, 0, CR LF (a file mangled by a text-mode copy fails the check).
inline constexpr std::array<std::uint8_t, 8> kCompressedMagic = {'C', 'G', 'L', 'Z', 1, 0, '\r', '\n'};
inline constexpr std::size_t kBlockHeaderBytes = 16;
// No block of a writer comes near this; a larger size field means a damaged block header.
inline constexpr std::uint32_t kMaxBlockBytes = 64u << 20;

enum class BlockKind : std::uint8_t { kBytes = 0, kRecords = 1 };

// The writer's side. Sized once for inputs of up to `max_input_bytes`; compress() allocates nothing.
class BlockCompressor {
 public:
  // `record_id`: the LabComm id of cycle_record in the stream, `min_record_bytes` its shortest packet (which
  // bounds the number of blocks an input can make); `level`: zstd's compression level.
  BlockCompressor(std::size_t max_input_bytes, std::uint32_t record_id, std::size_t min_record_bytes,
                  int level);
  ~BlockCompressor();
  BlockCompressor(const BlockCompressor&) = delete;
  BlockCompressor& operator=(const BlockCompressor&) = delete;

  // Encodes `packets` (whole LabComm packets, at most max_input_bytes) as blocks. The result is valid
  // until the next call; empty when compression failed (which zstd does not do on valid input).
  std::span<const std::uint8_t> compress(std::span<const std::uint8_t> packets) noexcept;

 private:
  bool add_block(BlockKind kind, std::span<const std::uint8_t> bytes, std::uint32_t rows) noexcept;

  std::uint32_t record_id_;
  struct Context;
  std::unique_ptr<Context> context_;
  std::vector<std::uint8_t> table_;  // a records block after XOR and transposition
  std::vector<std::uint8_t> out_;
  std::size_t out_used_ = 0;
};

// The reader's side: the decoded stream of a compressed log, from just after its magic.
class BlockDecompressor {
 public:
  // `file` stays the caller's; `path` names it in errors.
  BlockDecompressor(std::FILE* file, std::string path);
  ~BlockDecompressor();
  BlockDecompressor(const BlockDecompressor&) = delete;
  BlockDecompressor& operator=(const BlockDecompressor&) = delete;

  // Copies up to `out.size()` decoded bytes; 0 at the end of the file. Throws LogError for a damaged
  // block (bad header, checksum, size). A block cut short by the end of the file ends the stream: torn().
  std::size_t read(std::span<std::uint8_t> out);
  [[nodiscard]] bool torn() const noexcept { return torn_; }
  // Bytes of the file up to the end of the last whole block decoded so far (with the magic).
  [[nodiscard]] std::uint64_t whole_bytes() const noexcept { return whole_bytes_; }

 private:
  bool next_block();
  [[noreturn]] void fail(const std::string& what) const;

  std::FILE* file_;
  std::string path_;
  struct Context;
  std::unique_ptr<Context> context_;
  std::vector<std::uint8_t> stored_;
  std::vector<std::uint8_t> table_;
  std::vector<std::uint8_t> block_;  // the decoded block
  std::size_t block_begin_ = 0;
  bool torn_ = false;
  bool end_ = false;
  std::uint64_t whole_bytes_ = kCompressedMagic.size();
};

// True when `head` (the first bytes of a file) starts with kCompressedMagic.
bool starts_compressed(std::span<const std::uint8_t> head) noexcept;

}  // namespace cellguard::cyclelog
