#pragma once
/// Resampling a float raster (a DEM) onto another grid, and filling its no-data posts.
/// Pure functions of data: no I/O, no GDAL (tools/dem_io.cc reads the file and calls these).
///
/// Pixel convention: sample (c, r) of a FloatRaster sits at the continuous coordinate (c, r);
/// c grows along a row, r from row to row. No-data is NaN.
///
/// Bicubic interpolation is Keys' cubic convolution with a = −0.5 (R. Keys, "Cubic convolution
/// interpolation for digital image processing", IEEE Trans. ASSP 29(6), 1981): it passes through
/// the samples and reproduces polynomials up to degree 2 exactly. When the output is coarser than
/// the input the kernel is widened by the step (as GDAL's cubic resampling does) so that
/// downsampling averages instead of aliasing.
#include <cstddef>
#include <vector>

namespace rover::sim {

struct FloatRaster {
  int width{0};
  int height{0};
  std::vector<float> values;  ///< row-major, width·height samples; NaN = no data

  FloatRaster() = default;
  FloatRaster(int w, int h, float fill = 0.0f) : width(w), height(h), values(Size(w, h), fill) {}
  float at(int c, int r) const { return values[static_cast<std::size_t>(r) * width + c]; }
  float& at(int c, int r) { return values[static_cast<std::size_t>(r) * width + c]; }

 private:
  static std::size_t Size(int w, int h) { return static_cast<std::size_t>(w) * h; }
};

/// Keys' cubic convolution kernel (a = −0.5); zero for |t| ≥ 2.
double KeysCubic(double t);

/// The raster interpolated at continuous coordinates (x, y), samples clamped at the borders
/// (edge samples replicated). @pre no NaN in `src` (FillNoData first), width, height ≥ 1.
double SampleBicubic(const FloatRaster& src, double x, double y);

/// out(i, j) = the raster at (x0 + i·dx, y0 + j·dy), for i < out_width, j < out_height. A step
/// |dx| > 1 (downsampling) widens the kernel to |dx| samples per lobe; likewise for y. Borders
/// are clamped as in SampleBicubic. Separable: each output costs one row of kernel taps per axis.
/// @pre no NaN in `src`; out sizes ≥ 0; dx, dy non-zero and finite (demanded).
FloatRaster ResampleBicubic(const FloatRaster& src, int out_width, int out_height, double x0,
                            double y0, double dx, double dy);

/// Outcome of FillNoData().
struct FillReport {
  int filled{0};        ///< posts that were NaN and now hold a value
  int valid{0};         ///< posts that were valid before
  int max_distance{0};  ///< largest fill distance, in rings of 8-neighbours from valid data
};

/// Fills every NaN post from its neighbours, ring by ring outward from the valid data: a post
/// first reached in ring k takes the mean of its 8-neighbours that are valid or were filled in
/// rings < k. Linear in the number of posts. A raster without any valid post is left unchanged
/// (report.valid == 0).
FillReport FillNoData(FloatRaster* raster);

}  // namespace rover::sim
