#include "sim/world.h"

#include <BulletCollision/NarrowPhaseCollision/btRaycastCallback.h>
#include <LinearMath/btGeometryUtil.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include "sim/bullet_conversions.h"
#include "sim/convex_polytope.h"
#include "sim/demand.h"
#include "sim/heightfield_ray.h"
#include "sim/sphere_sweep.h"
#include "sim/validate.h"

namespace rover::sim {

void WorldParams::Validate() const {
  CheckRange("physics_rate_hz", physics_rate_hz, 60.0, 10000.0);
  CheckRange("mesh_resolution_m", mesh_resolution_m, 0.01, 10.0);
  CheckRange("tile_cells", tile_cells, 8, 1024);
  CheckRange("blowup_speed_mps", blowup_speed_mps, 1.0, 1e4);
  CheckRange("ray_threads", ray_threads, 1, 16);
}

double YawOf(const Eigen::Isometry3d& X_WR) {
  const Eigen::Vector3d x = X_WR.linear().col(0);
  return std::atan2(x.y(), x.x());
}
double PitchOf(const Eigen::Isometry3d& X_WR) {
  // positive nose down (FLU, rotation about +y)
  const Eigen::Vector3d x = X_WR.linear().col(0);
  return -std::asin(std::clamp(x.z(), -1.0, 1.0));
}
double RollOf(const Eigen::Isometry3d& X_WR) {
  const Eigen::Vector3d y = X_WR.linear().col(1);
  const Eigen::Vector3d z = X_WR.linear().col(2);
  return std::atan2(y.z(), z.z());
}
double RoverState::forward_speed_mps() const { return v_W.dot(X_WR.linear().col(0)); }

namespace {

constexpr int kTerrainIndex = -1;  // btCollisionObject user index: terrain tile
constexpr int kChassisIndex = -2;  // the rover
constexpr int kBodyChild = 0;      // compound child 0 is the body box, 1..6 the wheels

// the closest triangle hit of one tile
struct ClosestTriangleHit : public btTriangleRaycastCallback {
  ClosestTriangleHit(const btVector3& from, const btVector3& to)
      : btTriangleRaycastCallback(from, to, kF_FilterBackfaces) {}
  btScalar reportHit(const btVector3&, btScalar fraction, int, int) override {
    hit = true;
    return fraction;  // narrows m_hitFraction: farther triangles are skipped
  }
  bool hit{false};
};

double Clamp1(double x) { return std::clamp(x, -1.0, 1.0); }

double MoveToward(double current, double target, double max_delta) {
  return current + std::clamp(target - current, -max_delta, max_delta);
}

// the dynamics world with one hook between contact generation and the solver
class RoverDynamicsWorld : public btDiscreteDynamicsWorld {
 public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
  void performDiscreteCollisionDetection() override {
    btDiscreteDynamicsWorld::performDiscreteCollisionDetection();
    if (after_collision) after_collision();
  }
  std::function<void()> after_collision;
};

// Möller–Trumbore ray–triangle intersection (two-sided): the fraction along o + t d, or −1
double RayTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& p0,
                   const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0, h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-15) return -1.0;
  const double inv = 1.0 / det;
  const Eigen::Vector3d sv = o - p0;
  const double u = inv * sv.dot(h);
  if (u < 0.0 || u > 1.0) return -1.0;
  const Eigen::Vector3d q = sv.cross(e1);
  const double v = inv * d.dot(q);
  if (v < 0.0 || u + v > 1.0) return -1.0;
  return inv * e2.dot(q);
}

}  // namespace

struct World::Impl {
  // a terrain tile: its vertex/index storage must outlive the shape that points into it
  struct Tile {
    std::vector<btScalar> vertices;  // x, y, z per vertex
    std::vector<int> indices;        // 3 per triangle
    std::unique_ptr<btTriangleIndexVertexArray> mesh;
    std::unique_ptr<btBvhTriangleMeshShape> shape;
    std::unique_ptr<btCollisionObject> object;
    Eigen::Vector2d min_m, max_m;  // xy bounds
  };
  struct RockBody {
    std::unique_ptr<btConvexHullShape> shape;
    std::unique_ptr<btCollisionObject> object;
    ConvexPolytope hull;  // exact (no margin): the rays' planes, the wheels' features
    Eigen::Vector3d center_W{0, 0, 0};
    double radius_m{0.0};
    double top_z_m{-1e300};  // highest vertex: rays passing the sphere wholly above it miss
    int id{0};
    int terrain_index{0};  // in terrain.rocks
    bool in_world{false};  // in the dynamics world (near the rover)
  };
  // one collision world per ray-casting thread, holding its own objects over the shared shapes
  struct QueryWorld {
    std::unique_ptr<btDefaultCollisionConfiguration> config;
    std::unique_ptr<btCollisionDispatcher> dispatcher;
    std::unique_ptr<btDbvtBroadphase> broadphase;
    std::unique_ptr<btCollisionWorld> world;
    std::vector<std::unique_ptr<btCollisionObject>> objects;
  };

  Impl(const TerrainModel& t, const RoverModel& m, const WorldParams& p)
      : terrain(t), model(m), params(p) {}
  ~Impl();

  void BuildTerrain();
  void BuildRocks();
  void BuildRover(const Pose2Spec& start);
  // the reference ray caster's worlds, made on first use (they need every rock's shape)
  void BuildQueryWorlds();
  // the rock's Bullet shape and object (for the chassis' contacts), made once when first needed
  void EnsureRockShape(int k);
  // the first ground contact of the wheel sphere swept from `from` to `to` (terrain grid in
  // closed form, rocks near the sweep by Bullet's continuous convex cast)
  struct GroundHit {
    bool hit{false};
    double fraction{1.0};
    Eigen::Vector3d p_W{0, 0, 0}, n_W{0, 0, 1};
    int rock_id{-1};
  };
  GroundHit SweepGround(const Eigen::Vector3d& from, const Eigen::Vector3d& to);
  // the first ground hit of the segment from → to (terrain grid and exact rock hulls)
  GroundHit RayGround(const Eigen::Vector3d& from, const Eigen::Vector3d& to);
  // quads of the terrain grid whose xy box meets [lo, hi]; false when none does
  bool QuadRange(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int* i0, int* i1, int* j0,
                 int* j1) const;
  // lattice vertex (i, j) exactly as the tiles store it
  Eigen::Vector3d GridVertex(int i, int j) const {
    return {lattice_xm[i], lattice_ym[j],
            terrain.height_m[terrain.grid.Index(lattice_ix[i], lattice_iy[j])]};
  }
  // calls fn(k) once for every rock whose bins meet the xy box [lo, hi]
  template <class Fn>
  void ForRocksNear(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Fn& fn);
  void DropClimbableWheelContacts();
  // keeps in the dynamics world exactly the rocks the chassis could touch before the next update
  void UpdateNearRocks(bool force);
  void UpdateWheels();
  void CollectContacts();
  bool CheckBlowUp();
  void UpdateState();
  double RayCast(const btVector3& o, const btVector3& d, double max_range) const;
  // the nearest rock hit of the ray before `bound`, else `bound`
  double RockRay(const btVector3& o, const btVector3& d, double bound) const;
  double RayCastBullet(const btCollisionWorld& w, const btVector3& o, const btVector3& d,
                       double max_range) const;

  const TerrainModel& terrain;
  const RoverModel model;
  const WorldParams params;
  double dt{1.0 / 240.0};
  double gravity{3.71};
  double t{0.0};
  long steps{0};
  std::string blowup;

  // dynamics world
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<RoverDynamicsWorld> world;

