// SHA-256 (FIPS 180-4), used to fingerprint the resolved deck stored in every snapshot.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace segdem {

// Incremental hasher: update() any number of times, then digest() once.
class Sha256 {
public:
  Sha256();
  void update(std::string_view bytes);
  std::array<std::uint8_t, 32> digest(); // finishes the hash; the object is spent afterwards

private:
  void compress(const std::uint8_t* block);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buf_{};
  std::size_t buf_len_ = 0;
  std::uint64_t total_bytes_ = 0;
};

// Lower-case hex digest of `bytes` (64 characters).
std::string sha256_hex(std::string_view bytes);

} // namespace segdem
