#pragma once
/// sim::World: the Bullet simulation of one rover on one terrain. This class is the one RAII owner
/// of every Bullet object in rovernav (its header has no Bullet types: they live in world.cc).
///
/// Terrain: the TerrainModel's height raster becomes square tiles of btBvhTriangleMeshShape
/// (quantized BVH) sampled every WorldParams::mesh_resolution_m from the cell centres; each quad
/// of the lattice holds the triangles (a, b, d) and (a, d, c). Rocks are static btConvexHullShape
/// bodies. Gravity is TerrainModel::spec.gravity_mps2.
///
/// Rover: one rigid chassis, Bullet's btRigidBody (box body + per wheel the part of the wheel
/// higher than max_step_m above its bottom, at the rest position: what the wheel cannot climb)
/// with six swept-sphere wheels. Per wheel and per step: the first ground contact of the wheel
/// sphere swept from the top to the bottom of its travel, a spring-damper gives the normal load,
/// the wheel's spin is integrated implicitly against its motor (speed servo with a torque limit)
/// and the soil (regularised Coulomb traction, rolling resistance per ground class), and the
/// contact forces are applied to the chassis. Steering is all-wheel about one centre of rotation
/// (see sim/rover_model.h for why).
///
/// Cost (the physics runs ~25× faster than with Bullet's own sweeps and a world of every rock):
///  - the wheel sweep meets the terrain in closed form (sim/sphere_sweep.h) on the few lattice
///    faces, edges and vertices under the wheel, indexed directly from the grid, instead of a
///    btCollisionWorld::convexSweepTest through the broadphase with GJK per triangle. It is the
///    exact swept-sphere contact, so a flat stretch gives the face normal and edges no jolt
///    (no internal-edge correction is needed; the chassis' own, rare, terrain contacts take
///    Bullet's normals as they come). Rocks near the sweep (rock bins + bounding spheres) are
///    swept against their exact hulls' faces, edges and vertices the same way
///    (sim/convex_polytope.h) instead of Bullet's btContinuousConvexCollision (GJK
///    conservative advancement, which also rounds the hull's edges by its margin; 63 % of the
///    closed loop's physics before);
///  - the dynamics world holds the chassis, the terrain tiles and only the rocks within reach
///    of the chassis (refreshed whenever it has moved 0.5 m; 1 m of slack), since Bullet walks
///    every object each step (AABBs, islands); the ray casters' worlds hold every rock.
/// Chassis–rock and chassis–terrain contacts stay Bullet's (narrowphase, manifolds, solver): a
/// rock taller than the climbable step blocks, deflects, tips or high-centres the rover. A contact
/// on a wheel's unclimbable part that lies less than max_step_m above that wheel's bottom as
/// the suspension holds it now (the part is fixed at rest; a compressed wheel sits higher) is
/// dropped before the solver: the wheel climbs what lies there.
///
/// Time: a fixed physics step (1 / WorldParams::physics_rate_hz), independent of the caller's
/// control rate; Step() advances exactly one step. Deterministic: the same terrain, model, start
/// and command sequence give the same states bit for bit (single-threaded physics, no clock).
///
/// Ray casting (sensors, see sim/lidar.h, sim/depth_camera.h): against the terrain and the rocks
/// (not the rover itself), on up to WorldParams::ray_threads threads. CastRays walks the tiles'
/// own triangles as a grid (sim/heightfield_ray.h) and the rock bins by DDA with each rock's
/// exact planes; CastRaysBullet is Bullet's rayTest through one btCollisionWorld per thread
/// holding the shared shapes (one shared world across threads returns wrong hits), kept as the
/// reference the tests and `rover bench sim` compare against.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sim/rover_model.h"
#include "sim/terrain/terrain_model.h"

namespace rover::sim {

struct WorldParams {
  double physics_rate_hz{240.0};  ///< fixed step rate, 60..10000 Hz
  /// Physics/ray mesh spacing. 0.2 m (twice the 0.1 m raster) by default: the 0.6 m wheel spans
  /// three triangles, so the contact is as smooth as at 0.1 m; the generated relief has no
  /// detail shorter than ~1 m outside the rocks (which are separate hulls); ray ranges on the
  /// mesh differ from the bilinear raster by < 1 mm on such relief; and a 400 m × 400 m scene
  /// takes 8 M triangles (~0.6 GiB with BVH and edge info) instead of 32 M (> 2 GiB).
  /// Must be a whole multiple of the raster resolution.
  double mesh_resolution_m{0.2};
  int tile_cells{128};            ///< mesh quads per tile side, 8..1024
  double blowup_speed_mps{50.0};  ///< |v| or |ω|·1 m above this ends the run (kBlowUp)
  int ray_threads{2};             ///< threads for ray casting, 1..16