  // static geometry
  std::vector<Tile> tiles;
  int tiles_x{0}, tiles_y{0};
  Eigen::Vector2d mesh_min{0, 0}, mesh_max{0, 0};
  double tile_size_m{1.0};
  // the mesh lattice: raster cell index and (float-rounded, as in the tiles) coordinate per
  // vertex column / row
  std::vector<int> lattice_ix, lattice_iy;
  std::vector<double> lattice_xm, lattice_ym;
  // the lattice for sensor rays (the tiles' triangles, walked as a grid)
  std::unique_ptr<HeightfieldRay> ground_rays;
  std::vector<Eigen::Vector3d> sweep_vertices;  // scratch of SweepGround (no allocation per step)
  std::vector<unsigned> rock_stamp;             // ForRocksNear: visited mark per rock
  unsigned stamp{0};
  // the rocks in the dynamics world: those within reach of the chassis around near_center
  std::vector<int> near_rocks, near_scratch;
  Eigen::Vector3d near_center{0, 0, 0};
  double chassis_reach_m{0.0};  // bounding radius of the chassis shape about the COM
  std::vector<RockBody> rocks;
  // rock lookup for rays: a 2D grid of bins listing the rocks whose bounding disc overlaps it
  double rock_bin_m{2.0};
  int rock_bins_x{0}, rock_bins_y{0};
  std::vector<std::vector<int>> rock_bins;
  // the same bins flattened for the ray caster: bin b's spheres are
  // ray_spheres[ray_bin_start[b] .. ray_bin_start[b + 1]), ray_bin_top_z[b] their highest top
  struct RaySphere {
    Eigen::Vector3d center_W;
    double radius_m;
    double top_z_m;
    int rock;  // index into rocks
  };
  std::vector<RaySphere> ray_spheres;
  std::vector<int> ray_bin_start;
  std::vector<double> ray_bin_top_z;
  std::vector<int> rock_index_of_id;  // rock id → index into rocks (−1 none)

  // rover
  std::unique_ptr<btBoxShape> body_shape;
  std::vector<std::unique_ptr<btConvexHullShape>> wheel_shapes;
  std::unique_ptr<btCompoundShape> chassis_shape;
  std::unique_ptr<btRigidBody> chassis;
  Eigen::Isometry3d X_BR{Eigen::Isometry3d::Identity()};  // R in the chassis (COM) frame
  std::array<double, RoverModel::kNumWheels> prev_suspension{};
  // each contact's sliding displacement since it came to rest (longitudinal, lateral), for the
  // stand-still hold (SoilParams::hold_deflection_m); zero while the wheel rolls
  std::array<Eigen::Vector2d, RoverModel::kNumWheels> hold_m{};
  std::array<Eigen::Vector3d, RoverModel::kNumWheels> wheel_hub_B;  // hubs at rest, chassis frame
  btVector3 prev_velocity{0, 0, 0};

  std::vector<QueryWorld> query_worlds;
  std::once_flag query_worlds_built;

  RoverState state;
  std::vector<Contact> contacts;
};

World::Impl::~Impl() {
  // remove every object from its world before any of them, or a world, is destroyed
  if (world) {
    if (chassis) world->removeRigidBody(chassis.get());
    for (auto& tile : tiles)
      if (tile.object) world->removeCollisionObject(tile.object.get());
    for (auto& rock : rocks)
      if (rock.in_world) world->removeCollisionObject(rock.object.get());
  }
  for (auto& q : query_worlds)
    for (auto& o : q.objects) q.world->removeCollisionObject(o.get());
  query_worlds.clear();
  world.reset();
}

void World::Impl::BuildTerrain() {
  const RasterGeometry& g = terrain.grid;
  ROVER_DEMAND(g.size_x >= 2 && g.size_y >= 2);
  ROVER_DEMAND(static_cast<int>(terrain.height_m.size()) == g.num_cells());
  const double ratio = params.mesh_resolution_m / g.resolution_m;
  const int stride = static_cast<int>(std::lround(ratio));
  if (stride < 1 || std::abs(ratio - stride) > 1e-6)
    throw std::invalid_argument(
        "mesh_resolution_m: must be a whole multiple of the raster "
        "resolution " +
        std::to_string(g.resolution_m) + ", got " + std::to_string(params.mesh_resolution_m));
  // lattice of raster cells used as vertices; the last row/column is always included
  auto lattice = [stride](int n) {
    std::vector<int> v;
    for (int i = 0; i < n; i += stride) v.push_back(i);
    if (v.back() != n - 1) v.push_back(n - 1);
    return v;
  };
  const std::vector<int> lx = lattice(g.size_x), ly = lattice(g.size_y);
  lattice_ix = lx;
  lattice_iy = ly;
  for (int i : lx)
    lattice_xm.push_back(static_cast<double>(static_cast<btScalar>(g.CenterOf(i, 0).x())));
  for (int j : ly)
    lattice_ym.push_back(static_cast<double>(static_cast<btScalar>(g.CenterOf(0, j).y())));
  {
    std::vector<float> z;
    z.reserve(lx.size() * ly.size());
    for (int j : ly)
      for (int i : lx) z.push_back(static_cast<float>(terrain.height_m[g.Index(i, j)]));
    ground_rays = std::make_unique<HeightfieldRay>(lattice_xm, lattice_ym, std::move(z));
  }
  const int quads_x = static_cast<int>(lx.size()) - 1, quads_y = static_cast<int>(ly.size()) - 1;
  const int tc = params.tile_cells;
  tiles_x = (quads_x + tc - 1) / tc;
  tiles_y = (quads_y + tc - 1) / tc;
  mesh_min = g.CenterOf(0, 0);
  mesh_max = g.CenterOf(g.size_x - 1, g.size_y - 1);
  tile_size_m = tc * params.mesh_resolution_m;
  tiles.resize(static_cast<std::size_t>(tiles_x) * tiles_y);
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      Tile& tile = tiles[ty * tiles_x + tx];
      const int qx0 = tx * tc, qx1 = std::min(quads_x, qx0 + tc);
      const int qy0 = ty * tc, qy1 = std::min(quads_y, qy0 + tc);
      const int nvx = qx1 - qx0 + 1, nvy = qy1 - qy0 + 1;
      // vertices at the cell centres of the lattice
      tile.vertices.reserve(3 * nvx * nvy);
      for (int j = qy0; j <= qy1; ++j) {
        for (int i = qx0; i <= qx1; ++i) {
          const Eigen::Vector2d c = g.CenterOf(lx[i], ly[j]);
          const double h = terrain.height_m[g.Index(lx[i], ly[j])];
          tile.vertices.push_back(static_cast<btScalar>(c.x()));
          tile.vertices.push_back(static_cast<btScalar>(c.y()));
          tile.vertices.push_back(static_cast<btScalar>(h));
        }
      }
      tile.min_m = g.CenterOf(lx[qx0], ly[qy0]);
      tile.max_m = g.CenterOf(lx[qx1], ly[qy1]);
      // two counter-clockwise triangles per quad (normals up)
      tile.indices.reserve(6 * (nvx - 1) * (nvy - 1));
      for (int j = 0; j + 1 < nvy; ++j) {
        for (int i = 0; i + 1 < nvx; ++i) {
          const int a = j * nvx + i, b = a + 1, c = a + nvx, d = c + 1;
          tile.indices.insert(tile.indices.end(), {a, b, d, a, d, c});
        }
      }
      tile.mesh = std::make_unique<btTriangleIndexVertexArray>(
          static_cast<int>(tile.indices.size() / 3), tile.indices.data(), 3 * sizeof(int),
          nvx * nvy, tile.vertices.data(), 3 * sizeof(btScalar));
      tile.shape = std::make_unique<btBvhTriangleMeshShape>(tile.mesh.get(), true, true);
      tile.object = std::make_unique<btCollisionObject>();
      tile.object->setCollisionShape(tile.shape.get());
      tile.object->setUserIndex(kTerrainIndex);
      tile.object->setFriction(static_cast<btScalar>(model.soil.friction_coefficient));
      tile.object->setCollisionFlags(tile.object->getCollisionFlags() |
                                     btCollisionObject::CF_STATIC_OBJECT);
      tile.object->setActivationState(ISLAND_SLEEPING);  // static: no AABB update per step
      world->addCollisionObject(tile.object.get(), btBroadphaseProxy::StaticFilter,
                                btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    }
  }
}

