#pragma once
/// Image files at the edge of the tools layer (OpenCV imgcodecs): PNG (8-bit RGB/grey, 16-bit
/// grey) and JPEG. Buffers are plain bytes, row-major, top row first, RGB order.
#include <cstdint>
#include <string>
#include <vector>

namespace rover::tools {

struct Image8 {
  int width{0};
  int height{0};
  int channels{3};                 ///< 1 (grey) or 3 (RGB)
  std::vector<std::uint8_t> data;  ///< width·height·channels bytes
};

struct Image16 {
  int width{0};
  int height{0};
  std::vector<std::uint16_t> data;  ///< grey, width·height values
};

/// Writes PNG or JPEG by the file's extension (.png, .jpg, .jpeg), atomically (temp + rename).
/// @throws std::runtime_error "path: cannot be written" or "path: unsupported image extension".
void WriteImage(const std::string& path, const Image8& image, int jpeg_quality = 90);
void WritePng16(const std::string& path, const Image16& image);
/// Encodes to PNG or JPEG bytes in memory (ext ".png" or ".jpg").
std::vector<std::uint8_t> EncodeImage(const Image8& image, const std::string& ext,
                                      int jpeg_quality = 90);
/// Reads PNG/JPEG as RGB (channels 3) or grey (channels 1, when `grey`).
/// @throws std::runtime_error "path: cannot be read as an image".
Image8 ReadImage(const std::string& path, bool grey = false);
Image16 ReadPng16(const std::string& path);

}  // namespace rover::tools
