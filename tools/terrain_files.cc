#include "tools/terrain_files.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "nav/io/json_archive.h"
#include "tools/atomic_file.h"
#include "tools/image_io.h"

namespace rover::tools {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json Vec(const Eigen::Vector2d& v) { return json::array({v.x(), v.y()}); }
json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector2d Vec2(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }
Eigen::Vector3d Vec3(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

void WriteJson(const fs::path& path, const json& j) {
  WriteFileAtomic(path.string(), j.dump(1) + "\n");
}

json Millimetres(const Eigen::Vector2d& v) {
  return json::array({std::lround(v.x() * 1000.0), std::lround(v.y() * 1000.0)});
}
json Millimetres(const Eigen::Vector3d& v) {
  return json::array(
      {std::lround(v.x() * 1000.0), std::lround(v.y() * 1000.0), std::lround(v.z() * 1000.0)});
}

// compact: rocks.json is the one large file
void WriteCompactJson(const fs::path& path, const json& j) {
  WriteFileAtomic(path.string(), j.dump() + "\n");
}

json ReadJson(const fs::path& path) { return nav::io::ParseJsonFile(path.string()); }

// raster row iy (north grows with iy) ↔ image row (north on top)
int ImageRow(const sim::RasterGeometry& g, int iy) { return g.size_y - 1 - iy; }

}  // namespace

bool IsTerrainDir(const fs::path& dir) {
  return fs::is_directory(dir) && fs::exists(dir / "scene.resolved.json") &&
         fs::exists(dir / "heightmap.png");
}

void WriteTerrainFiles(const sim::TerrainModel& t, const fs::path& dir) {
  const auto& g = t.grid;
  // heights as counts of the 16-bit encoding
  Image16 height{g.size_x, g.size_y, std::vector<std::uint16_t>(g.num_cells())};
  Image8 classes{g.size_x, g.size_y, 1, std::vector<std::uint8_t>(g.num_cells())};
  Image8 albedo{g.size_x, g.size_y, 3,
                std::vector<std::uint8_t>(3 * static_cast<std::size_t>(g.num_cells()))};
  for (int iy = 0; iy < g.size_y; ++iy) {
    const int row = ImageRow(g, iy);
    for (int ix = 0; ix < g.size_x; ++ix) {
      const int src = g.Index(ix, iy), dst = row * g.size_x + ix;
      const double count =
          std::round((t.height_m[src] - t.height_offset_m) / t.height_scale_m_per_count);
      height.data[dst] = static_cast<std::uint16_t>(std::clamp(count, 0.0, 65535.0));
      classes.data[dst] = t.ground_class[src];
      for (int c = 0; c < 3; ++c) albedo.data[3 * dst + c] = t.albedo_rgb[3 * src + c];
    }
  }
  WritePng16((dir / "heightmap.png").string(), height);
  WriteImage((dir / "classes.png").string(), classes);
  WriteImage((dir / "albedo.png").string(), albedo);
  WriteJson(dir / "heightmap.json",
            {{"metres_per_count", t.height_scale_m_per_count},
             {"offset_m", t.height_offset_m},
             {"resolution_m", g.resolution_m},
             {"origin_m", json::array({0.0, 0.0})},
             {"size_x", g.size_x},
             {"size_y", g.size_y},
             {"elevation_offset_m", t.elevation_offset_m},
             {"row_order",
              "image row 0 is the northern edge; pixel (col, row) is the cell centred at "
              "((col + 0.5) * resolution_m, (size_y - row - 0.5) * resolution_m)"},
             {"classes", {{"flat", 0}, {"rocky", 1}, {"challenging", 2}}}});

  json rocks = json::array();
  for (const auto& r : t.rocks) {
    // vertices as integer millimetres: the generator rounds them to 1 mm, and a scene holds
    // tens of thousands of rocks
    json hull = json::array(), foot = json::array();
    for (const auto& v : r.hull_R) hull.push_back(Millimetres(v));
    for (const auto& v : r.footprint_R) foot.push_back(Millimetres(v));
    rocks.push_back({{"id", r.id},
                     {"center_m", Vec(r.center_W)},
                     {"diameter_m", r.diameter_m},
                     {"height_m", r.height_m},
                     {"buried_m", r.buried_m},
                     {"yaw_rad", r.yaw_rad},
                     {"footprint_area_m2", r.footprint_area_m2},
                     {"zone", r.zone},
                     {"hull_mm", hull},
                     {"footprint_mm", foot}});
  }
  WriteCompactJson(dir / "rocks.json",
                   {{"frame",
                     "hull_mm and footprint_mm are in millimetres in the rock frame: origin "
                     "center_m, z up, rotated by yaw_rad about z"},
                    {"rocks", rocks}});

  json craters = json::array(), pits = json::array(), cracks = json::array();
  for (const auto& c : t.craters)
    craters.push_back({{"center_m", Vec(c.center_m)},
                       {"diameter_m", c.diameter_m},
                       {"depth_m", c.depth_m},
                       {"rim_height_m", c.rim_height_m},
                       {"zone", c.zone}});
  for (const auto& p : t.pits)
    pits.push_back({{"center_m", Vec(p.center_m)},
                    {"diameter_m", p.diameter_m},
                    {"depth_m", p.depth_m},
                    {"zone", p.zone}});
  for (const auto& c : t.cracks) {
    json line = json::array();
    for (const auto& p : c.polyline_m) line.push_back(Vec(p));
    cracks.push_back(
        {{"polyline_m", line}, {"width_m", c.width_m}, {"depth_m", c.depth_m}, {"zone", c.zone}});
  }
  WriteJson(dir / "hazards.json", {{"craters", craters}, {"pits", pits}, {"cracks", cracks}});
  // the spec last: its presence marks a complete directory
  WriteJson(dir / "scene.resolved.json", nav::io::ToJson(t.spec));
}

sim::TerrainModel ReadTerrainFiles(const fs::path& dir) {
  sim::TerrainModel t;
  const fs::path spec_path = dir / "scene.resolved.json";
  t.spec = nav::io::LoadJsonFile<sim::SceneSpec>(spec_path.string());

  const fs::path meta_path = dir / "heightmap.json";
  const json meta = ReadJson(meta_path);
  try {
    t.height_scale_m_per_count = meta.at("metres_per_count").get<double>();
    t.height_offset_m = meta.at("offset_m").get<double>();
    t.elevation_offset_m = meta.at("elevation_offset_m").get<double>();
    t.grid = {meta.at("resolution_m").get<double>(), meta.at("size_x").get<int>(),
              meta.at("size_y").get<int>()};
  } catch (const json::exception& e) {
    throw std::runtime_error(meta_path.string() + ": " + e.what());
  }
  const auto& g = t.grid;
  const Image16 height = ReadPng16((dir / "heightmap.png").string());
  const Image8 classes = ReadImage((dir / "classes.png").string(), true);
  const Image8 albedo = ReadImage((dir / "albedo.png").string());
  auto check_size = [&](const char* file, int w, int h) {
    if (w != g.size_x || h != g.size_y)
      throw std::runtime_error((dir / file).string() + ": size " + std::to_string(w) + " x " +
                               std::to_string(h) + " does not match heightmap.json (" +
                               std::to_string(g.size_x) + " x " + std::to_string(g.size_y) + ")");
  };
  check_size("heightmap.png", height.width, height.height);
  check_size("classes.png", classes.width, classes.height);
  check_size("albedo.png", albedo.width, albedo.height);
  t.height_m.resize(g.num_cells());
  t.ground_class.resize(g.num_cells());
  t.albedo_rgb.resize(3 * static_cast<std::size_t>(g.num_cells()));
  for (int iy = 0; iy < g.size_y; ++iy) {
    const int row = ImageRow(g, iy);
    for (int ix = 0; ix < g.size_x; ++ix) {
      const int dst = g.Index(ix, iy), src = row * g.size_x + ix;
      t.height_m[dst] =
          static_cast<float>(t.height_offset_m + height.data[src] * t.height_scale_m_per_count);
      if (classes.data[src] > 2)
        throw std::runtime_error((dir / "classes.png").string() + ": class value " +
                                 std::to_string(classes.data[src]) + " is not 0, 1 or 2");
      t.ground_class[dst] = classes.data[src];
      for (int c = 0; c < 3; ++c) t.albedo_rgb[3 * dst + c] = albedo.data[3 * src + c];
    }
  }

  const fs::path rocks_path = dir / "rocks.json";
  const fs::path hazards_path = dir / "hazards.json";
  try {
    const json rocks = ReadJson(rocks_path);
    for (const auto& r : rocks.at("rocks")) {
      sim::Rock rock;
      rock.id = r.at("id").get<int>();
      rock.center_W = Vec3(r.at("center_m"));
      rock.diameter_m = r.at("diameter_m").get<double>();
      rock.height_m = r.at("height_m").get<double>();
      rock.buried_m = r.at("buried_m").get<double>();
      rock.yaw_rad = r.at("yaw_rad").get<double>();
      rock.footprint_area_m2 = r.at("footprint_area_m2").get<double>();
      rock.zone = r.at("zone").get<int>();
      for (const auto& v : r.at("hull_mm")) rock.hull_R.push_back(Vec3(v) / 1000.0);
      for (const auto& v : r.at("footprint_mm")) rock.footprint_R.push_back(Vec2(v) / 1000.0);
      t.rocks.push_back(std::move(rock));
    }
  } catch (const json::exception& e) {
    throw std::runtime_error(rocks_path.string() + ": " + e.what());
  }
  try {
    const json h = ReadJson(hazards_path);
    for (const auto& c : h.at("craters"))
      t.craters.push_back({Vec2(c.at("center_m")), c.at("diameter_m").get<double>(),
                           c.at("depth_m").get<double>(), c.at("rim_height_m").get<double>(),
                           c.at("zone").get<int>()});
    for (const auto& p : h.at("pits"))
      t.pits.push_back({Vec2(p.at("center_m")), p.at("diameter_m").get<double>(),
                        p.at("depth_m").get<double>(), p.at("zone").get<int>()});
    for (const auto& c : h.at("cracks")) {
      sim::Crack crack;
      for (const auto& p : c.at("polyline_m")) crack.polyline_m.push_back(Vec2(p));
      crack.width_m = c.at("width_m").get<double>();
      crack.depth_m = c.at("depth_m").get<double>();
      crack.zone = c.at("zone").get<int>();
      t.cracks.push_back(std::move(crack));
    }
  } catch (const json::exception& e) {
    throw std::runtime_error(hazards_path.string() + ": " + e.what());
  }
  return t;
}

}  // namespace rover::tools