  void Validate() const;
};

/// A (v, ω) command in the rover frame: forward speed and yaw rate.
struct DriveCommand {
  double v_mps{0.0};
  double yaw_rate_radps{0.0};
};

/// One wheel after a step.
struct WheelState {
  double steer_rad{0.0};   ///< steering angle about the body z axis (0 = straight ahead)
  double spin_radps{0.0};  ///< wheel spin (positive rolls forward along the steer heading)
  double target_spin_radps{0.0};
  double torque_nm{0.0};         ///< motor torque at the axle
  double servo_integral_nm{0.0};  ///< the speed servo's integral term (DriveParams)
  double normal_force_n{0.0};    ///< suspension load (0 = wheel off the ground)
  double ground_speed_mps{0.0};  ///< contact-point speed along the wheel's heading
  /// Longitudinal slip (ωr − v)/max(|ωr|, |v|) in [−1, 1]: > 0 spinning (driving), < 0 skidding
  /// (braking); 0 when both speeds are below 1 cm/s or the wheel is off the ground.
  double slip{0.0};
  double suspension_m{0.0};  ///< hub above its rest position, −droop..max_step
  bool in_contact{false};
  int rock_id{-1};  ///< rock the wheel stands on; −1 ground or none
  Eigen::Vector3d contact_W{0, 0, 0};
};

/// Attitude angles of a rover frame (FLU): yaw of the x axis about +z, pitch positive nose down,
/// roll positive right side down; shared by the truth (RoverState) and the estimate.
double YawOf(const Eigen::Isometry3d& X_WR);
double PitchOf(const Eigen::Isometry3d& X_WR);
double RollOf(const Eigen::Isometry3d& X_WR);

/// The rover's state after a step (truth: for metrics, the safety monitor and sensors).
struct RoverState {
  double t_s{0.0};
  Eigen::Isometry3d X_WR{Eigen::Isometry3d::Identity()};  ///< rover frame (see rover_model.h)
  Eigen::Vector3d v_W{0, 0, 0};                           ///< velocity of the R origin, world frame
  Eigen::Vector3d w_W{0, 0, 0};                           ///< angular velocity, world frame
  Eigen::Vector3d a_W{0, 0, 0};  ///< linear acceleration of the centre of mass (last step)
  DriveCommand command;          ///< last command given
  DriveCommand applied;          ///< the command after the acceleration limits
  std::array<WheelState, RoverModel::kNumWheels> wheels;

  double yaw_rad() const { return YawOf(X_WR); }
  double roll_rad() const { return RollOf(X_WR); }
  double pitch_rad() const { return PitchOf(X_WR); }
  /// Speed along the rover's x axis.
  double forward_speed_mps() const;
};

/// A rover–world contact in the last step.
struct Contact {
  enum class Part { kBody, kWheelBlocked, kWheelRolling };
  Part part{Part::kBody};  ///< body box; a wheel at the top of its travel; a wheel rolling on it
  int wheel{-1};           ///< 0..5 for wheel parts, −1 for the body
  int rock_id{-1};         ///< −1 = terrain
  double impulse_ns{0.0};  ///< normal impulse of the step (rolling: load × dt)
  Eigen::Vector3d p_W{0, 0, 0};
};

enum class StepStatus { kOk, kBlowUp };

class World {
 public:
  /// Builds the terrain tiles, rocks and the rover standing at `start` (x, y, yaw; height and tilt
  /// from the terrain under the wheels). `terrain` must outlive the World.
  /// @throws std::invalid_argument for invalid params or model (field named).
  World(const TerrainModel& terrain, const RoverModel& model, const WorldParams& params,
        const Pose2Spec& start);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// The command held until the next call; clamped to the model's limits.
  void SetCommand(const DriveCommand& command);
  /// Advances one physics step. kBlowUp when the state became non-finite or exploded; the state
  /// then keeps the last good values and further steps are refused (ROVER_DEMAND).
  StepStatus Step();
  /// Steps until time_s() ≥ t_s (at least zero steps). Stops early on a blow-up.
  StepStatus StepTo(double t_s);

  double time_s() const;
  double dt_s() const;
  long step_count() const;
  const RoverState& state() const;
  /// Contacts of the last step (body and wheel structure from Bullet's manifolds, wheel rolling
  /// contacts on rocks from the sweeps).
  const std::vector<Contact>& contacts() const;
  /// What went wrong when Step() returned kBlowUp (empty otherwise).
  const std::string& blowup_reason() const;
  const TerrainModel& terrain() const;
  const RoverModel& model() const;
  const WorldParams& params() const;
  double gravity_mps2() const;
  int num_triangles() const;
  int num_tiles() const;

  /// Casts rays from `origin_W` along unit `dirs_W`. `ranges_m[i]` = distance to the first hit
  /// within max_range_m, or −1 for no hit. Uses `threads` (≤ params().ray_threads) threads.
  /// The terrain lattice is walked block by block and quad by quad along the ray, stopping at the
  /// first hit (sim/heightfield_ray.h); rocks count only before that hit and are tested against
  /// their bounding spheres first.
  void CastRays(const Eigen::Vector3d& origin_W, const std::vector<Eigen::Vector3f>& dirs_W,
                double max_range_m, int threads, std::vector<float>* ranges_m) const;
  /// The same through Bullet's own btCollisionWorld::rayTest per ray (the reference the batched
  /// caster is checked and benchmarked against).
  void CastRaysBullet(const Eigen::Vector3d& origin_W, const std::vector<Eigen::Vector3f>& dirs_W,
                      double max_range_m, int threads, std::vector<float>* ranges_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rover::sim
