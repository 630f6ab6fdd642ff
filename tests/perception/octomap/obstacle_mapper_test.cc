#include "perception/octomap/obstacle_mapper.h"

#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "tests/perception/synthetic_scene.h"

namespace rover::perception {
namespace {

using testing::LidarSpec;
using testing::RoundPit;
using testing::RoundRock;
using testing::ScanLidar;
using testing::SensorPose;
using testing::SyntheticTerrain;

constexpr double kSensorHeight = 1.5;

LidarSpec TestLidar() {
  LidarSpec spec;
  spec.channels = 64;
  spec.azimuths = 720;
  spec.min_elevation_deg = -40.0;
  spec.max_elevation_deg = -3.0;
  spec.max_range_m = 14.0;
  spec.step_m = 0.03;
  spec.noise_m = 0.01;
  return spec;
}

// Scans from a few poses along x (the rover driving past), inserts them, extracts around p.
nav::GridMap MapAround(const SyntheticTerrain& terrain, ObstacleMapper* mapper,
                       const Eigen::Vector2d& p, int scans = 3) {
  for (int k = 0; k < scans; ++k) {
    const Eigen::Isometry3d X_WL =
        SensorPose(terrain, p.x() - 0.5 * (scans - 1) + k, p.y(), kSensorHeight, 0.1 * k);
    mapper->Insert(ScanLidar(terrain, X_WL, TestLidar(), 11 + k), X_WL);
  }
  return mapper->Extract({p.x(), p.y(), terrain.Ground(p.x(), p.y()) + kSensorHeight});
}

// Is any occupied cell centre (either level) within (radius + half a cell diagonal) of c?
bool MarkedNear(const nav::GridMap& grid, const Eigen::Vector2d& c, double radius_m) {
  for (int i = 0; i < grid.num_cells(); ++i)
    if (grid.layer("occupancy")[i] > nav::kFreeCost &&
        (grid.CenterOf(grid.CellOfIndex(i)) - c).norm() <= radius_m + 0.36)
      return true;
  return false;
}

TEST_CASE("Rocks taller than the hazard height within 10 m are marked with recall >= 95 %") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), height(0.3, 0.8), radius(0.25, 0.6);
  int tall = 0, found = 0, short_marked = 0, short_rocks = 0;
  for (int scene = 0; scene < 3; ++scene) {
    SyntheticTerrain terrain;
    terrain.gx = 0.08 * scene;  // level, ~4.6 and ~9 degrees
    terrain.gy = -0.03;
    // rocks on a jittered ring grid 2..10 m away, far enough apart not to hide each other much
    for (int ring = 1; ring <= 4; ++ring) {
      const int n = 6 + 3 * ring;
      for (int k = 0; k < n; ++k) {
        const double r = 2.0 + 2.0 * ring - 1.0 + 0.4 * u(rng);
        const double a = 2.0 * std::numbers::pi * (k + 0.3 * u(rng)) / n;
        const bool is_tall = k % 4 != 0;
        terrain.rocks.push_back(
            {{r * std::cos(a), r * std::sin(a)}, radius(rng), is_tall ? height(rng) : 0.12});
      }
    }
    ObstacleMapper mapper({});
    const nav::GridMap grid = MapAround(terrain, &mapper, {0.0, 0.0});
    for (const auto& rock : terrain.rocks) {
      if (rock.center.norm() > 10.0) continue;
      if (rock.height_m > mapper.params().hazard_height_m) {
        ++tall;
        found += MarkedNear(grid, rock.center, rock.radius_m);
      } else {
        ++short_rocks;
        short_marked += MarkedNear(grid, rock.center, rock.radius_m);
      }
    }
  }
  INFO("tall rocks ", tall, ", marked ", found);
  CHECK(tall > 60);
  CHECK(found >= 0.95 * tall);
  CHECK(short_marked <= 0.1 * short_rocks);
}

TEST_CASE("Flat and sloping ground has fewer than 2 % falsely occupied known cells") {
  for (const double g : {0.0, 0.2, 0.35}) {  // level, ~11 and ~19 degrees
    SyntheticTerrain terrain;
    terrain.gx = g;
    terrain.gy = 0.5 * g;
    ObstacleMapper mapper({});
    const nav::GridMap grid = MapAround(terrain, &mapper, {3.0, -2.0});
    int known = 0, occupied = 0;
    for (float v : grid.layer("occupancy")) {
      known += v != nav::kUnknownCost;
      occupied += v > nav::kFreeCost;
    }
    INFO("gradient ", g, ": ", occupied, " of ", known);
    CHECK(known > 400);
    CHECK(occupied < 0.02 * known);
  }
}

