// PDS3 / GDAL rasters and PNG/JPEG files as 8-bit RGB images for the terrain classifiers.
#include "tools/navcam_io.h"

#include <gdal_priv.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "tools/image_io.h"

namespace rover::tools {

namespace {

namespace fs = std::filesystem;

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

perception::RgbImage ReadGdalImage(const std::string& path) {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error(path + ": no such file");
  CPLPushErrorHandler(CPLQuietErrorHandler);
  std::unique_ptr<GDALDataset, DatasetCloser> ds(
      GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  const std::string gdal_message = CPLGetLastErrorMsg();
  CPLPopErrorHandler();
  if (!ds)
    throw std::runtime_error(path + ": GDAL cannot read this file (" +
                             (gdal_message.empty() ? "unknown format" : gdal_message) + ")");
  if (ds->GetRasterCount() < 1) throw std::runtime_error(path + ": holds no raster band");
  const int w = ds->GetRasterXSize(), h = ds->GetRasterYSize();
  if (w < 1 || h < 1 || static_cast<long long>(w) * h > 64LL * 1024 * 1024)
    throw std::runtime_error(path + ": raster size " + std::to_string(w) + "x" + std::to_string(h) +
                             " is outside 1..64 Mpx");
  // band 1 as floats
  std::vector<float> v(static_cast<std::size_t>(w) * h);
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (band->RasterIO(GF_Read, 0, 0, w, h, v.data(), w, h, GDT_Float32, 0, 0) != CE_None)
    throw std::runtime_error(path + ": GDAL cannot read the pixels of band 1");
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  // percentile stretch over the valid samples
  std::vector<float> valid;
  valid.reserve(v.size());
  for (float x : v)
    if (std::isfinite(x) && !(has_nodata && x == static_cast<float>(nodata))) valid.push_back(x);
  if (valid.empty()) throw std::runtime_error(path + ": band 1 has no valid samples");
  auto at = [&](double q) {
    const std::size_t k = static_cast<std::size_t>(q * (valid.size() - 1));
    std::nth_element(valid.begin(), valid.begin() + k, valid.end());
    return valid[k];
  };
  const float lo = at(0.005), hi = at(0.995);
  const float span = hi > lo ? hi - lo : 1.0f;
  perception::RgbImage img;
  img.width = w;
  img.height = h;
  img.data.resize(v.size() * 3);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const float t = std::isfinite(v[i]) ? std::clamp((v[i] - lo) / span, 0.0f, 1.0f) : 0.0f;
    const auto b = static_cast<std::uint8_t>(std::lround(255.0f * t));
    img.data[3 * i] = img.data[3 * i + 1] = img.data[3 * i + 2] = b;
  }
  return img;
}

perception::RgbImage ReadClassifierImage(const std::string& path) {
  const std::string ext = Lower(fs::path(path).extension().string());
  if (ext == ".img") return ReadGdalImage(path);
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg")
    throw std::runtime_error(path + ": unsupported image type '" + ext +
                             "' (expected .png, .jpg, .jpeg or a PDS3 .IMG)");
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error(path + ": no such file");
  const Image8 raw = ReadImage(path);
  perception::RgbImage img;
  img.width = raw.width;
  img.height = raw.height;
  if (raw.channels == 3) {
    img.data = raw.data;
  } else {
    img.data.resize(raw.data.size() * 3);
    for (std::size_t i = 0; i < raw.data.size(); ++i)
      img.data[3 * i] = img.data[3 * i + 1] = img.data[3 * i + 2] = raw.data[i];
  }
  return img;
}

}  // namespace rover::tools
