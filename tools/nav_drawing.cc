#include "tools/nav_drawing.h"

#include <algorithm>
#include <cmath>

#include "nav/map_server.h"

namespace rover::tools {
namespace {

// pixel (column, row) of a world point; rows grow south
Eigen::Vector2d Pixel(const nav::GridMap& map, int scale, const Eigen::Vector2d& p_W) {
  const Eigen::Vector2d q = (p_W - map.origin_W()) / map.resolution_m() * scale;
  return {q.x(), map.size_y() * scale - q.y()};
}

void Put(Image8* image, int x, int y, const Rgb& c) {
  if (x < 0 || y < 0 || x >= image->width || y >= image->height) return;
  std::uint8_t* px = &image->data[(static_cast<std::size_t>(y) * image->width + x) * 3];
  px[0] = c[0];
  px[1] = c[1];
  px[2] = c[2];
}

}  // namespace

int ScaleFor(const nav::GridMap& map, int target_px) {
  return std::clamp(target_px / std::max(1, map.size_x()), 1, 8);
}

Image8 CostImage(const nav::GridMap& map, const std::string& layer, int scale) {
  const auto grey = nav::CostToGreyImage(map, layer);
  Image8 image;
  image.width = map.size_x() * scale;
  image.height = map.size_y() * scale;
  image.channels = 3;
  image.data.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t g = grey[(y / scale) * map.size_x() + x / scale];
      Put(&image, x, y, {g, g, g});
    }
  return image;
}

void DrawDot(const nav::GridMap& map, int scale, const Eigen::Vector2d& p_W, int radius_px,
             const Rgb& colour, Image8* image) {
  const Eigen::Vector2d c = Pixel(map, scale, p_W);
  for (int dy = -radius_px; dy <= radius_px; ++dy)
    for (int dx = -radius_px; dx <= radius_px; ++dx)
      if (dx * dx + dy * dy <= radius_px * radius_px)
        Put(image, static_cast<int>(std::floor(c.x())) + dx,
            static_cast<int>(std::floor(c.y())) + dy, colour);
}

void DrawPath(const nav::GridMap& map, int scale, const nav::Path2& path_W, const Rgb& colour,
              int thickness_px, Image8* image) {
  const int r = std::max(0, thickness_px / 2);
  for (std::size_t i = 1; i < path_W.size(); ++i) {
    const Eigen::Vector2d a = Pixel(map, scale, path_W[i - 1]), b = Pixel(map, scale, path_W[i]);
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm())));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / n);
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
          Put(image, static_cast<int>(std::floor(p.x())) + dx,
              static_cast<int>(std::floor(p.y())) + dy, colour);
    }
  }
}

}  // namespace rover::tools