TEST_CASE(
    "On ground strewn with rocks below the climbable step, approach scans mark < 2 % of the known "
    "cells, while tall rocks within 10 m get their level and a deep pit is 100") {
  // the default rover's limits: step 0.33 m, belly 0.6 m, wheel radius 0.4 m; its lidar
  // (32 beams -30..10 deg, 1024 columns, 1.8 m above the ground, 1 cm range noise)
  ObstacleMapParams params;
  params.hazard_height_m = 0.33;
  params.body_clearance_m = 0.6;
  params.hazard_depth_m = 0.4;
  LidarSpec lidar;
  lidar.channels = 32;
  lidar.azimuths = 1024;
  lidar.min_elevation_deg = -30.0;
  lidar.max_elevation_deg = 10.0;
  lidar.max_range_m = 14.0;
  lidar.step_m = 0.04;
  lidar.noise_m = 0.01;
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> ux(-12.0, 12.0), diameter(0.15, 0.35), ratio(0.35, 0.65);
  // flat-2-like: ~1 % of the ground under rocks 0.15..0.35 m wide, 0.05..0.23 m high; a gentle
  // tilt (~2 deg)
  SyntheticTerrain terrain;
  terrain.gx = 0.03;
  terrain.gy = -0.02;
  for (int k = 0; k < 600; ++k) {
    const double d = diameter(rng);
    terrain.rocks.push_back({{ux(rng), ux(rng)}, 0.5 * d, d * ratio(rng)});
  }
  // tall ones within 10 m: between the step and the belly, and above the belly
  const std::vector<RoundRock> between = {{{4.0, 3.0}, 0.4, 0.45}, {{-5.0, -4.0}, 0.35, 0.5}},
                               above = {{{6.0, -3.0}, 0.5, 0.8}, {{-3.0, 6.0}, 0.45, 0.7}};
  for (const auto& r : between) terrain.rocks.push_back(r);
  for (const auto& r : above) terrain.rocks.push_back(r);
  // a pit 4.5 m away: its far wall is seen 0.55 m below the rim (from 7.6 m only 0.33 m of it
  // would be, less than the hazard depth)
  terrain.pits = {RoundPit{{2.0, -4.0}, 0.7, 0.6}};
  terrain.BuildIndex();
  // the rover drives 6 m east to the origin, a scan every 2 m
  ObstacleMapper mapper(params);
  for (int k = 0; k <= 3; ++k) {
    const Eigen::Isometry3d X_WL = SensorPose(terrain, -6.0 + 2.0 * k, 0.0, 1.8);
    mapper.Insert(ScanLidar(terrain, X_WL, lidar, 31 + k), X_WL);
  }
  const nav::GridMap grid = mapper.Extract({0.0, 0.0, 1.8});
  const auto& occ = grid.layer("occupancy");
  // the largest occupancy of a cell overlapping a disc
  const auto most_near = [&](const Eigen::Vector2d& c, double r) {
    float most = -1.0f;
    for (int i = 0; i < grid.num_cells(); ++i)
      if ((grid.CenterOf(grid.CellOfIndex(i)) - c).norm() <= r + 0.36)
        most = std::max(most, occ[i]);
    return most;
  };
  for (const auto& r : between) CHECK(most_near(r.center, r.radius_m) == 90.0f);
  for (const auto& r : above) CHECK(most_near(r.center, r.radius_m) == nav::kLethalCost);
  CHECK(most_near({2.0, -4.0}, 0.7) == nav::kLethalCost);
  // every other known cell is flat ground with small rocks: free
  int known = 0, occupied = 0;
  for (int i = 0; i < grid.num_cells(); ++i) {
    if (occ[i] == nav::kUnknownCost) continue;
    const Eigen::Vector2d c = grid.CenterOf(grid.CellOfIndex(i));
    bool hazard = (c - Eigen::Vector2d(2.0, -4.0)).norm() <= 0.7 + 0.36;
    for (const auto& r : between) hazard = hazard || (c - r.center).norm() <= r.radius_m + 0.36;
    for (const auto& r : above) hazard = hazard || (c - r.center).norm() <= r.radius_m + 0.36;
    if (hazard) continue;
    ++known;
    occupied += occ[i] > nav::kFreeCost;
  }
  INFO(occupied, " of ", known, " known cells away from the hazards occupied");
  CHECK(known > 800);
  CHECK(occupied < 0.02 * known);
}

