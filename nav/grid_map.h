#pragma once
/// GridMap: named float layers over an axis-aligned rectangle of the world plane (after
/// ANYbotics' grid_map, without its circular-buffer indexing, which perception's moving maps do
/// themselves).
///
/// Geometry: cell (ix, iy) covers [origin.x + ix·res, origin.x + (ix+1)·res) ×
/// [origin.y + iy·res, origin.y + (iy+1)·res); ix grows east (+x), iy north (+y). Storage is
/// row-major: Index(ix, iy) = iy·size_x + ix.
///
/// Layer conventions used across rovernav:
///  - occupancy / cost layers follow ROS OccupancyGrid: 0 free … 100 lethal, kUnknownCost (−1)
///    unknown;
///  - metric layers (elevation_m, variance_m2, …) use NaN for "no data".
#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rover::nav {

inline constexpr float kFreeCost = 0.0f;
inline constexpr float kLethalCost = 100.0f;
inline constexpr float kUnknownCost = -1.0f;
inline constexpr float kNoData = std::numeric_limits<float>::quiet_NaN();

class GridMap {
 public:
  GridMap() = default;
  /// @pre resolution_m > 0, size_x >= 0, size_y >= 0 (demanded).
  GridMap(const Eigen::Vector2d& origin_W, double resolution_m, int size_x, int size_y);

  const Eigen::Vector2d& origin_W() const { return origin_W_; }
  double resolution_m() const { return resolution_m_; }
  int size_x() const { return size_x_; }
  int size_y() const { return size_y_; }
  int num_cells() const { return size_x_ * size_y_; }
  /// Extent of the map in metres (x, y).
  Eigen::Vector2d length_m() const { return Eigen::Vector2d(size_x_, size_y_) * resolution_m_; }

  bool InBounds(const Eigen::Vector2i& cell) const {
    return cell.x() >= 0 && cell.y() >= 0 && cell.x() < size_x_ && cell.y() < size_y_;
  }
  bool Contains(const Eigen::Vector2d& p_W) const { return CellOf(p_W).has_value(); }
  /// The cell holding p_W; std::nullopt outside the map.
  std::optional<Eigen::Vector2i> CellOf(const Eigen::Vector2d& p_W) const;
  /// The cell holding p_W even outside the map (may be out of bounds).
  Eigen::Vector2i UnboundedCellOf(const Eigen::Vector2d& p_W) const;
  Eigen::Vector2d CenterOf(const Eigen::Vector2i& cell) const {
    return origin_W_ + (cell.cast<double>() + Eigen::Vector2d::Constant(0.5)) * resolution_m_;
  }
  int Index(int ix, int iy) const { return iy * size_x_ + ix; }
  int Index(const Eigen::Vector2i& cell) const { return Index(cell.x(), cell.y()); }
  Eigen::Vector2i CellOfIndex(int index) const {
    return Eigen::Vector2i(index % size_x_, index / size_x_);
  }

  /// Adds (or resets) a layer filled with `fill`.
  void AddLayer(const std::string& name, float fill = kNoData);
  bool HasLayer(const std::string& name) const;
  /// @throws std::out_of_range naming the layer when it does not exist.
  std::vector<float>& layer(const std::string& name);
  const std::vector<float>& layer(const std::string& name) const;
  std::vector<std::string> layer_names() const;

  /// Value of `name` at a cell. @pre InBounds(cell) (demanded).
  float at(const std::string& name, const Eigen::Vector2i& cell) const;
  float& at(const std::string& name, const Eigen::Vector2i& cell);

  /// Bilinear interpolation of a metric layer at p_W between cell centres; std::nullopt outside
  /// the map or where a neighbour is NaN.
  std::optional<float> Interpolate(const std::string& name, const Eigen::Vector2d& p_W) const;

 private:
  Eigen::Vector2d origin_W_{0.0, 0.0};
  double resolution_m_{1.0};
  int size_x_{0};
  int size_y_{0};
  std::vector<std::pair<std::string, std::vector<float>>> layers_;
};

}  // namespace rover::nav
