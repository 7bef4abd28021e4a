#include "drivers/cyclelog/compressed_blocks.hpp"

#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "drivers/cyclelog/log_error.hpp"
#include "drivers/labcomm/packet.hpp"

namespace cellguard::cyclelog {
namespace {

void put_be32(std::uint8_t* at, std::uint32_t value) noexcept {
  at[0] = static_cast<std::uint8_t>(value >> 24);
  at[1] = static_cast<std::uint8_t>(value >> 16);
  at[2] = static_cast<std::uint8_t>(value >> 8);
  at[3] = static_cast<std::uint8_t>(value);
}

std::uint32_t get_be32(const std::uint8_t* at) noexcept {
  return (std::uint32_t{at[0]} << 24) | (std::uint32_t{at[1]} << 16) | (std::uint32_t{at[2]} << 8) |
         std::uint32_t{at[3]};
}

// Rows of `row` bytes: row i XOR row i-1 (row 0 as it is), stored column by column.
void to_table(std::span<const std::uint8_t> rows, std::size_t row, std::uint8_t* table) noexcept {
  const std::size_t count = rows.size() / row;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint8_t* current = rows.data() + i * row;
    for (std::size_t k = 0; k < row; ++k) {
      table[k * count + i] = i == 0 ? current[k] : static_cast<std::uint8_t>(current[k] ^ current[k - row]);
    }
  }
}

void from_table(const std::uint8_t* table, std::size_t row, std::size_t count, std::uint8_t* rows) noexcept {
  for (std::size_t i = 0; i < count; ++i) {
    std::uint8_t* current = rows + i * row;
    for (std::size_t k = 0; k < row; ++k) {
      const std::uint8_t delta = table[k * count + i];
      current[k] = i == 0 ? delta : static_cast<std::uint8_t>(delta ^ current[k - row]);
    }
  }
}

}  // namespace

bool starts_compressed(std::span<const std::uint8_t> head) noexcept {
  return head.size() >= kCompressedMagic.size() &&
         std::equal(kCompressedMagic.begin(), kCompressedMagic.end(), head.begin());
}

struct BlockCompressor::Context {
  ZSTD_CCtx* cctx = nullptr;
  ~Context() { ZSTD_freeCCtx(cctx); }
};

BlockCompressor::BlockCompressor(std::size_t max_input_bytes, std::uint32_t record_id,
                                 std::size_t min_record_bytes, int level)
    : record_id_(record_id), context_(std::make_unique<Context>()) {
  context_->cctx = ZSTD_createCCtx();
  if (context_->cctx == nullptr) throw LogError("cyclelog: cannot create a zstd compression context");
  if (level < ZSTD_minCLevel() || level > ZSTD_maxCLevel()) {
    throw LogError("cyclelog: zstd level " + std::to_string(level) + " is outside " +
                   std::to_string(ZSTD_minCLevel()) + ".." + std::to_string(ZSTD_maxCLevel()));
  }
  (void)ZSTD_CCtx_setParameter(context_->cctx, ZSTD_c_compressionLevel, level);
  (void)ZSTD_CCtx_setParameter(context_->cctx, ZSTD_c_checksumFlag, 1);
  table_.resize(max_input_bytes);
  // Every records block holds a record at least and no two bytes blocks are adjacent, so an input makes at
  // most two blocks per record it can hold, and one more. zstd's bound of a block is its size, 1/256 of it
  // and at most ZSTD_compressBound(0) besides.
  const std::size_t max_blocks = 2 * (max_input_bytes / std::max<std::size_t>(min_record_bytes, 1)) + 1;
  out_.resize(max_input_bytes + max_input_bytes / 256 +
              max_blocks * (kBlockHeaderBytes + ZSTD_compressBound(0)));
  // The first compression sizes zstd's work space; doing it here keeps compress() free of allocation.
  std::vector<std::uint8_t> warm(max_input_bytes, 0);
  (void)ZSTD_compress2(context_->cctx, out_.data(), out_.size(), warm.data(), warm.size());
}

BlockCompressor::~BlockCompressor() = default;

bool BlockCompressor::add_block(BlockKind kind, std::span<const std::uint8_t> bytes,
                                std::uint32_t rows) noexcept {
  if (bytes.empty()) return true;
  std::span<const std::uint8_t> source = bytes;
  if (kind == BlockKind::kRecords) {
    to_table(bytes, bytes.size() / rows, table_.data());
    source = std::span<const std::uint8_t>(table_.data(), bytes.size());
  }
  std::uint8_t* header = out_.data() + out_used_;
  const std::size_t capacity = out_.size() - out_used_ - kBlockHeaderBytes;
  const std::size_t stored =
      ZSTD_compress2(context_->cctx, header + kBlockHeaderBytes, capacity, source.data(), source.size());
  if (ZSTD_isError(stored)) return false;
  header[0] = static_cast<std::uint8_t>(kind);
  header[1] = header[2] = header[3] = 0;
  put_be32(header + 4, static_cast<std::uint32_t>(bytes.size()));
  put_be32(header + 8, static_cast<std::uint32_t>(stored));
  put_be32(header + 12, kind == BlockKind::kRecords ? rows : 0);
  out_used_ += kBlockHeaderBytes + stored;
  return true;
}

