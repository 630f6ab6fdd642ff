// DEM reading through GDAL: the real Mars and Moon DEMs of ../shared/data/real (figures from
// their README, which quotes gdalinfo), and small synthetic GeoTIFFs written here with known
// heights, holes and georeferencing.
#include "tools/dem_io.h"

#include <doctest/doctest.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace rover::tools {
namespace {

namespace fs = std::filesystem;

const std::string kGale = std::string(ROVER_REAL_DATA_DIR) + "/gale_crater_1m_dem.tif";
const std::string kGalePds = std::string(ROVER_REAL_DATA_DIR) + "/gale_crater_1m_dem_pds3.IMG";
const std::string kMoon = std::string(ROVER_REAL_DATA_DIR) + "/moon_shoemaker_5m_dem.tif";

// a fresh temp directory, removed at the end of the test
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("rover_dem_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  static inline int counter = 0;
};

// writes a Float32 GeoTIFF: value(c, r) for column c, row r (row 0 north)
template <class F>
void WriteGeoTiff(const std::string& path, int w, int h, double px, double py, F value,
                  std::optional<double> nodata, const std::string& proj4) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  REQUIRE(driver != nullptr);
  GDALDataset* ds = driver->Create(path.c_str(), w, h, 1, GDT_Float32, nullptr);
  REQUIRE(ds != nullptr);
  double gt[6] = {1000.0, px, 0.0, 5000.0, 0.0, -py};
  ds->SetGeoTransform(gt);
  OGRSpatialReference srs;
  REQUIRE(srs.importFromProj4(proj4.c_str()) == OGRERR_NONE);
  ds->SetSpatialRef(&srs);
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (nodata) band->SetNoDataValue(*nodata);
  std::vector<float> data(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) data[static_cast<std::size_t>(r) * w + c] = value(c, r);
  REQUIRE(band->RasterIO(GF_Write, 0, 0, w, h, data.data(), w, h, GDT_Float32, 0, 0, nullptr) ==
          CE_None);
  GDALClose(ds);
}

const char* kMarsEqc = "+proj=eqc +lat_ts=0 +lon_0=0 +R=3396190 +units=m +no_defs";

sim::SceneSpec Scene(double sx, double sy, double res) {
  sim::SceneSpec s;
  s.size_x_m = sx;
  s.size_y_m = sy;
  s.resolution_m = res;
  return s;
}

sim::BaseDemSpec Dem(const std::string& path, std::array<double, 4> crop = {0, 0, 0, 0}) {
  sim::BaseDemSpec d;
  d.path = path;
  d.crop_m = crop;
  return d;
}

double Min(const std::vector<float>& v) { return *std::min_element(v.begin(), v.end()); }
double Max(const std::vector<float>& v) { return *std::max_element(v.begin(), v.end()); }

}  // namespace

TEST_CASE("ReadDemInfo reports the Gale crater GeoTIFF as gdalinfo does") {
  const DemInfo info = ReadDemInfo(kGale);
  CHECK(info.driver == "GTiff");
  CHECK(info.width_px == 348);
  CHECK(info.height_px == 337);
  CHECK(info.pixel_size_x_m == doctest::Approx(1.0).epsilon(1e-3));
  CHECK(info.pixel_size_y_m == doctest::Approx(1.0).epsilon(1e-3));
  CHECK(std::abs(info.min_elevation_m - -4472.7) < 0.06);
  CHECK(std::abs(info.max_elevation_m - -4437.9) < 0.06);
  CHECK(info.nodata_fraction >= 0.0);
  CHECK(info.nodata_fraction < 0.05);
  CHECK(info.projection_wkt.find("PROJCS") != std::string::npos);
}

TEST_CASE("The PDS3 IMG of Gale crater reads with the same size, pixel and elevations") {
  const DemInfo tif = ReadDemInfo(kGale);
  const DemInfo pds = ReadDemInfo(kGalePds);
  CHECK(pds.driver == "PDS");
  CHECK(pds.width_px == tif.width_px);
  CHECK(pds.height_px == tif.height_px);
  CHECK(pds.pixel_size_x_m == doctest::Approx(tif.pixel_size_x_m).epsilon(1e-6));
  CHECK(pds.pixel_size_y_m == doctest::Approx(tif.pixel_size_y_m).epsilon(1e-6));
  CHECK(pds.min_elevation_m == doctest::Approx(tif.min_elevation_m).epsilon(1e-9));
  CHECK(pds.max_elevation_m == doctest::Approx(tif.max_elevation_m).epsilon(1e-9));
  CHECK(pds.nodata_fraction == doctest::Approx(tif.nodata_fraction).epsilon(1e-9));
}

