#pragma once
/// Drawing nav's grids and paths into images for `rover plan` and `rover waypoints`.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "nav/grid_map.h"
#include "nav/path.h"
#include "tools/image_io.h"

namespace rover::tools {

/// A cost layer as an RGB image, north up, `scale` pixels per cell: free white … lethal black,
/// unknown grey (nav::CostToGreyImage).
Image8 CostImage(const nav::GridMap& map, const std::string& layer, int scale);

using Rgb = std::array<std::uint8_t, 3>;

/// Draws a polyline in world coordinates onto an image made by CostImage(map, …, scale).
void DrawPath(const nav::GridMap& map, int scale, const nav::Path2& path_W, const Rgb& colour,
              int thickness_px, Image8* image);

/// Draws a filled disc (radius in pixels) at a world point.
void DrawDot(const nav::GridMap& map, int scale, const Eigen::Vector2d& p_W, int radius_px,
             const Rgb& colour, Image8* image);

/// A scale that makes the image roughly `target_px` wide, clamped to [1, 8].
int ScaleFor(const nav::GridMap& map, int target_px = 1200);

}  // namespace rover::tools