void World::Impl::BuildRocks() {
  int max_id = -1;
  for (const Rock& r : terrain.rocks) max_id = std::max(max_id, r.id);
  rock_index_of_id.assign(max_id + 1, -1);
  rocks.reserve(terrain.rocks.size());
  for (const Rock& r : terrain.rocks) {
    if (r.hull_R.size() < 4) continue;
    RockBody body;
    body.id = r.id;
    const Eigen::Isometry3d X_WRk =
        Eigen::Translation3d(r.center_W) * Eigen::AngleAxisd(r.yaw_rad, Eigen::Vector3d::UnitZ());
    // exact hull and face planes in the world frame (wheels, rays), the bounding sphere; the
    // Bullet shape for the chassis' contacts is made when the rock first comes near the rover
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& v : r.hull_R) mean += X_WRk * v;
    mean /= static_cast<double>(r.hull_R.size());
    std::vector<Eigen::Vector3d> hull_W;
    for (const auto& v : r.hull_R) {
      const Eigen::Vector3d p_W = X_WRk * v;
      hull_W.push_back(p_W);
      body.radius_m = std::max(body.radius_m, (p_W - mean).norm());
      body.top_z_m = std::max(body.top_z_m, p_W.z());
    }
    body.center_W = mean;
    body.terrain_index = static_cast<int>(&r - terrain.rocks.data());
    body.hull = ConvexPolytope::FromPoints(hull_W);  // planes: see sim/hull_planes.h
    // not in the dynamics world yet: UpdateNearRocks() adds the rocks near the rover
    rock_index_of_id[r.id] = static_cast<int>(rocks.size());
    rocks.push_back(std::move(body));
  }
  rock_stamp.assign(rocks.size(), 0u);
  // bins for the ray caster
  const double sx = terrain.grid.size_x * terrain.grid.resolution_m;
  const double sy = terrain.grid.size_y * terrain.grid.resolution_m;
  rock_bins_x = std::max(1, static_cast<int>(std::ceil(sx / rock_bin_m)));
  rock_bins_y = std::max(1, static_cast<int>(std::ceil(sy / rock_bin_m)));
  rock_bins.assign(static_cast<std::size_t>(rock_bins_x) * rock_bins_y, {});
  for (int k = 0; k < static_cast<int>(rocks.size()); ++k) {
    const auto& rb = rocks[k];
    const int x0 = std::clamp(static_cast<int>((rb.center_W.x() - rb.radius_m) / rock_bin_m), 0,
                              rock_bins_x - 1);
    const int x1 = std::clamp(static_cast<int>((rb.center_W.x() + rb.radius_m) / rock_bin_m), 0,
                              rock_bins_x - 1);
    const int y0 = std::clamp(static_cast<int>((rb.center_W.y() - rb.radius_m) / rock_bin_m), 0,
                              rock_bins_y - 1);
    const int y1 = std::clamp(static_cast<int>((rb.center_W.y() + rb.radius_m) / rock_bin_m), 0,
                              rock_bins_y - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) rock_bins[y * rock_bins_x + x].push_back(k);
  }
  ray_bin_start.assign(rock_bins.size() + 1, 0);
  ray_bin_top_z.assign(rock_bins.size(), -std::numeric_limits<double>::infinity());
  ray_spheres.clear();
  for (std::size_t b = 0; b < rock_bins.size(); ++b) {
    for (int k : rock_bins[b]) {
      const RockBody& rb = rocks[k];
      ray_spheres.push_back({rb.center_W, rb.radius_m, rb.top_z_m, k});
      ray_bin_top_z[b] = std::max(ray_bin_top_z[b], rb.top_z_m);
    }
    ray_bin_start[b + 1] = static_cast<int>(ray_spheres.size());
  }
}

void World::Impl::EnsureRockShape(int k) {
  RockBody& body = rocks[k];
  if (body.object) return;
  constexpr double kMargin = 0.02;  // Bullet's contact margin, compensated by shrinking the faces
  const Rock& r = terrain.rocks[body.terrain_index];
  const Eigen::Isometry3d X_WRk =
      Eigen::Translation3d(r.center_W) * Eigen::AngleAxisd(r.yaw_rad, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d& mean = body.center_W;
  btAlignedObjectArray<btVector3> verts, planes, shrunk;
  for (const auto& v : r.hull_R) verts.push_back(bt::ToBt(Eigen::Vector3d(X_WRk * v - mean)));
  for (const Eigen::Vector4d& pl : body.hull.planes) {
    // plane in the local frame: n·q + d = 0 with q = p − mean
    btVector3 local(static_cast<btScalar>(pl.x()), static_cast<btScalar>(pl.y()),
                    static_cast<btScalar>(pl.z()));
    local[3] = static_cast<btScalar>(pl.w() + pl.head<3>().dot(mean));
    planes.push_back(local);
  }
  for (int i = 0; i < planes.size(); ++i) planes[i][3] += static_cast<btScalar>(kMargin);
  btGeometryUtil::getVerticesFromPlaneEquations(planes, shrunk);
  body.shape = std::make_unique<btConvexHullShape>();
  // Bullet's plane intersection can return far-off vertices for nearly parallel faces of
  // thin hulls (seen: a 0.24 m rock reaching 2.3 m); such a shrunk hull is not used
  bool shrunk_ok = shrunk.size() >= 4;
  for (int i = 0; i < shrunk.size() && shrunk_ok; ++i)
    shrunk_ok = bt::ToEigen(shrunk[i]).norm() <= body.radius_m + 1e-6;
  const auto& use = shrunk_ok ? shrunk : verts;
  for (int i = 0; i < use.size(); ++i) body.shape->addPoint(use[i], false);
  body.shape->recalcLocalAabb();
  body.shape->setMargin(static_cast<btScalar>(shrunk_ok ? kMargin : 0.0));
  body.object = std::make_unique<btCollisionObject>();
  body.object->setCollisionShape(body.shape.get());
  body.object->setWorldTransform(btTransform(btQuaternion::getIdentity(), bt::ToBt(mean)));
  body.object->setUserIndex(r.id);
  body.object->setFriction(static_cast<btScalar>(model.soil.friction_coefficient));
  body.object->setCollisionFlags(body.object->getCollisionFlags() |
                                 btCollisionObject::CF_STATIC_OBJECT);
  body.object->setActivationState(ISLAND_SLEEPING);  // static: no AABB update per step
}

void World::Impl::BuildRover(const Pose2Spec& start) {
  const ChassisParams& c = model.chassis;
  const WheelParams& w = model.wheels;
  const SuspensionParams& s = model.suspension;
  // chassis compound: body box and the six wheels at the top of their travel, around the COM
  X_BR = Eigen::Translation3d(0, 0, -c.com_height_m) * Eigen::Isometry3d::Identity();
  chassis_shape = std::make_unique<btCompoundShape>();
  body_shape = std::make_unique<btBoxShape>(btVector3(static_cast<btScalar>(c.body_length_m / 2),
                                                      static_cast<btScalar>(c.body_width_m / 2),
                                                      static_cast<btScalar>(c.body_height_m / 2)));
  const Eigen::Vector3d body_center_R(0, 0, c.ground_clearance_m + c.body_height_m / 2);
  chassis_shape->addChildShape(
      btTransform(btQuaternion::getIdentity(), bt::ToBt(Eigen::Vector3d(X_BR * body_center_R))),
      body_shape.get());
  // per wheel: the part of the wheel disc higher than max_step_m above its bottom (a circular
  // segment extruded over the wheel width), at the rest position: what the wheel cannot climb
  constexpr double kWheelMargin = 0.01;
  const double r_in = w.radius_m - kWheelMargin;
  const double z_cut = s.max_step_m - w.radius_m;                             // relative to the hub
  const double a_cut = std::acos(std::clamp(z_cut / w.radius_m, -1.0, 1.0));  // from the top
  for (int i = 0; i < RoverModel::kNumWheels; ++i) {
    auto hull = std::make_unique<btConvexHullShape>();
    constexpr int kSegments = 24;
    for (int k = 0; k <= kSegments; ++k) {
      const double a = -a_cut + 2.0 * a_cut * k / kSegments;  // angle from +z toward +x
      const double x = r_in * std::sin(a), z = std::max(z_cut, r_in * std::cos(a));
      for (double y : {-w.width_m / 2 + kWheelMargin, w.width_m / 2 - kWheelMargin})
        hull->addPoint(
            btVector3(static_cast<btScalar>(x), static_cast<btScalar>(y), static_cast<btScalar>(z)),
            false);
    }
    hull->recalcLocalAabb();
    hull->setMargin(static_cast<btScalar>(kWheelMargin));
    const Eigen::Vector3d hub_R = model.WheelHub_R(i);
    chassis_shape->addChildShape(
        btTransform(btQuaternion::getIdentity(), bt::ToBt(Eigen::Vector3d(X_BR * hub_R))),
        hull.get());
    wheel_shapes.push_back(std::move(hull));
  }
  // inertia of a solid box spanning the wheels (mass is spread over the whole envelope)
  btVector3 inertia(0, 0, 0);
  btBoxShape envelope(btVector3(static_cast<btScalar>(w.wheelbase_m / 2 + w.radius_m),
                                static_cast<btScalar>(w.track_m / 2), static_cast<btScalar>(0.5)));
  envelope.calculateLocalInertia(static_cast<btScalar>(c.mass_kg), inertia);

  // stand on the plane fitted to the terrain under the six wheels
  const Eigen::Isometry3d X_W_yaw = Eigen::Translation3d(start.x_m, start.y_m, 0.0) *
                                    Eigen::AngleAxisd(start.yaw_rad, Eigen::Vector3d::UnitZ());
  Eigen::Matrix<double, RoverModel::kNumWheels, 3> A;
  Eigen::Matrix<double, RoverModel::kNumWheels, 1> b;
  for (int i = 0; i < RoverModel::kNumWheels; ++i) {
    const Eigen::Vector3d hub = model.WheelHub_R(i);
    const Eigen::Vector3d p_W = X_W_yaw * Eigen::Vector3d(hub.x(), hub.y(), 0.0);
    A.row(i) << hub.x(), hub.y(), 1.0;
    b(i) = terrain.HeightAt(p_W.head<2>());
  }
  const Eigen::Vector3d plane = A.colPivHouseholderQr().solve(b);  // z = a x + b y + c in R
  const Eigen::Vector3d n_R = Eigen::Vector3d(-plane.x(), -plane.y(), 1.0).normalized();
  const Eigen::Quaterniond tilt = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n_R);
  Eigen::Isometry3d X_WR = X_W_yaw;
  X_WR.linear() = X_W_yaw.linear() * tilt.toRotationMatrix();
  // the static sag of the springs is already at the rest position: start 2 cm above it
  X_WR.translation().z() = plane.z() + 0.02;
  const Eigen::Isometry3d X_WB = X_WR * X_BR.inverse();

  btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(c.mass_kg), nullptr,
                                                chassis_shape.get(), inertia);
  info.m_startWorldTransform = bt::ToBt(X_WB);
  info.m_friction = static_cast<btScalar>(model.soil.friction_coefficient);
  info.m_restitution = 0;
  chassis = std::make_unique<btRigidBody>(info);
  chassis->setActivationState(DISABLE_DEACTIVATION);
  chassis->setUserIndex(kChassisIndex);
  world->addRigidBody(chassis.get(), btBroadphaseProxy::DefaultFilter,
                      btBroadphaseProxy::StaticFilter);
  for (auto& p : prev_suspension) p = 0.0;
  for (auto& h : hold_m) h.setZero();
  {
    btVector3 c;
    btScalar radius;
    chassis_shape->getBoundingSphere(c, radius);
    chassis_reach_m = static_cast<double>(radius + c.length());
  }
  for (int i = 0; i < RoverModel::kNumWheels; ++i) wheel_hub_B[i] = X_BR * model.WheelHub_R(i);
  state.X_WR = X_WR;
}