TEST_CASE("ReadDemInfo reports the Shoemaker (Moon) DEM with its NaN NoData") {
  const DemInfo info = ReadDemInfo(kMoon);
  CHECK(info.driver == "GTiff");
  CHECK(info.width_px == 256);
  CHECK(info.height_px == 256);
  CHECK(info.pixel_size_x_m == doctest::Approx(5.0).epsilon(1e-3));
  CHECK(info.pixel_size_y_m == doctest::Approx(5.0).epsilon(1e-3));
  CHECK(std::abs(info.min_elevation_m - 467.7) < 0.06);
  CHECK(std::abs(info.max_elevation_m - 593.4) < 0.06);
}

TEST_CASE("LoadBaseDem at the DEM's own resolution keeps every post of Gale crater") {
  const DemInfo info = ReadDemInfo(kGale);
  const sim::BaseHeights base = LoadBaseDem(Dem(kGale), Scene(348, 337, 1.0));
  CHECK(base.grid.size_x == 348);
  CHECK(base.grid.size_y == 337);
  CHECK(base.grid.resolution_m == doctest::Approx(1.0));
  REQUIRE(base.height_m.size() == 348u * 337u);
  CHECK(Min(base.height_m) == doctest::Approx(0.0));
  CHECK(base.elevation_offset_m == doctest::Approx(info.min_elevation_m).epsilon(1e-7));
  CHECK(base.elevation_offset_m + Max(base.height_m) ==
        doctest::Approx(info.max_elevation_m).epsilon(1e-7));
  CHECK(std::all_of(base.height_m.begin(), base.height_m.end(),
                    [](float h) { return std::isfinite(h); }));
}

TEST_CASE("LoadBaseDem gives the same heights from the PDS3 IMG and the GeoTIFF") {
  const sim::SceneSpec scene = Scene(60, 40, 0.1);
  const auto crop = std::array<double, 4>{100, 150, 60, 40};
  const sim::BaseHeights tif = LoadBaseDem(Dem(kGale, crop), scene);
  const sim::BaseHeights pds = LoadBaseDem(Dem(kGalePds, crop), scene);
  REQUIRE(tif.height_m.size() == pds.height_m.size());
  CHECK(tif.grid.size_x == 600);
  CHECK(tif.grid.size_y == 400);
  CHECK(tif.elevation_offset_m == doctest::Approx(pds.elevation_offset_m).epsilon(1e-9));
  double worst = 0.0;
  for (std::size_t i = 0; i < tif.height_m.size(); ++i)
    worst = std::max(worst, static_cast<double>(std::abs(tif.height_m[i] - pds.height_m[i])));
  CHECK(worst < 1e-4);
}

TEST_CASE("LoadBaseDem upsamples the Moon DEM to 0.1 m within the DEM's range") {
  const DemInfo info = ReadDemInfo(kMoon);
  const sim::BaseHeights base = LoadBaseDem(Dem(kMoon, {400, 600, 50, 30}), Scene(50, 30, 0.1));
  CHECK(base.grid.size_x == 500);
  CHECK(base.grid.size_y == 300);
  CHECK(base.elevation_offset_m >= info.min_elevation_m - 0.5);
  CHECK(base.elevation_offset_m + Max(base.height_m) <= info.max_elevation_m + 0.5);
  CHECK(Max(base.height_m) > 0.1);  // real relief, not a constant
  CHECK(std::all_of(base.height_m.begin(), base.height_m.end(),
                    [](float h) { return std::isfinite(h); }));
}

TEST_CASE("LoadBaseDem maps the crop's south-west corner to the scene origin, north up") {
  TempDir tmp;
  const std::string path = (tmp.path / "plane.tif").string();
  // h = 0.02·c + 0.05·r: rises east and south (row 0 is the northern edge)
  WriteGeoTiff(
      path, 80, 60, 0.5, 0.5, [](int c, int r) { return 0.02f * c + 0.05f * r + 100.0f; },
      std::nullopt, kMarsEqc);
  const std::array<double, 4> crop{5.0, 4.0, 20.0, 15.0};  // metres from the upper-left corner
  const sim::BaseHeights base = LoadBaseDem(Dem(path, crop), Scene(20, 15, 0.25));
  REQUIRE(base.grid.size_x == 80);
  REQUIRE(base.grid.size_y == 60);
  // analytic: scene point (x, y) is DEM pixel ((5 + x)/0.5 − 0.5, (4 + 15 − y)/0.5 − 0.5)
  double worst = 0.0;
  for (int iy = 0; iy < base.grid.size_y; ++iy)
    for (int ix = 0; ix < base.grid.size_x; ++ix) {
      const auto p = base.grid.CenterOf(ix, iy);
      const double c = (5.0 + p.x()) / 0.5 - 0.5, r = (19.0 - p.y()) / 0.5 - 0.5;
      const double expected = 0.02 * c + 0.05 * r + 100.0;
      const double got = base.elevation_offset_m + base.height_m[base.grid.Index(ix, iy)];
      worst = std::max(worst, std::abs(got - expected));
    }
  CHECK(worst < 1e-4);
  // the south edge is the highest (rows grow south)
  CHECK(base.height_m[base.grid.Index(0, 0)] > base.height_m[base.grid.Index(0, 59)]);
}

