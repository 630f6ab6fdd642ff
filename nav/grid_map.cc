#include "nav/grid_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "nav/demand.h"

namespace rover::nav {

GridMap::GridMap(const Eigen::Vector2d& origin_W, double resolution_m, int size_x, int size_y)
    : origin_W_(origin_W), resolution_m_(resolution_m), size_x_(size_x), size_y_(size_y) {
  ROVER_DEMAND(resolution_m > 0.0 && size_x >= 0 && size_y >= 0);
}

Eigen::Vector2i GridMap::UnboundedCellOf(const Eigen::Vector2d& p_W) const {
  const Eigen::Vector2d q = (p_W - origin_W_) / resolution_m_;
  return Eigen::Vector2i(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())));
}

std::optional<Eigen::Vector2i> GridMap::CellOf(const Eigen::Vector2d& p_W) const {
  if (!p_W.allFinite()) return std::nullopt;
  const Eigen::Vector2d q = (p_W - origin_W_) / resolution_m_;
  if (q.x() < 0.0 || q.y() < 0.0 || q.x() >= size_x_ || q.y() >= size_y_) return std::nullopt;
  return Eigen::Vector2i(static_cast<int>(q.x()), static_cast<int>(q.y()));
}

void GridMap::AddLayer(const std::string& name, float fill) {
  for (auto& [n, data] : layers_) {
    if (n == name) {
      data.assign(num_cells(), fill);
      return;
    }
  }
  layers_.emplace_back(name, std::vector<float>(num_cells(), fill));
}

bool GridMap::HasLayer(const std::string& name) const {
  for (const auto& [n, data] : layers_)
    if (n == name) return true;
  return false;
}

std::vector<float>& GridMap::layer(const std::string& name) {
  for (auto& [n, data] : layers_)
    if (n == name) return data;
  throw std::out_of_range("GridMap has no layer '" + name + "'");
}

const std::vector<float>& GridMap::layer(const std::string& name) const {
  return const_cast<GridMap*>(this)->layer(name);
}

std::vector<std::string> GridMap::layer_names() const {
  std::vector<std::string> names;
  for (const auto& [n, data] : layers_) names.push_back(n);
  return names;
}

float GridMap::at(const std::string& name, const Eigen::Vector2i& cell) const {
  ROVER_DEMAND(InBounds(cell));
  return layer(name)[Index(cell)];
}

float& GridMap::at(const std::string& name, const Eigen::Vector2i& cell) {
  ROVER_DEMAND(InBounds(cell));
  return layer(name)[Index(cell)];
}

std::optional<float> GridMap::Interpolate(const std::string& name,
                                          const Eigen::Vector2d& p_W) const {
  if (!p_W.allFinite() || size_x_ == 0 || size_y_ == 0) return std::nullopt;
  // continuous coordinates with cell centres on integers
  const Eigen::Vector2d q = (p_W - origin_W_) / resolution_m_ - Eigen::Vector2d::Constant(0.5);
  if (q.x() < -0.5 || q.y() < -0.5 || q.x() > size_x_ - 0.5 || q.y() > size_y_ - 0.5)
    return std::nullopt;
  const auto& data = layer(name);
  // clamp to the centre lattice so border cells interpolate to their own value
  const double qx = std::clamp(q.x(), 0.0, size_x_ - 1.0);
  const double qy = std::clamp(q.y(), 0.0, size_y_ - 1.0);
  const int x0 = std::min(static_cast<int>(qx), std::max(size_x_ - 2, 0));
  const int y0 = std::min(static_cast<int>(qy), std::max(size_y_ - 2, 0));
  const int x1 = std::min(x0 + 1, size_x_ - 1);
  const int y1 = std::min(y0 + 1, size_y_ - 1);
  const double fx = qx - x0, fy = qy - y0;
  const float v00 = data[Index(x0, y0)], v10 = data[Index(x1, y0)];
  const float v01 = data[Index(x0, y1)], v11 = data[Index(x1, y1)];
  if (std::isnan(v00) || std::isnan(v10) || std::isnan(v01) || std::isnan(v11)) return std::nullopt;
  const double v = (1 - fx) * (1 - fy) * v00 + fx * (1 - fy) * v10 + (1 - fx) * fy * v01 +
                   fx * fy * v11;
  return static_cast<float>(v);
}

}  // namespace rover::nav
