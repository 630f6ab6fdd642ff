#include "sim/terrain/terrain_model.h"

#include <algorithm>
#include <cmath>

namespace rover::sim {

std::optional<Eigen::Vector2i> RasterGeometry::CellOf(const Eigen::Vector2d& p) const {
  if (!p.allFinite()) return std::nullopt;
  const double qx = p.x() / resolution_m, qy = p.y() / resolution_m;
  if (qx < 0.0 || qy < 0.0 || qx >= size_x || qy >= size_y) return std::nullopt;
  return Eigen::Vector2i(static_cast<int>(qx), static_cast<int>(qy));
}

double TerrainModel::HeightAt(const Eigen::Vector2d& p_m) const {
  if (grid.num_cells() == 0) return 0.0;
  // continuous coordinates with cell centres on integers, clamped to the centre lattice
  const double qx = std::clamp(p_m.x() / grid.resolution_m - 0.5, 0.0, grid.size_x - 1.0);
  const double qy = std::clamp(p_m.y() / grid.resolution_m - 0.5, 0.0, grid.size_y - 1.0);
  const int x0 = std::min(static_cast<int>(qx), std::max(grid.size_x - 2, 0));
  const int y0 = std::min(static_cast<int>(qy), std::max(grid.size_y - 2, 0));
  const int x1 = std::min(x0 + 1, grid.size_x - 1), y1 = std::min(y0 + 1, grid.size_y - 1);
  const double fx = qx - x0, fy = qy - y0;
  const double h00 = height_m[grid.Index(x0, y0)], h10 = height_m[grid.Index(x1, y0)];
  const double h01 = height_m[grid.Index(x0, y1)], h11 = height_m[grid.Index(x1, y1)];
  return (1 - fx) * (1 - fy) * h00 + fx * (1 - fy) * h10 + (1 - fx) * fy * h01 + fx * fy * h11;
}

std::optional<GroundClass> TerrainModel::ClassAt(const Eigen::Vector2d& p_m) const {
  const auto cell = grid.CellOf(p_m);
  if (!cell || ground_class.empty()) return std::nullopt;
  return static_cast<GroundClass>(ground_class[grid.Index(cell->x(), cell->y())]);
}

}  // namespace rover::sim
