#pragma once
/// An 8-bit RGB image as every terrain classifier takes it: row-major, top row first, 3 bytes per
/// pixel in R, G, B order (the layout sim's camera produces). Header-only and free of OpenCV so
/// that any perception target can take it.
#include <cstdint>
#include <string>
#include <vector>

namespace rover::perception {

struct RgbImage {
  int width{0};
  int height{0};
  std::vector<std::uint8_t> data;  ///< width·height·3 bytes

  /// True when the buffer holds exactly width·height·3 bytes of a non-empty image.
  bool valid() const {
    return width > 0 && height > 0 &&
           data.size() == static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3u;
  }
  /// "640×480 (921600 bytes)" for error messages.
  std::string Describe() const {
    return std::to_string(width) + "x" + std::to_string(height) + " (" +
           std::to_string(data.size()) + " bytes)";
  }
};

}  // namespace rover::perception