TEST_CASE("Rock heights are measured, not quantised to the 0.1 m voxels, against a 0.33 m limit") {
  ObstacleMapParams params;
  params.hazard_height_m = 0.33;
  params.body_clearance_m = 0.6;
  const auto level_at = [&](double z0, double box_height_m, double* rise_m) {
    SyntheticTerrain terrain;
    terrain.z0 = z0;
    terrain.boxes = {{{4.0, 1.0}, 0.5, 0.5, box_height_m}};
    ObstacleMapper mapper(params);
    const Eigen::Isometry3d X_WL = SensorPose(terrain, 0.0, 0.0, kSensorHeight);
    mapper.Insert(ScanLidar(terrain, X_WL, TestLidar(), 3), X_WL);
    const nav::GridMap grid = mapper.Extract(X_WL.translation());
    const auto cell = *grid.CellOf({3.75, 0.75});
    *rise_m = grid.at("rise_m", cell);
    return grid.at("occupancy", cell);
  };
  double rise = 0.0;
  // ground at 0.01 m, top at 0.37 m: the voxel centres differ by 0.3 m, the rock is 0.36 m
  CHECK(level_at(0.01, 0.36, &rise) == 90.0f);
  CHECK(rise == doctest::Approx(0.36).epsilon(0.06));
  // ground at 0.095 m, top at 0.405 m: the voxel centres differ by 0.4 m, the rock is 0.31 m
  CHECK(level_at(0.095, 0.31, &rise) == nav::kFreeCost);
  CHECK(rise == doctest::Approx(0.31).epsilon(0.06));
}

TEST_CASE("A rock just over the hazard height stays marked while the rover drives up to it, into the blind ring") {
  // the rover's lidar (1.75 m up, lowest beam -30 deg: blind within 3 m) scans every 0.5 m as
  // the rover drives up to a 0.34 m dome; the clear band must not erase it when the rover is
  // close (flat ground and a true pose: on the rocky scene rock 3543 still vanishes, see README)
  SyntheticTerrain terrain;
  terrain.rocks = {{{8.0, 0.6}, 0.45, 0.34}};
  ObstacleMapParams params;
  params.hazard_height_m = 0.2805;
  LidarSpec lidar = TestLidar();
  lidar.channels = 32;
  lidar.min_elevation_deg = -30.0;
  lidar.max_elevation_deg = 15.0;
  ObstacleMapper mapper(params);
  bool seen = false;
  for (int k = 0; k <= 14; ++k) {
    const double x = 0.5 * k;  // the rover at 0 .. 7 m, the rock 8 m out
    const Eigen::Isometry3d X_WL = SensorPose(terrain, x, 0.0, 1.75);
    mapper.Insert(ScanLidar(terrain, X_WL, lidar, 40 + k), X_WL);
    const nav::GridMap grid = mapper.Extract(X_WL.translation());
    CAPTURE(x);
    const auto cell = *grid.CellOf({8.0, 0.6});
    // once seen, the rock stays marked at its height, down to 1 m from the rover
    seen = seen || grid.at("occupancy", cell) != nav::kUnknownCost;
    if (seen) {
      CHECK(grid.at("occupancy", cell) == 90.0f);
      CHECK(grid.at("rise_m", cell) == doctest::Approx(0.34).epsilon(0.03));
    }
  }
}

TEST_CASE("A pit deeper than the hazard depth is marked") {
  SyntheticTerrain terrain;
  terrain.pits = {RoundPit{{5.0, 1.0}, 0.8, 0.6}, RoundPit{{-4.0, -3.0}, 0.6, 1.0}};
  ObstacleMapper mapper({});
  const nav::GridMap grid = MapAround(terrain, &mapper, {0.0, 0.0});
  CHECK(MarkedNear(grid, {5.0, 1.0}, 0.8));
  CHECK(MarkedNear(grid, {-4.0, -3.0}, 0.6));
}

