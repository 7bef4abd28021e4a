#pragma once
// Files and encodings as bytes, for the cycle log's tests.

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/labcomm/labcomm.hpp"

namespace cellguard::cyclelog::testing {

inline std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

// The LabComm encoding is the bit pattern of every field (doubles as IEEE-754 bits), so equal encodings
// mean bit-identical values.
template <class T>
std::vector<std::uint8_t> encoding(const T& value) {
  std::vector<std::uint8_t> bytes(labcomm::encoded_size(value));
  const auto r = labcomm::encode_value(value, bytes);
  EXPECT_TRUE(r.ok());
  bytes.resize(r.size);
  return bytes;
}

}  // namespace cellguard::cyclelog::testing