std::span<const std::uint8_t> BlockCompressor::compress(std::span<const std::uint8_t> packets) noexcept {
  out_used_ = 0;
  if (packets.size() > table_.size()) return {};
  // Runs of records of one length become records blocks, everything between them bytes blocks.
  std::size_t run_begin = 0;
  std::size_t row = 0;  // 0: the run is a bytes block
  std::uint32_t rows = 0;
  std::size_t at = 0;
  bool ok = true;
  while (at < packets.size() && ok) {
    labcomm::Packet packet;
    if (labcomm::read_packet(packets.subspan(at), packet) != labcomm::Error::ok) return {};
    const std::size_t packet_row = packet.id == record_id_ ? packet.size : 0;
    if (packet_row != row) {
      ok = add_block(row > 0 ? BlockKind::kRecords : BlockKind::kBytes,
                     packets.subspan(run_begin, at - run_begin), rows);
      run_begin = at;
      row = packet_row;
      rows = 0;
    }
    ++rows;
    at += packet.size;
  }
  if (ok) {
    ok = add_block(row > 0 ? BlockKind::kRecords : BlockKind::kBytes,
                   packets.subspan(run_begin, at - run_begin), rows);
  }
  if (!ok) return {};
  return std::span<const std::uint8_t>(out_.data(), out_used_);
}

struct BlockDecompressor::Context {
  ZSTD_DCtx* dctx = nullptr;
  ~Context() { ZSTD_freeDCtx(dctx); }
};

BlockDecompressor::BlockDecompressor(std::FILE* file, std::string path)
    : file_(file), path_(std::move(path)), context_(std::make_unique<Context>()) {
  context_->dctx = ZSTD_createDCtx();
  if (context_->dctx == nullptr) fail("cannot create a zstd decompression context");
}

BlockDecompressor::~BlockDecompressor() = default;

void BlockDecompressor::fail(const std::string& what) const { throw LogError(path_ + ": " + what); }

bool BlockDecompressor::next_block() {
  std::array<std::uint8_t, kBlockHeaderBytes> header{};
  const std::size_t got = std::fread(header.data(), 1, header.size(), file_);
  if (got < header.size()) {
    if (std::ferror(file_)) fail(std::string("read error: ") + std::strerror(errno));
    torn_ = got > 0;
    return false;
  }
  const auto kind = static_cast<BlockKind>(header[0]);
  const std::uint32_t decoded = get_be32(header.data() + 4);
  const std::uint32_t stored = get_be32(header.data() + 8);
  const std::uint32_t rows = get_be32(header.data() + 12);
  const std::string where = " (compressed block at byte " + std::to_string(whole_bytes_) + ")";
  if ((kind != BlockKind::kBytes && kind != BlockKind::kRecords) || header[1] != 0 || header[2] != 0 ||
      header[3] != 0 || decoded > kMaxBlockBytes || stored > kMaxBlockBytes) {
    fail("damaged block header" + where);
  }
  if (kind == BlockKind::kRecords && (rows == 0 || decoded % rows != 0)) {
    fail("damaged records block: " + std::to_string(decoded) + " bytes in " + std::to_string(rows) + " rows" +
         where);
  }
  stored_.resize(stored);
  if (std::fread(stored_.data(), 1, stored, file_) < stored) {
    if (std::ferror(file_)) fail(std::string("read error: ") + std::strerror(errno));
    torn_ = true;  // the writer stopped inside this block
    return false;
  }
  std::vector<std::uint8_t>& target = kind == BlockKind::kRecords ? table_ : block_;
  target.resize(decoded);
  const std::size_t n = ZSTD_decompressDCtx(context_->dctx, target.data(), decoded, stored_.data(), stored);
  if (ZSTD_isError(n)) fail(std::string("damaged block: ") + ZSTD_getErrorName(n) + where);
  if (n != decoded)
    fail("damaged block: " + std::to_string(n) + " of " + std::to_string(decoded) + " bytes" + where);
  if (kind == BlockKind::kRecords) {
    block_.resize(decoded);
    from_table(table_.data(), decoded / rows, rows, block_.data());
  }
  block_begin_ = 0;
  whole_bytes_ += kBlockHeaderBytes + stored;
  return true;
}

std::size_t BlockDecompressor::read(std::span<std::uint8_t> out) {
  std::size_t copied = 0;
  while (copied < out.size() && !end_) {
    if (block_begin_ == block_.size()) {
      block_.clear();
      if (!next_block()) {
        end_ = true;
        break;
      }
      continue;
    }
    const std::size_t n = std::min(out.size() - copied, block_.size() - block_begin_);
    std::memcpy(out.data() + copied, block_.data() + block_begin_, n);
    block_begin_ += n;
    copied += n;
  }
  return copied;
}

}  // namespace cellguard::cyclelog