TEST_CASE("The fast insert and naive insertPointCloud mark the same rocks") {
  SyntheticTerrain terrain;
  terrain.rocks = {{{4.0, 1.0}, 0.5, 0.5}, {{-3.0, -5.0}, 0.4, 0.6}, {{1.0, 7.0}, 0.6, 0.4}};
  const Eigen::Isometry3d X_WL = SensorPose(terrain, 0.0, 0.0, kSensorHeight);
  const auto cloud = ScanLidar(terrain, X_WL, TestLidar());
  ObstacleMapper fast({}), naive({});
  const auto fast_stats = fast.Insert(cloud, X_WL);
  const auto naive_stats = naive.InsertWithRayCasting(cloud, X_WL);
  CHECK(fast_stats.points_used == naive_stats.points_used);
  // naive ray casting creates the free voxels along every ray
  INFO("fast: ", fast_stats.voxels_hit, " voxels, ", fast.num_leaves(),
       " leaves; naive: ", naive.num_leaves());
  CHECK(naive.num_leaves() > 2 * fast.num_leaves());  // even after OctoMap merged free space
  const Eigen::Vector3d p(0.0, 0.0, kSensorHeight);
  const nav::GridMap a = fast.Extract(p), b = naive.Extract(p);
  for (const auto& rock : terrain.rocks) {
    CHECK(MarkedNear(a, rock.center, rock.radius_m));
    CHECK(MarkedNear(b, rock.center, rock.radius_m));
  }
  int differ = 0, known = 0;
  for (int i = 0; i < a.num_cells(); ++i) {
    known += a.layer("occupancy")[i] != nav::kUnknownCost;
    differ += a.layer("occupancy")[i] != b.layer("occupancy")[i];
  }
  CHECK(differ <= 0.02 * known);
}

TEST_CASE("Insert updates each distinct voxel once and clears a stale obstacle after rescans") {
  SyntheticTerrain ground;
  ObstacleMapper mapper({});
  const Eigen::Isometry3d X_WL = SensorPose(ground, 0.0, 0.0, kSensorHeight);
  mapper.Insert(ScanLidar(ground, X_WL, TestLidar(), 1), X_WL);
  // a phantom rock (as from a wrong pose): points 0.35 m above the ground at (3, 0)
  std::vector<Eigen::Vector3f> phantom;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      phantom.emplace_back(3.01f + 0.08f * i, 0.01f + 0.08f * j, 0.35f - 1.5f);
  phantom.push_back(phantom.front());  // a duplicate of the same voxel
  const auto stats = mapper.Insert(phantom, X_WL);
  CHECK(stats.points_used == 26);
  CHECK(stats.voxels_hit == 16);  // 5×5 points 0.08 m apart fall into 4×4 voxels of 0.1 m
  const Eigen::Vector3d p(0.0, 0.0, kSensorHeight);
  nav::GridMap grid = mapper.Extract(p);
  // 0.35 m: above the hazard height (0.25 m), below the body clearance (0.6 m)
  CHECK(grid.at("occupancy", *grid.CellOf({3.1, 0.1})) == 90.0f);
  // rescans of the true ground see through the phantom and clear it
  int cleared = 0;
  for (int k = 0; k < 4; ++k)
    cleared += mapper.Insert(ScanLidar(ground, X_WL, TestLidar(), 2 + k), X_WL).voxels_cleared;
  CHECK(cleared >= 16);
  grid = mapper.Extract(p);
  CHECK(grid.at("occupancy", *grid.CellOf({3.1, 0.1})) == nav::kFreeCost);
}

TEST_CASE("NaN points, empty clouds, bad poses and far moves give defined results") {
  ObstacleMapper mapper({});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto stats = mapper.Insert({}, Eigen::Isometry3d::Identity());
  CHECK(stats.points_in == 0);
  stats = mapper.Insert({Eigen::Vector3f(nan, 0, 0), Eigen::Vector3f(2, 0, -1),
                         Eigen::Vector3f(1e6f, 0, 0), Eigen::Vector3f(0.1f, 0, 0)},
                        Eigen::Isometry3d::Identity());
  CHECK(stats.points_invalid == 1);
  CHECK(stats.points_used == 1);
  CHECK(stats.points_out_of_range == 2);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().z() = std::numeric_limits<double>::infinity();
  CHECK(mapper.Insert({Eigen::Vector3f(2, 0, -1)}, bad).points_invalid == 1);
  CHECK(mapper.InsertWithRayCasting({Eigen::Vector3f(2, 0, -1)}, bad).points_invalid == 1);
  // a NaN rover position: an all-unknown grid
  const nav::GridMap unknown = mapper.Extract({std::nan(""), 0.0, 0.0});
  for (float v : unknown.layer("occupancy")) CHECK(v == nav::kUnknownCost);
  // far from every voxel: all unknown, and the far voxels are pruned
  CHECK(mapper.num_leaves() > 0);
  const nav::GridMap far = mapper.Extract({500.0, 500.0, 0.0});
  for (float v : far.layer("occupancy")) CHECK(v == nav::kUnknownCost);
  CHECK(mapper.num_leaves() == 0);
}

}  // namespace
}  // namespace rover::perception
