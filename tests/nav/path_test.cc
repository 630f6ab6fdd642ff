#include "nav/path.h"

#include <doctest/doctest.h>

namespace rover::nav {
namespace {

TEST_CASE("RemainingPath starts skip_m past the rover's projection and keeps the rest") {
  const Path2 path{{0, 0}, {10, 0}, {10, 10}};
  SUBCASE("from the projection") {
    const Path2 r = RemainingPath(path, {4.0, 1.0});
    REQUIRE(r.size() == 3);
    CHECK(r[0].x() == doctest::Approx(4.0));
    CHECK(r[0].y() == doctest::Approx(0.0));
    CHECK(PathLength(r) == doctest::Approx(16.0));
  }
  SUBCASE("past the corner after skipping") {
    const Path2 r = RemainingPath(path, {8.0, 0.0}, 3.0);
    REQUIRE(r.size() == 2);
    CHECK(r[0].x() == doctest::Approx(10.0));
    CHECK(r[0].y() == doctest::Approx(1.0));
    CHECK(PathLength(r) == doctest::Approx(9.0));
  }
  SUBCASE("nothing left") {
    CHECK(RemainingPath(path, {10.0, 9.0}, 2.0).empty());
    CHECK(RemainingPath({}, {0.0, 0.0}).empty());
  }
}

}  // namespace
}  // namespace rover::nav
