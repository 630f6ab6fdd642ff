#pragma once
/// Least-squares planes fitted over a square window around every cell of a height raster, in
/// O(1) per cell from summed-area tables (Crow 1984) of the moments of the valid cells. The
/// costmap (slope, roughness) and the geometric classifier (local height spread, plane
/// inclinations) are both built on it.
///
/// For the cell c = (ix, iy) and the window W(c) = {|i − ix| ≤ r, |j − iy| ≤ r} ∩ raster, the
/// plane z = z0 + gx·(x − x_c) + gy·(y − y_c) minimises the squared residuals over the cells of
/// W(c) whose height is finite (NaN = no data).
#include <vector>

namespace rover::perception {

struct WindowPlaneFit {
  int size_x{0};
  int size_y{0};
  std::vector<int> count;       ///< valid cells in the window
  std::vector<float> z0_m;      ///< plane height at the cell centre; NaN without a fit
  std::vector<float> gx;        ///< dz/dx of the plane (east), NaN without a fit
  std::vector<float> gy;        ///< dz/dy of the plane (north), NaN without a fit
  std::vector<float> rms_m;     ///< root-mean-square residual to the plane, NaN without a fit
  std::vector<float> stddev_m;  ///< standard deviation of the raw heights in the window (no
                                ///< detrending), NaN when count < 2
};

/// Fits the planes. A cell gets a plane when at least max(3, min_points) cells of its window
/// are valid and they are not collinear.
/// @pre height_m.size() == size_x·size_y, resolution_m > 0, radius_cells ≥ 1 (demanded).
WindowPlaneFit FitWindowPlanes(const std::vector<float>& height_m, int size_x, int size_y,
                               double resolution_m, int radius_cells, int min_points);

/// Slope angle of a plane with gradient (gx, gy), radians.
double SlopeRad(double gx, double gy);

}  // namespace rover::perception