void World::Impl::BuildQueryWorlds() {
  query_worlds.resize(params.ray_threads);
  for (auto& q : query_worlds) {
    q.config = std::make_unique<btDefaultCollisionConfiguration>();
    q.dispatcher = std::make_unique<btCollisionDispatcher>(q.config.get());
    q.broadphase = std::make_unique<btDbvtBroadphase>();
    q.world =
        std::make_unique<btCollisionWorld>(q.dispatcher.get(), q.broadphase.get(), q.config.get());
    auto add = [&q](btCollisionShape* shape, const btTransform& X, int user) {
      auto o = std::make_unique<btCollisionObject>();
      o->setCollisionShape(shape);
      o->setWorldTransform(X);
      o->setUserIndex(user);
      q.world->addCollisionObject(o.get());
      q.objects.push_back(std::move(o));
    };
    for (auto& tile : tiles) add(tile.shape.get(), btTransform::getIdentity(), kTerrainIndex);
    for (int k = 0; k < static_cast<int>(rocks.size()); ++k) {
      EnsureRockShape(k);
      add(rocks[k].shape.get(), rocks[k].object->getWorldTransform(), rocks[k].id);
    }
    q.world->updateAabbs();
  }
}

bool World::Impl::QuadRange(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int* i0, int* i1,
                            int* j0, int* j1) const {
  if (hi.x() < lattice_xm.front() || lo.x() > lattice_xm.back() || hi.y() < lattice_ym.front() ||
      lo.y() > lattice_ym.back())
    return false;
  // the lattice is regular at mesh_resolution_m except for a shorter last step
  const int qx = static_cast<int>(lattice_xm.size()) - 1,
            qy = static_cast<int>(lattice_ym.size()) - 1;
  auto quad = [this](double v, double v0, int n) {
    return std::clamp(static_cast<int>(std::floor((v - v0) / params.mesh_resolution_m)), 0, n - 1);
  };
  *i0 = quad(lo.x(), lattice_xm.front(), qx);
  *i1 = quad(hi.x(), lattice_xm.front(), qx);
  *j0 = quad(lo.y(), lattice_ym.front(), qy);
  *j1 = quad(hi.y(), lattice_ym.front(), qy);
  return true;
}

template <class Fn>
void World::Impl::ForRocksNear(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Fn& fn) {
  if (rocks.empty()) return;
  auto bin = [this](double v, int n) {
    return std::clamp(static_cast<int>(std::floor(v / rock_bin_m)), 0, n - 1);
  };
  const int x0 = bin(lo.x(), rock_bins_x), x1 = bin(hi.x(), rock_bins_x);
  const int y0 = bin(lo.y(), rock_bins_y), y1 = bin(hi.y(), rock_bins_y);
  if (++stamp == 0) {  // wrapped: clear the marks
    std::fill(rock_stamp.begin(), rock_stamp.end(), 0u);
    stamp = 1;
  }
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      for (int k : rock_bins[y * rock_bins_x + x]) {
        if (rock_stamp[k] == stamp) continue;
        rock_stamp[k] = stamp;
        fn(k);
      }
}

