// Reading DEMs through GDAL: the file's facts (DemInfo) and a crop resampled onto a scene raster
// (sim::BaseHeights). GDAL stays in this file; the resampling and no-data filling are the pure
// functions of sim/terrain/resample.h.
#include "tools/dem_io.h"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "sim/terrain/resample.h"

namespace rover::tools {
namespace {

namespace fs = std::filesystem;

// GDAL's messages while in scope, collected instead of printed
class GdalErrorCapture {
 public:
  GdalErrorCapture() {
    CPLErrorReset();
    CPLPushErrorHandlerEx(&GdalErrorCapture::Handler, this);
  }
  ~GdalErrorCapture() { CPLPopErrorHandler(); }
  GdalErrorCapture(const GdalErrorCapture&) = delete;
  GdalErrorCapture& operator=(const GdalErrorCapture&) = delete;

  std::string message() const { return messages_.empty() ? "no reason given" : messages_; }

 private:
  static void CPL_STDCALL Handler(CPLErr level, CPLErrorNum, const char* text) {
    auto* self = static_cast<GdalErrorCapture*>(CPLGetErrorHandlerUserData());
    if (self == nullptr || level < CE_Failure || text == nullptr) return;
    if (!self->messages_.empty()) self->messages_ += "; ";
    self->messages_ += text;
  }
  std::string messages_;
};

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};

// an open DEM with everything needed to turn its samples into metres
struct OpenDem {
  std::string path;
  std::unique_ptr<GDALDataset, DatasetCloser> dataset;
  GDALRasterBand* band{nullptr};  // owned by dataset
  int width{0}, height{0};
  double pixel_x_m{0.0}, pixel_y_m{0.0};
  std::optional<double> nodata;
  double scale{1.0}, offset{0.0};  // band value → metres
  std::string projection_wkt;

