#include "sim/render/terrain_lod.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/demand.h"

namespace rover::sim {

namespace {

// height of the raster at cell (ix, iy), clamped to the border
float ClampedHeight(const TerrainModel& t, int ix, int iy) {
  ix = std::clamp(ix, 0, t.grid.size_x - 1);
  iy = std::clamp(iy, 0, t.grid.size_y - 1);
  return t.height_m[t.grid.Index(ix, iy)];
}

// the max deviation of the raster (sampled every `scale` cells) from the bilinear surface through
// the level's vertices (every `step` = scale·2^l cells), over one tile
float LevelError(const TerrainModel& t, const TerrainTile& tile, int tile_cells, int level) {
  if (level == 0) return 0.0f;
  const int step = 1 << level;  // in level-0 steps
  float worst = 0.0f;
  const int ox = tile.origin_cell.x(), oy = tile.origin_cell.y(), s = tile.scale;
  for (int j = 0; j <= tile_cells; ++j) {
    const int j0 = std::min(j / step * step, tile_cells - step), j1 = j0 + step;
    const float fy = static_cast<float>(j - j0) / step;
    for (int i = 0; i <= tile_cells; ++i) {
      const int i0 = std::min(i / step * step, tile_cells - step), i1 = i0 + step;
      const float fx = static_cast<float>(i - i0) / step;
      const float h00 = ClampedHeight(t, ox + i0 * s, oy + j0 * s);
      const float h10 = ClampedHeight(t, ox + i1 * s, oy + j0 * s);
      const float h01 = ClampedHeight(t, ox + i0 * s, oy + j1 * s);
      const float h11 = ClampedHeight(t, ox + i1 * s, oy + j1 * s);
      const float interp =
          (1 - fx) * (1 - fy) * h00 + fx * (1 - fy) * h10 + (1 - fx) * fy * h01 + fx * fy * h11;
      worst = std::max(worst, std::abs(ClampedHeight(t, ox + i * s, oy + j * s) - interp));
    }
  }
  return worst;
}

void AddTile(const TerrainModel& t, int tile_cells, int levels, Eigen::Vector2i origin, int scale,
             bool apron, bool extend_xy, TerrainTiling* tiling) {
  TerrainTile tile;
  tile.origin_cell = origin;
  tile.scale = scale;
  tile.apron = apron;
  const double res = t.grid.resolution_m;
  float zmin = std::numeric_limits<float>::max(), zmax = std::numeric_limits<float>::lowest();
  for (int j = 0; j <= tile_cells; ++j)
    for (int i = 0; i <= tile_cells; ++i) {
      const float h = ClampedHeight(t, origin.x() + i * scale, origin.y() + j * scale);
      zmin = std::min(zmin, h), zmax = std::max(zmax, h);
    }
  // without an apron the ground stops at the last cell centre; with one it extends freely
  auto edge = [&](int c, int size) {
    return extend_xy ? (c + 0.5) * res : (std::clamp(c, 0, size - 1) + 0.5) * res;
  };
  const int ex = origin.x() + tile_cells * scale, ey = origin.y() + tile_cells * scale;
  tile.box_W = Eigen::AlignedBox3d(
      Eigen::Vector3d(edge(origin.x(), t.grid.size_x), edge(origin.y(), t.grid.size_y), zmin),
      Eigen::Vector3d(edge(ex, t.grid.size_x), edge(ey, t.grid.size_y), zmax));
  for (int l = 0; l < levels; ++l) tile.error_m.push_back(LevelError(t, tile, tile_cells, l));
  tiling->tiles.push_back(std::move(tile));
}

}  // namespace

Eigen::Isometry3d RockPose(const Rock& rock) {
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
  X_WR.linear() = Eigen::AngleAxisd(rock.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WR.translation() = rock.center_W;
  return X_WR;
}

Eigen::AlignedBox3d RockBox(const Rock& rock) {
  Eigen::AlignedBox3d box;
  const Eigen::Isometry3d X_WR = RockPose(rock);
  for (const auto& p_R : rock.hull_R) box.extend(X_WR * p_R);
  return box;
}

TerrainTiling BuildTerrainTiling(const TerrainModel& terrain, int tile_cells, double apron_m) {
  ROVER_DEMAND(tile_cells >= 2 && (tile_cells & (tile_cells - 1)) == 0);
  ROVER_DEMAND(terrain.grid.num_cells() > 0 &&
               static_cast<int>(terrain.height_m.size()) == terrain.grid.num_cells());
  TerrainTiling tiling;
  tiling.tile_cells = tile_cells;
  tiling.levels = static_cast<int>(std::lround(std::log2(tile_cells))) + 1;
  const int nx = terrain.grid.size_x, ny = terrain.grid.size_y;
  // raster tiles: cover the centre lattice 0..size−1 (a tile spans T steps, so ceil((size−1)/T))
  const int tx = std::max(1, (nx - 1 + tile_cells - 1) / tile_cells);
  const int ty = std::max(1, (ny - 1 + tile_cells - 1) / tile_cells);
  for (int j = 0; j < ty; ++j)
    for (int i = 0; i < tx; ++i)
      AddTile(terrain, tile_cells, tiling.levels, {i * tile_cells, j * tile_cells}, 1, false,
              apron_m > 0.0, &tiling);

  // apron (when asked for): raster tiles then extend past the last cell with border heights;
  // scale-1 tiles pad the raster to a multiple of the coarse tile, then a ring of coarse tiles
  // (8 raster tiles wide each) surrounds it, all edge to edge
  if (apron_m > 0.0) {
    constexpr int kApronScale = 8;
    const int big = tile_cells * kApronScale;
    const int w = tx * tile_cells, h = ty * tile_cells;
    const int wp = (w + big - 1) / big * big, hp = (h + big - 1) / big * big;
    for (int y = 0; y < hp; y += tile_cells)
      for (int x = 0; x < wp; x += tile_cells)
        if (x >= w || y >= h)
          AddTile(terrain, tile_cells, tiling.levels, {x, y}, 1, true, true, &tiling);
    const int ring = static_cast<int>(std::ceil(apron_m / (big * terrain.grid.resolution_m)));
    for (int y = -ring * big; y < hp + ring * big; y += big)
      for (int x = -ring * big; x < wp + ring * big; x += big)
        if (x < 0 || y < 0 || x >= wp || y >= hp)
          AddTile(terrain, tile_cells, tiling.levels, {x, y}, kApronScale, true, true, &tiling);
  }

  // bounds of the raster and its rocks (shadow casters)
  for (const auto& tile : tiling.tiles)
    if (!tile.apron) tiling.bounds_W.extend(tile.box_W);
  for (const auto& rock : terrain.rocks)
    if (!rock.hull_R.empty()) tiling.bounds_W.extend(RockBox(rock));
  return tiling;
}

bool ConvexVolume::MayIntersect(const Eigen::AlignedBox3d& box) const {
  if (box.isEmpty()) return false;
  for (const auto& pl : planes) {
    // the box corner farthest along the plane normal
    const Eigen::Vector3d p(pl.x() >= 0 ? box.max().x() : box.min().x(),
                            pl.y() >= 0 ? box.max().y() : box.min().y(),
                            pl.z() >= 0 ? box.max().z() : box.min().z());
    if (pl.head<3>().dot(p) + pl.w() < 0) return false;
  }
  return true;
}

ConvexVolume ViewFrustum(const Eigen::Isometry3d& X_WC, double fx, double fy, double cx, double cy,
                         int width_px, int height_px, double near_m, double far_m) {
  // directions of the four image corners in the camera frame (z = 1)
  const double l = -cx / fx, r = (width_px - cx) / fx, t = -cy / fy, b = (height_px - cy) / fy;
  const Eigen::Vector3d tl(l, t, 1), tr(r, t, 1), bl(l, b, 1), br(r, b, 1);
  const Eigen::Vector3d o = X_WC.translation();
  const Eigen::Matrix3d R = X_WC.linear();
  ConvexVolume v;
  auto side = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
    // plane through the eye and the rays a, c; inward when a, c run clockwise seen from behind
    const Eigen::Vector3d n_W = (R * a.cross(c)).normalized();
    v.planes.emplace_back(n_W.x(), n_W.y(), n_W.z(), -n_W.dot(o));
  };
  side(tl, tr);  // top
  side(tr, br);  // right
  side(br, bl);  // bottom
  side(bl, tl);  // left
  const Eigen::Vector3d z_W = R.col(2);
  v.planes.emplace_back(z_W.x(), z_W.y(), z_W.z(), -z_W.dot(o) - near_m);
  v.planes.emplace_back(-z_W.x(), -z_W.y(), -z_W.z(), z_W.dot(o) + far_m);
  return v;
}

std::vector<TileDraw> SelectTiles(const TerrainTiling& tiling, const ConvexVolume& volume,
                                  const Eigen::Vector3d& eye_W, double pixels_per_m_at_1m,
                                  double max_error_px, double min_distance_m) {
  std::vector<TileDraw> out;
  const bool ortho = !eye_W.allFinite();
  for (int i = 0; i < static_cast<int>(tiling.tiles.size()); ++i) {
    const TerrainTile& tile = tiling.tiles[i];
    if (!volume.MayIntersect(tile.box_W)) continue;
    double budget_m;  // allowed height error at this tile
    if (ortho) {
      budget_m = max_error_px / pixels_per_m_at_1m;
    } else {
      const double d =
          std::max(min_distance_m, std::sqrt(tile.box_W.squaredExteriorDistance(eye_W)));
      budget_m = max_error_px * d / pixels_per_m_at_1m;
    }
    int level = 0;
    for (int l = tiling.levels - 1; l > 0; --l)
      if (tile.error_m[l] <= budget_m) {
        level = l;
        break;
      }
    out.push_back({i, level});
  }
  return out;
}

std::vector<RockBin> BinRocks(const TerrainModel& terrain, double bin_m) {
  ROVER_DEMAND(bin_m > 0.0);
  const double sx = terrain.grid.size_x * terrain.grid.resolution_m;
  const double sy = terrain.grid.size_y * terrain.grid.resolution_m;
  const int nx = std::max(1, static_cast<int>(std::ceil(sx / bin_m)));
  const int ny = std::max(1, static_cast<int>(std::ceil(sy / bin_m)));
  std::vector<RockBin> bins(static_cast<size_t>(nx) * ny);
  for (int i = 0; i < static_cast<int>(terrain.rocks.size()); ++i) {
    const Rock& rock = terrain.rocks[i];
    if (rock.hull_R.size() < 4) continue;
    const Eigen::AlignedBox3d box = RockBox(rock);
    const int bx = std::clamp(static_cast<int>(rock.center_W.x() / bin_m), 0, nx - 1);
    const int by = std::clamp(static_cast<int>(rock.center_W.y() / bin_m), 0, ny - 1);
    RockBin& bin = bins[static_cast<size_t>(by) * nx + bx];
    bin.box_W.extend(box);
    bin.rocks.push_back(i);
    bin.diameter_m.push_back(box.diagonal().norm());
  }
  // largest first, so that a size threshold keeps a prefix; ties by index (determinism)
  std::vector<RockBin> out;
  for (auto& bin : bins) {
    if (bin.rocks.empty()) continue;
    std::vector<int> order(bin.rocks.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return bin.diameter_m[a] > bin.diameter_m[b]; });
    RockBin sorted;
    sorted.box_W = bin.box_W;
    for (int k : order) {
      sorted.rocks.push_back(bin.rocks[k]);
      sorted.diameter_m.push_back(bin.diameter_m[k]);
    }
    out.push_back(std::move(sorted));
  }
  return out;
}

}  // namespace rover::sim
