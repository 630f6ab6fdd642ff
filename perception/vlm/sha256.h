#pragma once
/// SHA-256 (FIPS 180-4), for cache keys. Small and dependency-free so that the VLM target does not
/// need OpenSSL.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace rover::perception {

class Sha256 {
 public:
  Sha256();
  void Update(const void* data, std::size_t size);
  void Update(std::string_view text) { Update(text.data(), text.size()); }
  /// The digest; the object must not be updated afterwards.
  std::array<std::uint8_t, 32> Finish();
  /// Finish() as 64 lowercase hex digits.
  std::string FinishHex();

 private:
  void Block(const std::uint8_t* block);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_{0};
  std::uint64_t length_bytes_{0};
};

}  // namespace rover::perception