  double extent_x_m() const { return width * pixel_x_m; }
  double extent_y_m() const { return height * pixel_y_m; }
};

[[noreturn]] void Unreadable(const std::string& path, const std::string& why) {
  throw std::runtime_error(path + ": GDAL cannot read this file (" + why + ")");
}

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

OpenDem Open(const std::string& path) {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error(path + ": no such file");
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error(path + ": not a regular file");

  OpenDem dem;
  dem.path = path;
  GdalErrorCapture errors;
  dem.dataset.reset(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!dem.dataset) Unreadable(path, errors.message());
  if (dem.dataset->GetRasterCount() < 1) Unreadable(path, "it holds no raster band");
  dem.band = dem.dataset->GetRasterBand(1);
  dem.width = dem.dataset->GetRasterXSize();
  dem.height = dem.dataset->GetRasterYSize();
  if (dem.width < 1 || dem.height < 1) Unreadable(path, "the raster is empty");

  // georeferencing: north-up, pixel size in projection metres
  double gt[6];
  if (dem.dataset->GetGeoTransform(gt) != CE_None)
    throw std::runtime_error(path +
                             ": no georeferencing (the pixel size in metres is unknown); a DEM "
                             "needs a projected coordinate system");
  if (gt[2] != 0.0 || gt[4] != 0.0)
    throw std::runtime_error(path + ": the raster is rotated (geotransform terms " + Num(gt[2]) +
                             ", " + Num(gt[4]) + "); only north-up DEMs are supported");
  double metres_per_unit = 1.0;
  if (const OGRSpatialReference* srs = dem.dataset->GetSpatialRef(); srs != nullptr) {
    if (srs->IsGeographic())
      throw std::runtime_error(path +
                               ": the DEM is in geographic coordinates (degrees); reproject it "
                               "to a metric projection first (e.g. gdalwarp -t_srs)");
    metres_per_unit = srs->GetLinearUnits();
    char* wkt = nullptr;
    if (srs->exportToWkt(&wkt) == OGRERR_NONE && wkt != nullptr) dem.projection_wkt = wkt;
    CPLFree(wkt);
  }
  dem.pixel_x_m = std::abs(gt[1]) * metres_per_unit;
  dem.pixel_y_m = std::abs(gt[5]) * metres_per_unit;
  if (!(dem.pixel_x_m > 0.0) || !(dem.pixel_y_m > 0.0) || !std::isfinite(dem.pixel_x_m) ||
      !std::isfinite(dem.pixel_y_m))
    throw std::runtime_error(path + ": pixel size " + Num(gt[1]) + " x " + Num(gt[5]) +
                             " is not a positive length");

  // sample values: no-data, scale and offset, vertical unit
  int has = 0;
  const double nd = dem.band->GetNoDataValue(&has);
  if (has) dem.nodata = nd;
  int has_scale = 0, has_offset = 0;
  const double scale = dem.band->GetScale(&has_scale);
  const double offset = dem.band->GetOffset(&has_offset);
  if (has_scale && scale != 0.0) dem.scale = scale;
  if (has_offset) dem.offset = offset;
  std::string unit = dem.band->GetUnitType() ? dem.band->GetUnitType() : "";
  std::transform(unit.begin(), unit.end(), unit.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (unit == "ft" || unit == "foot" || unit == "feet" || unit == "us-ft") {
    dem.scale *= 0.3048;
    dem.offset *= 0.3048;
  } else if (unit == "km" || unit == "kilometre" || unit == "kilometer") {
    dem.scale *= 1000.0;
    dem.offset *= 1000.0;
  }
  return dem;
}

// reads a window as metres; no-data (the band's value, NaN, ±inf, or the ±3.4e38 special
// constants of PDS/ISIS products) becomes NaN
sim::FloatRaster ReadWindow(const OpenDem& dem, int c0, int r0, int w, int h) {
  sim::FloatRaster out(w, h);
  GdalErrorCapture errors;
  if (dem.band->RasterIO(GF_Read, c0, r0, w, h, out.values.data(), w, h, GDT_Float32, 0, 0,
                         nullptr) != CE_None)
    Unreadable(dem.path, errors.message());
  const float nodata_f = dem.nodata ? static_cast<float>(*dem.nodata) : 0.0f;
  const bool nodata_nan = dem.nodata && std::isnan(*dem.nodata);
  for (float& v : out.values) {
    const bool missing =
        !std::isfinite(v) || std::abs(v) > 1e30f || (dem.nodata && !nodata_nan && v == nodata_f);
    v = missing ? std::numeric_limits<float>::quiet_NaN()
                : static_cast<float>(dem.offset + dem.scale * v);
  }
  return out;
}

}  // namespace

DemInfo ReadDemInfo(const std::string& path) {
  const OpenDem dem = Open(path);
  DemInfo info;
  info.path = path;
  info.driver = dem.dataset->GetDriver() ? dem.dataset->GetDriver()->GetDescription() : "";
  info.width_px = dem.width;
  info.height_px = dem.height;
  info.pixel_size_x_m = dem.pixel_x_m;
  info.pixel_size_y_m = dem.pixel_y_m;
  info.projection_wkt = dem.projection_wkt;

  // min, max and no-data over every post, a strip of rows at a time
  constexpr int kStripRows = 256;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::size_t missing = 0;
  for (int r0 = 0; r0 < dem.height; r0 += kStripRows) {
    const int rows = std::min(kStripRows, dem.height - r0);
    const sim::FloatRaster strip = ReadWindow(dem, 0, r0, dem.width, rows);
    for (float v : strip.values) {
      if (std::isnan(v)) {
        ++missing;
        continue;
      }
      lo = std::min(lo, static_cast<double>(v));
      hi = std::max(hi, static_cast<double>(v));
    }
  }
  const double posts = static_cast<double>(dem.width) * dem.height;
  if (missing == static_cast<std::size_t>(posts))
    throw std::runtime_error(path + ": no valid elevation post (every post is NoData)");
  info.min_elevation_m = lo;
  info.max_elevation_m = hi;
  info.nodata_fraction = missing / posts;
  return info;
}

sim::BaseHeights LoadBaseDem(const sim::BaseDemSpec& spec_dem, const sim::SceneSpec& spec) {
  const OpenDem dem = Open(spec_dem.path);
  const std::string& path = spec_dem.path;

  // the crop in metres from the DEM's upper-left corner; zero size runs to the DEM's edges
  const double x0 = spec_dem.crop_m[0], y0 = spec_dem.crop_m[1];
  const double cw = spec_dem.crop_m[2] > 0 ? spec_dem.crop_m[2] : dem.extent_x_m() - x0;
  const double ch = spec_dem.crop_m[3] > 0 ? spec_dem.crop_m[3] : dem.extent_y_m() - y0;
  const double tol_x = 1e-6 * dem.extent_x_m(), tol_y = 1e-6 * dem.extent_y_m();
  if (x0 < 0 || y0 < 0 || !(cw > 0) || !(ch > 0) || x0 + cw > dem.extent_x_m() + tol_x ||
      y0 + ch > dem.extent_y_m() + tol_y)
    throw std::runtime_error(path + ": base_dem.crop_m: [" + Num(x0) + ", " + Num(y0) + ", " +
                             Num(cw) + ", " + Num(ch) + "] reaches outside the DEM (" +
                             Num(dem.extent_x_m()) + " x " + Num(dem.extent_y_m()) +
                             " m); allowed: X0 >= 0, Y0 >= 0, X0 + W <= " + Num(dem.extent_x_m()) +
                             ", Y0 + H <= " + Num(dem.extent_y_m()));
  if (spec.size_x_m > cw + tol_x || spec.size_y_m > ch + tol_y)
    throw std::runtime_error(path + ": size_x_m, size_y_m: the scene (" + Num(spec.size_x_m) +
                             " x " + Num(spec.size_y_m) + " m) is larger than the DEM crop (" +
                             Num(cw) + " x " + Num(ch) + " m); allowed: at most the crop");

  // scene cell centres in DEM pixel coordinates; the scene's south-west corner is the crop's
  // lower-left corner and the scene's y (north) runs against the DEM's rows
  const int nx = spec.raster_size_x(), ny = spec.raster_size_y();
  const double res = spec.resolution_m;
  const double dx = res / dem.pixel_x_m, dy = -res / dem.pixel_y_m;
  const double col0 = (x0 + 0.5 * res) / dem.pixel_x_m - 0.5;
  const double row0 = (y0 + ch - 0.5 * res) / dem.pixel_y_m - 0.5;
  const double col_last = col0 + (nx - 1) * dx, row_last = row0 + (ny - 1) * dy;

  // the window the kernel reads: the crop plus its reach, inside the DEM
  const double reach_x = 2.0 * std::max(1.0, std::abs(dx)) + 1.0;
  const double reach_y = 2.0 * std::max(1.0, std::abs(dy)) + 1.0;
  const int c0 = std::clamp(static_cast<int>(std::floor(col0 - reach_x)), 0, dem.width - 1);
  const int c1 = std::clamp(static_cast<int>(std::ceil(col_last + reach_x)), 0, dem.width - 1);
  const int r0 = std::clamp(static_cast<int>(std::floor(row_last - reach_y)), 0, dem.height - 1);
  const int r1 = std::clamp(static_cast<int>(std::ceil(row0 + reach_y)), 0, dem.height - 1);
  sim::FloatRaster window = ReadWindow(dem, c0, r0, c1 - c0 + 1, r1 - r0 + 1);

  // heights relative to the window's lowest post keep float precision on datums like −4500 m
  double reference = std::numeric_limits<double>::infinity();
  for (float v : window.values)
    if (!std::isnan(v)) reference = std::min(reference, static_cast<double>(v));
  if (!std::isfinite(reference))
    throw std::runtime_error(path + ": base_dem.crop_m: the crop [" + Num(x0) + ", " + Num(y0) +
                             ", " + Num(cw) + ", " + Num(ch) +
                             "] holds no valid elevation post (all NoData)");
  for (float& v : window.values)
    if (!std::isnan(v)) v = static_cast<float>(v - reference);
  sim::FillNoData(&window);

  // bicubic onto the scene raster, then the minimum becomes height 0
  sim::FloatRaster heights = sim::ResampleBicubic(window, nx, ny, col0 - c0, row0 - r0, dx, dy);
  const float lowest = *std::min_element(heights.values.begin(), heights.values.end());
  for (float& v : heights.values) v -= lowest;

  sim::BaseHeights base;
  base.grid.resolution_m = res;
  base.grid.size_x = nx;
  base.grid.size_y = ny;
  base.height_m = std::move(heights.values);
  base.elevation_offset_m = reference + lowest;
  return base;
}

}  // namespace rover::tools