World::Impl::GroundHit World::Impl::SweepGround(const Eigen::Vector3d& from,
                                                const Eigen::Vector3d& to) {
  const double r = model.wheels.radius_m;
  SphereSweep sweep(from, to, r);
  const Eigen::Vector3d lo = sweep.min_corner(), hi = sweep.max_corner();
  // terrain: every face, edge and vertex of the grid quads under the swept sphere, once each
  // (a quad's triangles are (a, b, d) and (a, d, c), as BuildTerrain makes them)
  int i0, i1, j0, j1;
  if (QuadRange(lo, hi, &i0, &i1, &j0, &j1)) {
    // the swept sphere's xy shadow lies in the disc (m, reach): features outside it are skipped
    const Eigen::Vector2d m = 0.5 * (from + to).head<2>();
    const double reach = r + 0.5 * (to - from).head<2>().norm() + 1e-6;
    const double reach2 = reach * reach;
    auto near_point = [&](const Eigen::Vector3d& p) {
      return (p.head<2>() - m).squaredNorm() <= reach2;
    };
    auto near_segment = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
      const Eigen::Vector2d e = (q - p).head<2>(), w = m - p.head<2>();
      const double u = std::clamp(w.dot(e) / std::max(e.squaredNorm(), 1e-18), 0.0, 1.0);
      return (w - u * e).squaredNorm() <= reach2;
    };
    auto near_quad = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& d) {
      const double dx = std::max({a.x() - m.x(), 0.0, m.x() - d.x()});
      const double dy = std::max({a.y() - m.y(), 0.0, m.y() - d.y()});
      return dx * dx + dy * dy <= reach2;
    };
    const int nx = i1 - i0 + 2, ny = j1 - j0 + 2;
    sweep_vertices.resize(static_cast<std::size_t>(nx) * ny);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) sweep_vertices[j * nx + i] = GridVertex(i0 + i, j0 + j);
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const Eigen::Vector3d& a = sweep_vertices[j * nx + i];
        if (near_point(a)) sweep.Vertex(a);
        if (i + 1 < nx) {
          const Eigen::Vector3d& b = sweep_vertices[j * nx + i + 1];
          if (near_segment(a, b)) sweep.Edge(a, b);
        }
        if (j + 1 < ny) {
          const Eigen::Vector3d& c = sweep_vertices[(j + 1) * nx + i];
          if (near_segment(a, c)) sweep.Edge(a, c);
        }
        if (i + 1 < nx && j + 1 < ny) {
          const Eigen::Vector3d& d = sweep_vertices[(j + 1) * nx + i + 1];
          if (!near_quad(a, d)) continue;
          const Eigen::Vector3d& b = sweep_vertices[j * nx + i + 1];
          const Eigen::Vector3d& c = sweep_vertices[(j + 1) * nx + i];
          if (near_segment(a, d)) sweep.Edge(a, d);
          sweep.Face(a, b, d);
          sweep.Face(a, d, c);
        }
      }
    }
  }
  // rocks whose bounding sphere comes within reach of the swept sphere: their exact hulls' faces,
  // edges and vertices (sim/convex_polytope.h), tagged with the rock's index + 1
  const Eigen::Vector3d d = to - from;
  const double dd = std::max(d.squaredNorm(), 1e-18);
  ForRocksNear(lo, hi, [&](int k) {
    const RockBody& rb = rocks[k];
    const double s = std::clamp((rb.center_W - from).dot(d) / dd, 0.0, 1.0);
    if ((from + s * d - rb.center_W).norm() > rb.radius_m + r) return;
    sweep.set_tag(k + 1);
    rb.hull.Sweep(&sweep, from, to, r);
  });
  GroundHit out;
  if (sweep.hit()) {
    out.hit = true;
    out.fraction = sweep.fraction();
    out.p_W = sweep.point();
    out.n_W = sweep.normal();
    if (sweep.tag() > 0) out.rock_id = rocks[sweep.tag() - 1].id;
  }
  return out;
}

World::Impl::GroundHit World::Impl::RayGround(const Eigen::Vector3d& from,
                                              const Eigen::Vector3d& to) {
  const Eigen::Vector3d d = to - from;
  const Eigen::Vector3d lo = from.cwiseMin(to), hi = from.cwiseMax(to);
  GroundHit out;
  int i0, i1, j0, j1;
  if (QuadRange(lo, hi, &i0, &i1, &j0, &j1)) {
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const Eigen::Vector3d a = GridVertex(i, j), b = GridVertex(i + 1, j),
                              c = GridVertex(i, j + 1), e = GridVertex(i + 1, j + 1);
        for (const auto& [p0, p1, p2] : {std::tuple{&a, &b, &e}, std::tuple{&a, &e, &c}}) {
          const double t = RayTriangle(from, d, *p0, *p1, *p2);
          if (t < 0.0 || t > 1.0 || (out.hit && t >= out.fraction)) continue;
          out.hit = true;
          out.fraction = t;
          out.p_W = from + t * d;
          out.n_W = (*p1 - *p0).cross(*p2 - *p0).normalized();
          if (out.n_W.dot(d) > 0.0) out.n_W = -out.n_W;
        }
      }
  }
  // rocks: clip the segment by the hull's face planes
  ForRocksNear(lo, hi, [&](int k) {
    const RockBody& rb = rocks[k];
    double t0 = 0.0, t1 = out.hit ? out.fraction : 1.0;
    int entry = -1;
    if (!rb.hull.Clip(from, d, 0.0, &t0, &t1, &entry)) return;
    const Eigen::Vector3d n =
        entry >= 0 ? Eigen::Vector3d(rb.hull.planes[entry].head<3>()) : Eigen::Vector3d(0, 0, 1);
    if (out.hit && t0 >= out.fraction) return;
    out.hit = true;
    out.fraction = t0;
    out.p_W = from + t0 * d;
    out.n_W = n;
    out.rock_id = rb.id;
  });
  return out;
}