TEST_CASE("LoadBaseDem fills NoData holes and ignores the NoData value") {
  TempDir tmp;
  const std::string path = (tmp.path / "holes.tif").string();
  WriteGeoTiff(
      path, 40, 40, 1.0, 1.0,
      [](int c, int r) {
        const bool hole = (c >= 15 && c < 20 && r >= 10 && r < 16) || (c + r) % 17 == 0;
        return hole ? -32767.0f : 7.0f;
      },
      -32767.0, kMarsEqc);
  const DemInfo info = ReadDemInfo(path);
  CHECK(info.min_elevation_m == doctest::Approx(7.0));
  CHECK(info.max_elevation_m == doctest::Approx(7.0));
  CHECK(info.nodata_fraction > 0.05);
  const sim::BaseHeights base = LoadBaseDem(Dem(path), Scene(40, 40, 0.5));
  CHECK(base.elevation_offset_m == doctest::Approx(7.0));
  CHECK(Max(base.height_m) == doctest::Approx(0.0).epsilon(1e-6));
}

TEST_CASE("LoadBaseDem and ReadDemInfo name the file and what is wrong") {
  TempDir tmp;
  SUBCASE("a missing file") {
    CHECK_THROWS_WITH_AS(ReadDemInfo((tmp.path / "none.tif").string()),
                         doctest::Contains("none.tif: no such file"), std::runtime_error);
  }
  SUBCASE("a file GDAL cannot read") {
    const std::string path = (tmp.path / "text.tif").string();
    std::ofstream(path) << "not a raster\n";
    CHECK_THROWS_WITH_AS(ReadDemInfo(path),
                         doctest::Contains("text.tif: GDAL cannot read this file ("),
                         std::runtime_error);
    CHECK_THROWS_WITH_AS(LoadBaseDem(Dem(path), Scene(10, 10, 0.1)),
                         doctest::Contains("GDAL cannot read this file"), std::runtime_error);
  }
  SUBCASE("a crop outside the DEM") {
    CHECK_THROWS_WITH_AS(LoadBaseDem(Dem(kGale, {300, 0, 100, 50}), Scene(100, 50, 0.5)),
                         doctest::Contains("base_dem.crop_m: [300, 0, 100, 50] reaches outside"),
                         std::runtime_error);
  }
  SUBCASE("a scene larger than the crop") {
    CHECK_THROWS_WITH_AS(LoadBaseDem(Dem(kGale, {0, 0, 50, 50}), Scene(60, 50, 0.5)),
                         doctest::Contains("larger than the DEM crop"), std::runtime_error);
  }
  SUBCASE("a DEM in degrees") {
    const std::string path = (tmp.path / "geographic.tif").string();
    WriteGeoTiff(
        path, 10, 10, 0.001, 0.001, [](int, int) { return 1.0f; }, std::nullopt,
        "+proj=longlat +R=3396190 +no_defs");
    CHECK_THROWS_WITH_AS(ReadDemInfo(path), doctest::Contains("geographic coordinates"),
                         std::runtime_error);
  }
  SUBCASE("a crop with no valid post") {
    const std::string path = (tmp.path / "empty.tif").string();
    WriteGeoTiff(
        path, 40, 40, 1.0, 1.0, [](int c, int) { return c < 20 ? NAN : 3.0f; }, std::nullopt,
        kMarsEqc);
    CHECK_THROWS_WITH_AS(LoadBaseDem(Dem(path, {0, 0, 10, 10}), Scene(10, 10, 0.5)),
                         doctest::Contains("holds no valid elevation post"), std::runtime_error);
    // the valid half loads
    CHECK(LoadBaseDem(Dem(path, {25, 0, 10, 10}), Scene(10, 10, 0.5)).elevation_offset_m ==
          doctest::Approx(3.0));
  }
}

}  // namespace rover::tools
