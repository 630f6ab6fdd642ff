#include "nav/grid_map.h"

#include <doctest/doctest.h>

#include <cmath>

using rover::nav::GridMap;

TEST_CASE("GridMap maps world points to cells and back to cell centres") {
  GridMap map({10.0, -5.0}, 0.5, 40, 20);
  const auto cell = map.CellOf({10.74, -4.01});
  REQUIRE(cell.has_value());
  CHECK(cell->x() == 1);
  CHECK(cell->y() == 1);
  CHECK(map.CenterOf(*cell).x() == doctest::Approx(10.75));
  CHECK(map.CenterOf(*cell).y() == doctest::Approx(-4.25));
  CHECK_FALSE(map.CellOf({9.99, 0.0}).has_value());
  CHECK_FALSE(map.CellOf({30.0, 0.0}).has_value());  // x = 30 is the open upper edge
  CHECK_FALSE(map.CellOf({NAN, 0.0}).has_value());
  CHECK(map.UnboundedCellOf({9.0, -6.0}) == Eigen::Vector2i(-2, -2));
  CHECK(map.length_m().x() == doctest::Approx(20.0));
}

TEST_CASE("GridMap layers are created, reset and looked up by name") {
  GridMap map({0, 0}, 1.0, 3, 2);
  map.AddLayer("cost", rover::nav::kUnknownCost);
  CHECK(map.layer("cost").size() == 6u);
  map.at("cost", {2, 1}) = 100.0f;
  CHECK(map.layer("cost")[map.Index(2, 1)] == 100.0f);
  map.AddLayer("cost", 0.0f);
  CHECK(map.at("cost", {2, 1}) == 0.0f);
  CHECK(map.HasLayer("cost"));
  CHECK_FALSE(map.HasLayer("elevation_m"));
  CHECK_THROWS_AS(map.layer("elevation_m"), std::out_of_range);
}

TEST_CASE("GridMap interpolates a plane exactly and refuses NaN neighbours") {
  GridMap map({0, 0}, 0.1, 50, 50);
  map.AddLayer("elevation_m");
  for (int iy = 0; iy < 50; ++iy)
    for (int ix = 0; ix < 50; ++ix) {
      const auto c = map.CenterOf({ix, iy});
      map.at("elevation_m", {ix, iy}) = static_cast<float>(0.3 * c.x() - 0.2 * c.y() + 1.0);
    }
  const auto v = map.Interpolate("elevation_m", {2.13, 3.07});
  REQUIRE(v.has_value());
  CHECK(*v == doctest::Approx(0.3 * 2.13 - 0.2 * 3.07 + 1.0).epsilon(1e-5));
  map.at("elevation_m", {21, 30}) = rover::nav::kNoData;
  CHECK_FALSE(map.Interpolate("elevation_m", {2.13, 3.07}).has_value());
  CHECK_FALSE(map.Interpolate("elevation_m", {-1.0, 3.0}).has_value());
}