void World::Impl::UpdateNearRocks(bool force) {
  // Bullet walks every collision object of the world each step (AABB refresh, simulation
  // islands): with 25k static rocks that cost more than the rover's dynamics. The rocks the
  // chassis can touch are those within its bounding radius; they are refreshed whenever the
  // chassis has moved half the slack since the last refresh, so none is missing in between.
  constexpr double kSlack = 1.0;
  const Eigen::Vector3d com = bt::ToEigen(chassis->getWorldTransform().getOrigin());
  if (!force && (com - near_center).norm() < 0.5 * kSlack) return;
  near_center = com;
  const double reach = chassis_reach_m + kSlack;
  near_scratch.clear();
  ForRocksNear(com - Eigen::Vector3d::Constant(reach + rock_bin_m),
               com + Eigen::Vector3d::Constant(reach + rock_bin_m), [&](int k) {
                 if ((rocks[k].center_W - com).norm() <= reach + rocks[k].radius_m)
                   near_scratch.push_back(k);
               });
  std::sort(near_scratch.begin(), near_scratch.end());
  // remove the rocks left behind, then add the new ones, in index order (deterministic)
  for (int k : near_rocks)
    if (!std::binary_search(near_scratch.begin(), near_scratch.end(), k)) {
      world->removeCollisionObject(rocks[k].object.get());
      rocks[k].in_world = false;
    }
  for (int k : near_scratch)
    if (!rocks[k].in_world) {
      EnsureRockShape(k);
      world->addCollisionObject(rocks[k].object.get(), btBroadphaseProxy::StaticFilter,
                                btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
      rocks[k].in_world = true;
    }
  near_rocks.swap(near_scratch);
}

void World::Impl::DropClimbableWheelContacts() {
  // the chassis holds each wheel's unclimbable part at the rest position; with the suspension
  // compressed by x the wheel's bottom is x higher than at rest, so a contact on that part lower
  // than max_step_m above the wheel's actual bottom is one the wheel climbs (its sweep rolls on
  // it): drop it before the solver sees it
  const SuspensionParams& sp = model.suspension;
  const btTransform& T_WB = chassis->getWorldTransform();
  const int n = dispatcher->getNumManifolds();
  for (int m = 0; m < n; ++m) {
    btPersistentManifold* pm = dispatcher->getManifoldByIndexInternal(m);
    const bool chassis_is_0 = pm->getBody0() == chassis.get();
    if (!chassis_is_0 && pm->getBody1() != chassis.get()) continue;
    for (int j = pm->getNumContacts() - 1; j >= 0; --j) {
      const btManifoldPoint& pt = pm->getContactPoint(j);
      const int child = chassis_is_0 ? pt.m_index0 : pt.m_index1;
      if (child == kBodyChild) continue;
      const int wheel = child - 1;
      // the other object's point, in the chassis frame, above the wheel's bottom now
      const btVector3 p_B =
          T_WB.invXform(chassis_is_0 ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA());
      const double bottom_B =
          wheel_hub_B[wheel].z() - model.wheels.radius_m + prev_suspension[wheel];
      if (p_B.z() - bottom_B <= sp.max_step_m + 1e-3) pm->removeContactPoint(j);
    }
  }
}

void World::Impl::UpdateWheels() {
  const WheelParams& wp = model.wheels;
  const SuspensionParams& sp = model.suspension;
  const DriveParams& dp = model.drive;
  const SoilParams& soil = model.soil;
  const btTransform& T_WB = chassis->getWorldTransform();
  const btMatrix3x3& R_WB = T_WB.getBasis();
  const btVector3 up_W = R_WB.getColumn(2);
  const btVector3 com_W = T_WB.getOrigin();
  const btVector3 v_com = chassis->getLinearVelocity();
  const btVector3 w_W = chassis->getAngularVelocity();
  const double r = wp.radius_m;
  const double travel = sp.max_step_m + sp.droop_m;
  const double static_load = model.chassis.mass_kg * gravity / RoverModel::kNumWheels;
  const double max_steer = wp.max_steer_deg * M_PI / 180.0;
  const double steer_step = wp.steer_rate_degps * M_PI / 180.0 * dt;
  const double v = state.applied.v_mps, omega = state.applied.yaw_rate_radps;

  for (int i = 0; i < RoverModel::kNumWheels; ++i) {
    WheelState& ws = state.wheels[i];
    const Eigen::Vector3d hub_R = model.WheelHub_R(i);
    // steering about the centre of rotation (0, v/ω) in R: wheel velocity v + ω × p
    double wheel_v_x = v - omega * hub_R.y(), wheel_v_y = omega * hub_R.x();
    double steer_target = 0.0, speed_sign = 1.0;
    const bool corner = (i / 2) != 1;
    if (corner && std::hypot(wheel_v_x, wheel_v_y) > 1e-9) {
      steer_target = std::atan2(wheel_v_y, wheel_v_x);
      // fold into ±90° and roll backwards instead
      if (steer_target > M_PI / 2) steer_target -= M_PI, speed_sign = -1.0;
      if (steer_target < -M_PI / 2) steer_target += M_PI, speed_sign = -1.0;
      steer_target = std::clamp(steer_target, -max_steer, max_steer);
    } else if (corner) {
      steer_target = ws.steer_rad;  // standing still: keep the wheel where it is
    }
    if (!corner) speed_sign = wheel_v_x < 0 ? -1.0 : 1.0;
    ws.steer_rad = MoveToward(ws.steer_rad, steer_target, steer_step);
    ws.target_spin_radps = std::clamp(speed_sign * std::hypot(wheel_v_x, wheel_v_y) / r,
                                      -dp.max_wheel_speed_radps, dp.max_wheel_speed_radps);

    // ground: sweep the wheel sphere from the top to the bottom of its travel
    const Eigen::Vector3d& hub_B = wheel_hub_B[i];
    const btVector3 top_W =
        T_WB * bt::ToBt(Eigen::Vector3d(hub_B + Eigen::Vector3d(0, 0, sp.max_step_m)));
    const btVector3 bottom_W =
        T_WB * bt::ToBt(Eigen::Vector3d(hub_B - Eigen::Vector3d(0, 0, sp.droop_m)));
    GroundHit ground = SweepGround(bt::ToEigen(top_W), bt::ToEigen(bottom_W));

    double load = 0.0, k_long = 0.0, k_lat = 0.0, v_x = 0.0, v_y = 0.0, mu_n = 0.0, c_rr = 0.0;
    btVector3 f_t(0, 0, 0), l_t(0, 0, 0), p_c(0, 0, 0);
    ws.in_contact = false;
    ws.rock_id = -1;
    // a hit higher than max_step_m above the wheel's bottom where it is now is a face the wheel
    // cannot climb: stand on the ground under the hub (the face meets the chassis' wheel shape)
    bool hit = ground.hit;
    double fraction = ground.fraction;
    if (hit) {
      const btVector3 bottom_now =
          top_W - up_W * static_cast<btScalar>(sp.max_step_m - prev_suspension[i] + r);
      const double step_up = (bt::ToBt(ground.p_W) - bottom_now).dot(up_W);
      if (step_up > sp.max_step_m + 1e-3) {
        const btVector3 ray_to = bottom_W - up_W * static_cast<btScalar>(r);
        ground = RayGround(bt::ToEigen(top_W), bt::ToEigen(ray_to));
        hit = ground.hit;
        if (hit) {
          // hub one radius above the ground point, as a fraction of the travel
          const double drop = ground.fraction * (travel + r) - r;
          fraction = std::clamp(drop / travel, 0.0, 1.0);
        }
      }
    }
    if (hit) {
      const double x = (1.0 - fraction) * travel - sp.droop_m;
      const double x_rate = (x - prev_suspension[i]) / dt;
      prev_suspension[i] = x;
      ws.suspension_m = x;
      load = std::clamp(static_load + sp.stiffness_npm * x + sp.damping_nspm * x_rate, 0.0,
                        sp.max_force_n);
      p_c = bt::ToBt(ground.p_W);
      btVector3 n = bt::ToBt(ground.n_W);
      if (n.length2() < 1e-12f) n = up_W;
      n.normalize();
      // wheel heading projected on the contact plane
      const btVector3 f_W = R_WB * btVector3(static_cast<btScalar>(std::cos(ws.steer_rad)),
                                             static_cast<btScalar>(std::sin(ws.steer_rad)), 0);
      f_t = f_W - n * f_W.dot(n);
      if (f_t.length2() < 1e-8f) f_t = f_W;
      f_t.normalize();
      l_t = n.cross(f_t);
      const btVector3 v_c = v_com + w_W.cross(p_c - com_W);
      v_x = v_c.dot(f_t);
      v_y = v_c.dot(l_t);
      mu_n = soil.friction_coefficient * load;
      const double v_ref = std::max(std::abs(v_x), soil.slip_reference_speed_mps);
      k_long = mu_n / (soil.slip_at_peak * v_ref);
      k_lat = mu_n / (soil.slip_angle_at_peak_rad * v_ref);
      const auto ground_class = terrain.ClassAt(bt::ToEigen(p_c).head<2>());
      c_rr = soil.rolling_resistance[ground_class ? static_cast<int>(*ground_class) : 0];
      const int user = ground.rock_id;
      ws.in_contact = load > 0.0;
      ws.rock_id = user >= 0 ? user : -1;
      ws.contact_W = bt::ToEigen(p_c);
      if (user >= 0 && load > 0.0) {
        contacts.push_back({Contact::Part::kWheelRolling, i, user, load * dt, ws.contact_W});
      }
    } else {
      prev_suspension[i] = -sp.droop_m;
      ws.suspension_m = -sp.droop_m;
    }
    ws.normal_force_n = load;

    // stand-still: a stopped rover's wheel braked, its contact held as a bristle (SoilParams)
    const bool braked = hit && load > 0.0 && soil.hold_deflection_m > 0.0 && v == 0.0 &&
                        omega == 0.0 && ws.target_spin_radps == 0.0;
    const bool holding = braked && std::hypot(v_x, v_y) < soil.standstill_speed_mps;
    // the bristle: the sliding displacement since rest, |d| <= hold_deflection_m, pulls back
    // with up to μN
    Eigen::Vector2d& held = hold_m[i];
    const double limit = soil.hold_deflection_m;
    held = holding ? Eigen::Vector2d(
                         (held + dt * Eigen::Vector2d(v_x, v_y)).cwiseMax(-limit).cwiseMin(limit))
                   : Eigen::Vector2d::Zero();
    const double hold_long = holding ? -mu_n * held.x() / limit : 0.0;
    const double hold_lat = holding ? -mu_n * held.y() / limit : 0.0;

    // wheel spin, implicit in the servo and the (linear part of the) traction law:
    // J ω' = J ω + dt (τ − r F − τ_rr), τ = K (ω* − ω') + I, F = k (ω' r − v), the integral
    // term I explicit (from the steps before)
    const double J = wp.inertia_kgm2, K = dp.speed_gain_nm_per_radps;
    const double I = braked ? 0.0 : ws.servo_integral_nm;
    const double tau_rr = c_rr * load * r * Clamp1(ws.spin_radps / 0.05);
    const double w0 = ws.spin_radps, wt = ws.target_spin_radps;
    double w1 = (J * w0 + dt * (K * wt + I + r * k_long * v_x - tau_rr)) /
                (J + dt * K + dt * r * r * k_long);
    double tau = K * (wt - w1) + I;
    double force = k_long * (w1 * r - v_x);
    // the brake: the wheel stays at zero spin while the torque to hold it is within brake_torque_nm
    const double held_force = std::clamp(-k_long * v_x + hold_long, -mu_n, mu_n);
    if (braked && std::abs(r * held_force) <= dp.brake_torque_nm) {
      w1 = 0.0;
      force = held_force;
      tau = 0.0;  // the brake holds, not the motor: no motor torque, no copper loss
    } else if (std::abs(tau) > dp.max_torque_nm) {
      tau = std::copysign(dp.max_torque_nm, tau);
      w1 = (J * w0 + dt * (tau + r * k_long * v_x - tau_rr)) / (J + dt * r * r * k_long);
      force = k_long * (w1 * r - v_x);
    }
    if (std::abs(force) > mu_n) {
      force = std::copysign(mu_n, force);
      w1 = (J * w0 + dt * (K * wt + I - r * force - tau_rr)) / (J + dt * K);
      tau = K * (wt - w1) + I;
      if (std::abs(tau) > dp.max_torque_nm) {
        tau = std::copysign(dp.max_torque_nm, tau);
        w1 = w0 + dt * (tau - r * force - tau_rr) / J;
      }
    }
    // the integral: reset while braked, held while the torque saturates in the error's direction
    const double error = wt - w1;
    const bool saturated = std::abs(tau) >= dp.max_torque_nm - 1e-9 && error * tau > 0.0;
    if (braked || dp.speed_integral_time_s <= 0.0)
      ws.servo_integral_nm = 0.0;
    else if (!saturated)
      ws.servo_integral_nm = std::clamp(I + K * dt * error / dp.speed_integral_time_s,
                                        -dp.max_torque_nm, dp.max_torque_nm);
    ws.spin_radps = w1;
    ws.torque_nm = tau;
    ws.ground_speed_mps = v_x;
    const double roll_speed = w1 * r;
    const double ref = std::max(std::abs(roll_speed), std::abs(v_x));
    ws.slip = (ws.in_contact && ref > 0.01) ? Clamp1((roll_speed - v_x) / ref) : 0.0;

    if (load <= 0.0) continue;
    // lateral force, clipped to what the friction circle leaves
    const double lat_max = std::sqrt(std::max(0.0, mu_n * mu_n - force * force));
    const double lateral = std::clamp(-k_lat * v_y + hold_lat, -lat_max, lat_max);
    const btVector3 f_total = up_W * static_cast<btScalar>(load) +
                              f_t * static_cast<btScalar>(force) +
                              l_t * static_cast<btScalar>(lateral);
    chassis->applyForce(f_total, p_c - com_W);
  }
}

void World::Impl::CollectContacts() {
  const int n = dispatcher->getNumManifolds();
  for (int m = 0; m < n; ++m) {
    const btPersistentManifold* pm = dispatcher->getManifoldByIndexInternal(m);
    const bool chassis_is_0 = pm->getBody0() == chassis.get();
    const bool chassis_is_1 = pm->getBody1() == chassis.get();
    if (!chassis_is_0 && !chassis_is_1) continue;
    const btCollisionObject* other = chassis_is_0 ? pm->getBody1() : pm->getBody0();
    const int user = other->getUserIndex();
    for (int j = 0; j < pm->getNumContacts(); ++j) {
      const btManifoldPoint& pt = pm->getContactPoint(j);
      if (pt.getDistance() > 0.005f && pt.getAppliedImpulse() <= 0.0f) continue;
      const int child = chassis_is_0 ? pt.m_index0 : pt.m_index1;
      Contact c;
      c.part = child == kBodyChild ? Contact::Part::kBody : Contact::Part::kWheelBlocked;
      c.wheel = child == kBodyChild ? -1 : child - 1;
      c.rock_id = user >= 0 ? user : -1;
      c.impulse_ns = pt.getAppliedImpulse();
      c.p_W = bt::ToEigen(chassis_is_0 ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
      contacts.push_back(c);
    }
  }
}

bool World::Impl::CheckBlowUp() {
  const btTransform& T = chassis->getWorldTransform();
  const btVector3 v = chassis->getLinearVelocity(), w = chassis->getAngularVelocity();
  std::ostringstream why;
  bool finite = true;
  for (int i = 0; i < 3; ++i)
    finite =
        finite && std::isfinite(T.getOrigin()[i]) && std::isfinite(v[i]) && std::isfinite(w[i]);
  for (const auto& ws : state.wheels) finite = finite && std::isfinite(ws.spin_radps);
  if (!finite) {
    why << "non-finite rover state at t = " << t << " s (step " << steps << ")";
  } else if (v.length() > params.blowup_speed_mps || w.length() > params.blowup_speed_mps) {
    why << "exploding velocity at t = " << t << " s (step " << steps << "): |v| = " << v.length()
        << " m/s, |w| = " << w.length() << " rad/s, limit " << params.blowup_speed_mps;
  } else {
    return false;
  }
  blowup = why.str();
  return true;
}

void World::Impl::UpdateState() {
  const btTransform& T = chassis->getWorldTransform();
  const Eigen::Isometry3d X_WB = bt::ToEigen(T);
  const btVector3 v = chassis->getLinearVelocity();
  state.t_s = t;
  state.X_WR = X_WB * X_BR;
  const Eigen::Vector3d w = bt::ToEigen(chassis->getAngularVelocity());
  const Eigen::Vector3d r_BR_W = X_WB.linear() * X_BR.translation();
  state.w_W = w;
  state.v_W = bt::ToEigen(v) + w.cross(r_BR_W);
  state.a_W = bt::ToEigen((v - prev_velocity) / static_cast<btScalar>(dt));
  prev_velocity = v;
}

double World::Impl::RayCast(const btVector3& o, const btVector3& d, double max_range) const {
  // the ground first: most rays meet it, and a rock counts only before the ground's hit
  const Eigen::Vector3d oe(o.x(), o.y(), o.z()), de(d.x(), d.y(), d.z());
  const double ground = ground_rays->Cast(oe, de, max_range);
  const double bound = ground >= 0.0 ? ground : max_range;
  const double rock = RockRay(o, d, bound);
  if (rock < bound) return rock;
  return ground;
}

double World::Impl::RockRay(const btVector3& o, const btVector3& d, double bound) const {
  // walk the rock bins along the ray (2D DDA), stop once a hit is nearer than the next bin
  double best = bound;
  const double ox = o.x(), oy = o.y(), dx = d.x(), dy = d.y();
  int bx = static_cast<int>(std::floor(ox / rock_bin_m));
  int by = static_cast<int>(std::floor(oy / rock_bin_m));
  const int step_x = dx > 0 ? 1 : -1, step_y = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double t_dx = std::abs(dx) > 1e-12 ? rock_bin_m / std::abs(dx) : inf;
  const double t_dy = std::abs(dy) > 1e-12 ? rock_bin_m / std::abs(dy) : inf;
  double t_nx = std::abs(dx) > 1e-12
                    ? ((dx > 0 ? (bx + 1) * rock_bin_m - ox : ox - bx * rock_bin_m) / std::abs(dx))
                    : inf;
  double t_ny = std::abs(dy) > 1e-12
                    ? ((dy > 0 ? (by + 1) * rock_bin_m - oy : oy - by * rock_bin_m) / std::abs(dy))
                    : inf;
  double t_enter = 0.0;
  const Eigen::Vector3d oe(o.x(), o.y(), o.z()), de(d.x(), d.y(), d.z());
  while (t_enter < best) {
    if (bx >= 0 && by >= 0 && bx < rock_bins_x && by < rock_bins_y) {
      const int bin = by * rock_bins_x + bx;
      // the ray crosses the bin wholly above its highest rock: no rock of it can be hit here
      // (a rock's hit lies in the bin under the hit point, and every bin its disc overlaps
      // lists it)
      const double t_leave = std::min({t_nx, t_ny, best});
      const double z_low = std::min(oe.z() + t_enter * de.z(), oe.z() + t_leave * de.z());
      if (!(z_low > ray_bin_top_z[bin] + 1e-3)) {
        for (int r = ray_bin_start[bin]; r < ray_bin_start[bin + 1]; ++r) {
          const RaySphere& sp = ray_spheres[r];
          // bounding sphere
          const Eigen::Vector3d oc = oe - sp.center_W;
          const double b = oc.dot(de), c = oc.squaredNorm() - sp.radius_m * sp.radius_m;
          if (c > 0 && (b > 0 || b * b - c < 0)) continue;
          {
            // the chord through the sphere wholly above the rock's top: a miss (rocks are flatter
            // than their spheres, and lidar rays skim the ground above most of them)
            const double root = std::sqrt(std::max(0.0, b * b - c));
            const double ta = std::max(0.0, -b - root), tb = std::min(best, -b + root);
            if (oe.z() + ta * de.z() > sp.top_z_m && oe.z() + tb * de.z() > sp.top_z_m) continue;
          }
          // exact convex polytope: clip the ray by every face plane
          double t0 = 0.0, t1 = best;
          if (!rocks[sp.rock].hull.Clip(oe, de, 0.0, &t0, &t1)) continue;
          if (t0 < best) best = t0;
        }
      }
    }
    // next bin; outside the bin grid on a ray moving away, stop
    if (t_nx < t_ny) {
      t_enter = t_nx;
      t_nx += t_dx;
      bx += step_x;
    } else {
      t_enter = t_ny;
      t_ny += t_dy;
      by += step_y;
    }
    if (t_enter == inf) break;
    if ((bx < 0 && step_x < 0) || (by < 0 && step_y < 0) || (bx >= rock_bins_x && step_x > 0) ||
        (by >= rock_bins_y && step_y > 0))
      break;
  }
  return best;
}

double World::Impl::RayCastBullet(const btCollisionWorld& w, const btVector3& o, const btVector3& d,
                                  double max_range) const {
  const btVector3 to = o + d * static_cast<btScalar>(max_range);
  btCollisionWorld::ClosestRayResultCallback cb(o, to);
  cb.m_flags = btTriangleRaycastCallback::kF_FilterBackfaces;
  w.rayTest(o, to, cb);
  return cb.hasHit() ? cb.m_closestHitFraction * max_range : -1.0;
}

World::World(const TerrainModel& terrain, const RoverModel& model, const WorldParams& params,
             const Pose2Spec& start) {
  params.Validate();
  model.Validate();
  impl_ = std::make_unique<Impl>(terrain, model, params);
  Impl& m = *impl_;
  m.dt = 1.0 / params.physics_rate_hz;
  m.gravity = terrain.spec.gravity_mps2;
  m.config = std::make_unique<btDefaultCollisionConfiguration>();
  m.dispatcher = std::make_unique<btCollisionDispatcher>(m.config.get());
  m.broadphase = std::make_unique<btDbvtBroadphase>();
  m.solver = std::make_unique<btSequentialImpulseConstraintSolver>();
  m.world = std::make_unique<RoverDynamicsWorld>(m.dispatcher.get(), m.broadphase.get(),
                                                 m.solver.get(), m.config.get());
  m.world->after_collision = [&m] { m.DropClimbableWheelContacts(); };
  m.world->setGravity(btVector3(0, 0, static_cast<btScalar>(-m.gravity)));
  m.world->getSolverInfo().m_numIterations = 10;
  // only the chassis moves: without this Bullet recomputes every rock's AABB every step
  m.world->setForceUpdateAllAabbs(false);
  m.BuildTerrain();
  m.BuildRocks();
  m.BuildRover(start);
  m.UpdateNearRocks(true);
  m.world->updateAabbs();
  m.UpdateState();
  m.prev_velocity = btVector3(0, 0, 0);
}

World::~World() = default;

void World::SetCommand(const DriveCommand& command) {
  const DriveParams& d = impl_->model.drive;
  impl_->state.command.v_mps = std::clamp(command.v_mps, -d.max_speed_mps, d.max_speed_mps);
  impl_->state.command.yaw_rate_radps =
      std::clamp(command.yaw_rate_radps, -d.max_yaw_rate_radps, d.max_yaw_rate_radps);
}

StepStatus World::Step() {
  Impl& m = *impl_;
  ROVER_DEMAND(m.blowup.empty());
  const DriveParams& d = m.model.drive;
  m.contacts.clear();
  // the acceleration limits act on the command
  m.state.applied.v_mps =
      MoveToward(m.state.applied.v_mps, m.state.command.v_mps, d.max_accel_mps2 * m.dt);
  m.state.applied.yaw_rate_radps =
      MoveToward(m.state.applied.yaw_rate_radps, m.state.command.yaw_rate_radps,
                 d.max_yaw_accel_radps2 * m.dt);
  m.UpdateNearRocks(false);
  m.UpdateWheels();
  m.world->stepSimulation(static_cast<btScalar>(m.dt), 0, static_cast<btScalar>(m.dt));
  m.t = (m.steps + 1) / m.params.physics_rate_hz;
  ++m.steps;
  if (m.CheckBlowUp()) return StepStatus::kBlowUp;
  m.CollectContacts();
  m.UpdateState();
  return StepStatus::kOk;
}

StepStatus World::StepTo(double t_s) {
  while (impl_->t < t_s - 1e-9) {
    if (Step() == StepStatus::kBlowUp) return StepStatus::kBlowUp;
  }
  return StepStatus::kOk;
}

double World::time_s() const { return impl_->t; }
double World::dt_s() const { return impl_->dt; }
long World::step_count() const { return impl_->steps; }
const RoverState& World::state() const { return impl_->state; }
const std::vector<Contact>& World::contacts() const { return impl_->contacts; }
const std::string& World::blowup_reason() const { return impl_->blowup; }
const TerrainModel& World::terrain() const { return impl_->terrain; }
const RoverModel& World::model() const { return impl_->model; }
const WorldParams& World::params() const { return impl_->params; }
double World::gravity_mps2() const { return impl_->gravity; }
int World::num_tiles() const { return static_cast<int>(impl_->tiles.size()); }
int World::num_triangles() const {
  long n = 0;
  for (const auto& t : impl_->tiles) n += static_cast<long>(t.indices.size() / 3);
  return static_cast<int>(n);
}

namespace {

template <class Fn>
void ParallelFor(int n, int threads, const Fn& fn) {
  threads = std::clamp(threads, 1, std::max(1, n));
  if (threads == 1) {
    fn(0, 0, n);
    return;
  }
  // chunks handed out in order to whichever thread is free: the costly rays (those that reach
  // far) bunch together in a scan, and on a shared machine one thread may be descheduled
  constexpr int kChunk = 512;
  std::atomic<int> next{0};
  const auto work = [&](int k) {
    for (int b; (b = next.fetch_add(kChunk)) < n;) fn(k, b, std::min(n, b + kChunk));
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(work, k);
  work(0);
  for (auto& th : pool) th.join();
}

}  // namespace

void World::CastRays(const Eigen::Vector3d& origin_W, const std::vector<Eigen::Vector3f>& dirs_W,
                     double max_range_m, int threads, std::vector<float>* ranges_m) const {
  ROVER_DEMAND(ranges_m != nullptr);
  ranges_m->resize(dirs_W.size());
  const btVector3 o = bt::ToBt(origin_W);
  const Impl& m = *impl_;
  ParallelFor(static_cast<int>(dirs_W.size()), std::min(threads, m.params.ray_threads),
              [&](int, int b, int e) {
                for (int i = b; i < e; ++i)
                  (*ranges_m)[i] =
                      static_cast<float>(m.RayCast(o, bt::ToBt(dirs_W[i]), max_range_m));
              });
}

void World::CastRaysBullet(const Eigen::Vector3d& origin_W,
                           const std::vector<Eigen::Vector3f>& dirs_W, double max_range_m,
                           int threads, std::vector<float>* ranges_m) const {
  ROVER_DEMAND(ranges_m != nullptr);
  ranges_m->resize(dirs_W.size());
  const btVector3 o = bt::ToBt(origin_W);
  std::call_once(impl_->query_worlds_built, [this] { impl_->BuildQueryWorlds(); });
  const Impl& m = *impl_;
  ParallelFor(static_cast<int>(dirs_W.size()), std::min(threads, m.params.ray_threads),
              [&](int k, int b, int e) {
                const btCollisionWorld& w = *m.query_worlds[k].world;
                for (int i = b; i < e; ++i)
                  (*ranges_m)[i] =
                      static_cast<float>(m.RayCastBullet(w, o, bt::ToBt(dirs_W[i]), max_range_m));
              });
}

}  // namespace rover::sim
