#include "nav/io/nav_json.h"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "nav/io/json_archive.h"

using namespace rover::nav;

namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace

TEST_CASE("NavParams round-trip through JSON with every field written") {
  NavParams p;
  p.safe.speed_mps = 0.7;
  p.conservative.astar.unknown_policy = UnknownPolicy::kLethal;
  p.manager.initial_mode = Mode::kSafe;
  const nlohmann::json j = io::ToJson(p);
  CHECK(j["safe"]["astar"]["cost_model"] == "binary");
  CHECK(j["conservative"]["astar"]["unknown_policy"] == "lethal");
  CHECK(j["manager"]["initial_mode"] == "safe");
  const NavParams q = io::FromJson<NavParams>(j);
  CHECK(q.safe.speed_mps == 0.7);
  CHECK(q.conservative.astar.unknown_policy == UnknownPolicy::kLethal);
  CHECK(io::ToJson(q) == j);
}

TEST_CASE("LoadNavParams names the file and the field path of a bad or unknown value") {
  const auto bad = WriteTemp("nav_bad.json", R"({"safe": {"astar": {"cost_weight": -3}}})");
  CHECK_THROWS_WITH_AS(io::LoadNavParams(bad, {}),
                       doctest::Contains("nav_bad.json: safe.astar.cost_weight: must be in"),
                       std::invalid_argument);
  const auto unknown = WriteTemp("nav_unknown.json", R"({"efficient": {"sped_mps": 1}})");
  CHECK_THROWS_WITH_AS(io::LoadNavParams(unknown, {}),
                       doctest::Contains("efficient.sped_mps: unknown key"), std::invalid_argument);
  const auto ok = WriteTemp("nav_ok.json", R"({"manager": {"step_down_count": 4}})");
  CHECK(io::LoadNavParams(ok, {}).manager.step_down_count == 4);
}

TEST_CASE("Cost grids serialise row 0 south in both encodings") {
  GridMap map({1.0, 2.0}, 0.5, 2, 2);
  map.AddLayer("cost", 0.0f);
  map.at("cost", {1, 0}) = 100.0f;
  map.at("cost", {0, 1}) = kUnknownCost;
  const auto occ = io::CostGridToJson(map, "cost", io::CostEncoding::kOccupancy);
  CHECK(occ["data"] == nlohmann::json::array({0, 100, -1, 0}));
  CHECK(occ["origin_m"] == nlohmann::json::array({1.0, 2.0}));
  const auto nav2 = io::CostGridToJson(map, "cost", io::CostEncoding::kNav2);
  CHECK(nav2["data"] == nlohmann::json::array({0, 254, 255, 0}));
}

TEST_CASE("Rover limits set inflation and a per-mode turn radius from the yaw-rate clamp") {
  NavParams p;
  ApplyRoverLimits({.half_width_m = 1.6, .min_turn_radius_m = 0.0, .max_yaw_rate_radps = 0.5}, &p);
  CHECK(p.safe.astar.inflation_radius_m == 1.6);
  // the path check looks one coarsest planning cell (0.5 m by default) less far
  CHECK(p.map_server.check_radius_m == doctest::Approx(1.1));
  CHECK(p.efficient.curve.min_turn_radius_m == doctest::Approx(2.0 / 0.5));
  CHECK(p.safe.pursuit.max_curvature_per_m == doctest::Approx(0.5 / 0.8));
  CHECK(p.conservative.pursuit.max_curvature_per_m == doctest::Approx(0.5 / 0.5));
  p.Validate();
}
