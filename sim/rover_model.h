#pragma once
/// RoverModel: the immutable parameters of the simulated rover (MuJoCo's model/state split; the
/// state lives in sim::World). Loaded from assets/rovers/<name>.json by tools/rover_model_io.h;
/// every field below is documented with its unit and the source or reasoning of its default.
///
/// The defaults describe the paper's rover: 3.3 m × 3.2 m × 1.85 m, six wheels, about one tonne,
/// driving on Mars. Flight references: Curiosity (MSL: 899 kg, 3.0 × 2.8 × 2.1 m, 0.50 m wheels
/// 0.40 m wide, 0.60 m ground clearance, rated for 45° static tilt, 30° drive limit, 0.65 m
/// obstacles), Perseverance (1025 kg, 0.526 m wheels), MER (174 kg, needed ~100 W to drive).
///
/// Frames: rover frame R is FLU (x forward, y left, z up) with its origin on the ground plane
/// under the geometric centre of the wheels when the rover stands at rest on flat ground. The
/// Bullet chassis body sits at the centre of mass, R + (0, 0, com_height_m).
///
/// Locomotion: six wheels with all-wheel steering about one instantaneous centre of rotation
/// (the corner wheels steer, the middle wheels are fixed in heading, as on MSL and Mars 2020;
/// see WheelSteering in world.cc). Chosen over skid steering because (a) a skid-steered
/// 2.5 m × 2.8 m wheelbase × track is nearly square, so turning would scrub every wheel sideways
/// at a large energy cost and with a turn radius set by soil friction rather than by the command;
/// (b) steered wheels roll without lateral scrub, so the commanded (v, ω) gives the turn radius
/// v/ω and the measured slip is the soil's, not the steering scheme's.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace rover::sim {

/// The chassis: mass, size and the body box that collides (belly, sides).
struct ChassisParams {
  double mass_kg{1000.0};           ///< total mass; between MSL (899 kg) and M2020 (1025 kg)
  double overall_length_m{3.3};     ///< paper's envelope, x (wheels included)
  double overall_width_m{3.2};      ///< paper's envelope, y (wheels included)
  double overall_height_m{1.85};    ///< paper's envelope, z (mast included)
  double body_length_m{2.4};        ///< collision box of the body (x); fits between the wheels
  double body_width_m{2.0};         ///< collision box (y); track minus a wheel width, minus margin
  double body_height_m{0.55};       ///< collision box (z), above the belly
  double ground_clearance_m{0.60};  ///< belly height above flat ground at rest (MSL/M2020: 0.60 m)
  double com_height_m{0.95};        ///< centre of mass above ground at rest (inside the body box)

  template <class A>
  void Serialize(A* a) {
    a->Visit("mass_kg", &mass_kg);
    a->Visit("overall_length_m", &overall_length_m);
    a->Visit("overall_width_m", &overall_width_m);
    a->Visit("overall_height_m", &overall_height_m);
    a->Visit("body_length_m", &body_length_m);
    a->Visit("body_width_m", &body_width_m);
    a->Visit("body_height_m", &body_height_m);
    a->Visit("ground_clearance_m", &ground_clearance_m);
    a->Visit("com_height_m", &com_height_m);
  }
  void Validate() const;
};

/// Wheels and where they sit. Wheel i: 0 front-left, 1 front-right, 2 middle-left,
/// 3 middle-right, 4 rear-left, 5 rear-right.
struct WheelParams {
  double radius_m{0.40};       ///< the Lunar Roving Vehicle's 0.41 m: a 3.3 m rover on 0.26 m
                               ///< (M2020) wheels could climb only 0.22 m, below the 0.23 m
                               ///< rocks of the paper's flat ground
  double width_m{0.40};        ///< MSL's wheel width
  double track_m{2.8};         ///< lateral distance of wheel centres: envelope 3.2 m − one width
  double wheelbase_m{2.5};     ///< front-to-rear axle distance: envelope 3.3 m − one diameter
  double middle_x_m{0.0};      ///< x of the middle axle in R (0 = midway)
  double inertia_kgm2{2.0};    ///< wheel + gearbox inertia reflected to the wheel axle
  double max_steer_deg{90.0};  ///< corner-wheel steering range ± (MSL steers ±90° for point turns)
  double steer_rate_degps{60.0};  ///< corner steering actuator speed

  template <class A>
  void Serialize(A* a) {
    a->Visit("radius_m", &radius_m);
    a->Visit("width_m", &width_m);
    a->Visit("track_m", &track_m);
    a->Visit("wheelbase_m", &wheelbase_m);
    a->Visit("middle_x_m", &middle_x_m);
    a->Visit("inertia_kgm2", &inertia_kgm2);
    a->Visit("max_steer_deg", &max_steer_deg);
    a->Visit("steer_rate_degps", &steer_rate_degps);
  }
  void Validate() const;
};

/// Suspension: one spring-damper per wheel along the body's z axis. The wheel finds the ground
/// by a convex sweep of a sphere of the wheel's radius from the top of its travel
/// (hub + max_step_m) down to the bottom (hub − droop_m). A hit counts as rolling contact only
/// when the contact lies within the angle θ_max from the wheel's bottom that a step of
/// max_step_m makes at first touch (cos θ_max = 1 − max_step_m / radius_m); a steeper contact is
/// a face the wheel cannot climb, and the wheel then stands on the ground found by a ray under
/// its hub. What the wheel cannot climb is blocked physically: the chassis' collision shape holds,
/// per wheel, the part of the wheel (at rest) that lies higher than max_step_m above its
/// bottom, so a taller face meets it and stops, deflects or tips the rover.
struct SuspensionParams {
  double max_step_m{0.33};       ///< highest step a wheel can climb, < radius (= upward travel).
                                 ///< MSL is rated for 0.65 m with its rocker-bogie; an
                                 ///< independent spring per wheel is credited 0.83 wheel radii
  double droop_m{0.30};          ///< downward travel below the rest position
  double stiffness_npm{4000.0};  ///< ≈ 1.6× the static wheel load (618 N) per 0.33 m
  double damping_nspm{1500.0};   ///< ≈ 0.6 of critical for a sixth of the mass
  double max_force_n{3000.0};    ///< ≈ 5× the static wheel load at Mars gravity (Bullet's 6000 N
                                 ///< default is a terrestrial car's)

  template <class A>
  void Serialize(A* a) {
    a->Visit("max_step_m", &max_step_m);
    a->Visit("droop_m", &droop_m);
    a->Visit("stiffness_npm", &stiffness_npm);
    a->Visit("damping_nspm", &damping_nspm);
    a->Visit("max_force_n", &max_force_n);
  }
  void Validate() const;
};

/// Drive motors (one per wheel) and the command limits.
struct DriveParams {
  double max_torque_nm{150.0};            ///< per wheel at the axle: 6 × 150 / 0.4 = 2250 N pulls
                                          ///< 1 t up 37° in Mars gravity (traction limits first)
  /// Holding brake per wheel, engaged while the rover is commanded to stop: sized to hold the
  /// most loaded wheel up to the soil's friction limit (0.4 m × 0.6 × ~900 N on a 30° slope,
  /// where the downhill pair carries the load), above the motor's 150, 0.1..1e5 N·m.
  double brake_torque_nm{300.0};
  double max_wheel_speed_radps{8.0};      ///< 3.2 m/s at 0.4 m; the paper drives at up to 2 m/s
  double speed_gain_nm_per_radps{400.0};  ///< proportional wheel-speed servo gain
  /// The servo's integral time T_i, τ = K·(e + ∫e dt / T_i) (the integral clamped to
  /// ±max_torque_nm and held while the torque saturates; reset while braked), 0..100 s;
  /// 0 = proportional only. A proportional servo's torque is K·e: 400 × 0.25 rad/s = 100 N·m
  /// per wheel at a 0.1 m/s command, what a 16° climb in challenging soil needs, so the rover
  /// stalled there under the grid modes' slowest commands (Gale multi seeds 18 and 20).
  double speed_integral_time_s{0.5};
  double motor_efficiency{0.70};  ///< gearmotor electrical → mechanical (brushless + planetary)
  double copper_loss_w_per_nm2{0.002};  ///< I²R loss per wheel = this × torque² (30 W at 120 N·m)
  double max_speed_mps{2.2};            ///< command clamp (|v|)
  double max_accel_mps2{0.5};           ///< command rate limit on v
  double max_yaw_rate_radps{0.6};       ///< command clamp (|ω|)
  double max_yaw_accel_radps2{0.6};     ///< command rate limit on ω

  template <class A>
  void Serialize(A* a) {
    a->Visit("max_torque_nm", &max_torque_nm);
    a->Visit("brake_torque_nm", &brake_torque_nm);
    a->Visit("max_wheel_speed_radps", &max_wheel_speed_radps);
    a->Visit("speed_gain_nm_per_radps", &speed_gain_nm_per_radps);
    a->Visit("speed_integral_time_s", &speed_integral_time_s);
    a->Visit("motor_efficiency", &motor_efficiency);
    a->Visit("copper_loss_w_per_nm2", &copper_loss_w_per_nm2);
    a->Visit("max_speed_mps", &max_speed_mps);
    a->Visit("max_accel_mps2", &max_accel_mps2);
    a->Visit("max_yaw_rate_radps", &max_yaw_rate_radps);
    a->Visit("max_yaw_accel_radps2", &max_yaw_accel_radps2);
  }
  void Validate() const;
};

/// Wheel–soil contact: Coulomb friction with a regularised slip curve. Longitudinal force
/// F = μN·clamp(slip / slip_at_peak), slip = (ωr − v)/max(|v|, slip_reference_speed_mps);
/// lateral force likewise with the slip angle; the pair is clipped to the friction circle.
/// Rolling resistance is a torque c_rr·N·r at the axle, with c_rr per ground class.
/// Stand-still: that slip law is a damper (no force without a sliding speed), so a parked rover
/// would creep down any slope, and its velocity-servoed wheels roll back under the load (11 cm/s
/// on 20°). With the rover commanded to stop, each wheel is braked (held at zero spin while the
/// torque to hold it is within DriveParams::brake_torque_nm), and a contact slower than
/// standstill_speed_mps holds as a bristle: the sliding displacement since it came to rest, d,
/// adds −μN·d/hold_deflection_m, limited to μN (past that it slides, Coulomb).
/// hold_deflection_m = 0 turns both off.
struct SoilParams {
  double friction_coefficient{0.6};     ///< μ; Mars regolith friction angle ~31° (tan 31° = 0.6)
  double slip_at_peak{0.15};            ///< slip ratio at which traction saturates
  double slip_angle_at_peak_rad{0.15};  ///< slip angle at which lateral force saturates
  double slip_reference_speed_mps{0.25};  ///< regularises slip near standstill (stability)
  double standstill_speed_mps{0.05};      ///< contact speed below which a stopped wheel holds, 0..1
  double hold_deflection_m{0.01};  ///< contact displacement that mobilises μN at rest, 0..0.5 m
  /// Rolling resistance coefficient by GroundClass (flat, rocky, challenging): packed soil 0.04,
  /// rocky 0.06, loose drift 0.12 (Wong, Theory of Ground Vehicles, planetary soils).
  std::array<double, 3> rolling_resistance{0.04, 0.06, 0.12};

  template <class A>
  void Serialize(A* a) {
    a->Visit("friction_coefficient", &friction_coefficient);
    a->Visit("slip_at_peak", &slip_at_peak);
    a->Visit("slip_angle_at_peak_rad", &slip_angle_at_peak_rad);
    a->Visit("slip_reference_speed_mps", &slip_reference_speed_mps);
    a->Visit("standstill_speed_mps", &standstill_speed_mps);
    a->Visit("hold_deflection_m", &hold_deflection_m);
    a->Visit("rolling_resistance", &rolling_resistance);
  }
  void Validate() const;
};

/// A sensor mount: position in R and orientation as yaw then pitch (pitch > 0 looks down,
/// the usual mast convention), in degrees.
struct MountParams {
  Eigen::Vector3d p_R_m{0.0, 0.0, 1.8};
  double yaw_deg{0.0};
  double pitch_down_deg{0.0};

  template <class A>
  void Serialize(A* a) {
    a->Visit("p_R_m", &p_R_m);
    a->Visit("yaw_deg", &yaw_deg);
    a->Visit("pitch_down_deg", &pitch_down_deg);
  }
  void Validate() const;
  /// X_RS: the sensor frame S (FLU, x along the boresight) in the rover frame R:
  /// translation p_R_m, then yaw about z, then pitch down about y.
  Eigen::Isometry3d Transform() const;
};

/// 3D lidar by ray casting. Beams are spread evenly over [min, max] elevation; azimuth samples
/// over 360°. Defaults after a 32-beam spinning lidar (Ouster OS1-32: 45° vertical FOV,
/// 1024 columns, ±1–3 cm) cropped to the ground-facing 40°.
struct LidarSpec {
  MountParams mount{{0.9, 0.0, 1.75}, 0.0, 0.0};
  int beams{32};                    ///< vertical channels, 1..256
  double min_elevation_deg{-30.0};  ///< lowest beam (negative looks down)
  double max_elevation_deg{10.0};   ///< highest beam
  int azimuth_samples{1024};        ///< columns per revolution, 1..8192
  double min_range_m{0.5};          ///< closer returns are dropped (flagged no-hit)
  double max_range_m{40.0};
  double range_noise_m{0.01};  ///< σ of the Gaussian range noise

  template <class A>
  void Serialize(A* a) {
    a->Visit("mount", &mount);
    a->Visit("beams", &beams);
    a->Visit("min_elevation_deg", &min_elevation_deg);
    a->Visit("max_elevation_deg", &max_elevation_deg);
    a->Visit("azimuth_samples", &azimuth_samples);
    a->Visit("min_range_m", &min_range_m);
    a->Visit("max_range_m", &max_range_m);
    a->Visit("range_noise_m", &range_noise_m);
  }
  void Validate() const;
  int num_rays() const { return beams * azimuth_samples; }
};

/// Depth camera by ray casting (pinhole). Defaults: 320 × 240 at 87° horizontal FOV (an Intel
/// RealSense D435's depth FOV at quarter resolution) on the mast, 25° down; noise σ = a + b·z²
/// (stereo depth error grows with the square of depth).
struct DepthCameraSpec {
  MountParams mount{{0.9, 0.0, 1.85}, 0.0, 25.0};
  int width_px{320};
  int height_px{240};
  double horizontal_fov_deg{87.0};
  double min_range_m{0.3};
  double max_range_m{20.0};
  double noise_const_m{0.002};     ///< a of σ = a + b·z²
  double noise_quad_per_m{0.001};  ///< b of σ = a + b·z²

  template <class A>
  void Serialize(A* a) {
    a->Visit("mount", &mount);
    a->Visit("width_px", &width_px);
    a->Visit("height_px", &height_px);
    a->Visit("horizontal_fov_deg", &horizontal_fov_deg);
    a->Visit("min_range_m", &min_range_m);
    a->Visit("max_range_m", &max_range_m);
    a->Visit("noise_const_m", &noise_const_m);
    a->Visit("noise_quad_per_m", &noise_quad_per_m);
  }
  void Validate() const;
  int num_rays() const { return width_px * height_px; }
};

/// The navigation camera's mount (rendered by sim/render; listed here so one file describes the
/// rover). Mast top at the paper's 1.85 m.
struct CameraMountParams {
  MountParams mount{{0.9, 0.0, 1.85}, 0.0, 20.0};
  double horizontal_fov_deg{70.0};  ///< between MSL Navcam (45°) and Hazcam (124°)

  template <class A>
  void Serialize(A* a) {
    a->Visit("mount", &mount);
    a->Visit("horizontal_fov_deg", &horizontal_fov_deg);
  }
  void Validate() const;
};

/// IMU noise: defaults of a navigation-grade unit (Northrop LN-200, the IMU of MER, MSL and
/// M2020): gyro bias 1°/h, angle random walk 0.07°/√h; accelerometer bias 300 µg, velocity
/// random walk 50 µg/√Hz.
struct ImuParams {
  double gyro_bias_degph{1.0};                 ///< σ of the constant gyro bias per axis
  double gyro_noise_degpsqrth{0.07};           ///< angle random walk
  double accel_bias_mps2{0.003};               ///< σ of the constant accelerometer bias per axis
  double accel_noise_mps2_per_sqrthz{0.0005};  ///< velocity random walk

  template <class A>
  void Serialize(A* a) {
    a->Visit("gyro_bias_degph", &gyro_bias_degph);
    a->Visit("gyro_noise_degpsqrth", &gyro_noise_degpsqrth);
    a->Visit("accel_bias_mps2", &accel_bias_mps2);
    a->Visit("accel_noise_mps2_per_sqrthz", &accel_noise_mps2_per_sqrthz);
  }
  void Validate() const;
};

/// Wheel odometry noise (encoders are exact; what errs is the wheel radius and the soil).
struct OdometryParams {
  double wheel_speed_noise_frac{0.01};  ///< σ of the per-sample relative wheel-speed error
  double radius_error_frac{0.005};      ///< σ of the fixed relative error of the assumed radius
  /// Complementary filter: weight of the measured vertical per update (100 Hz), [0, 1]; its time
  /// constant is the IMU period over it, 20 s. The gyro (bias 1°/h) drifts 0.006° in 20 s, while
  /// the accelerometer's vertical on a moving rover errs by degrees: Mars' gravity is small, so
  /// an acceleration or slip the odometry does not see (0.2 m/s² is 3.1°) and contact spikes tilt
  /// it. At 0.005 (2 s) the estimate followed them: roll and pitch erred 0.3-0.5° (σ, up to 2°)
  /// on mixed, 7-15 cm of height at the elevation map's 8-10 m, and the maps' seams grew phantom
  /// steps the conservative mode stopped and replanned at (navigation on the true pose took
  /// mixed multi seeds 1-10 from 727 s to 659 s). At 0.0005 the error is 0.1-0.2° (σ), and over
  /// seeds 1-20 mixed multi took 681 s (19/20) against 773 s (19/20), Gale multi 529 s (20/20)
  /// against 581 s on seeds 1-10, the conservative baselines 1100 s against 1136 s on mixed and
  /// 633 s against 681 s on Gale (39/40 against 40/40).
  double attitude_gain{0.0005};
  /// Slip prediction (sim/pose_estimator.h): the odometry takes off the slip its own wheel–soil
  /// model predicts for the load gravity and rolling resistance put on the wheels at the
  /// estimated attitude. The model's parameters are the estimator's beliefs, not the soil's
  /// (SoilParams): false = the wheels' spin as it is. Off by default: it takes dead reckoning's
  /// error on a 20° descent from 10.6 % to 0.2 % of the distance, and mixed multi seeds 1-10
  /// ended 1.46 m off the goal on average (max 2.56) against 1.89 (2.87), but the runs did not
  /// gain: multi-mode over seeds 1-20 arrived 37 of 40 times against 38, the conservative
  /// baselines of seeds 1-10 18 of 20 against 20, and the mixed time ratio went 0.64 → 0.66.
  /// What still ends runs is the map (no path, rock steps), not the estimate's drift.
  bool predict_slip{false};
  double believed_friction{0.6};        ///< μ believed, (0, 2]: Mars regolith, tan 31°
  double believed_slip_at_peak{0.15};   ///< slip ratio at full traction believed, (0, 1]
  double believed_slip_angle_rad{0.15}; ///< slip angle at full lateral force believed, (0, 1]
  /// Rolling resistance believed to load the contact, per μN of traction, [0, 1]. 0: in this
  /// soil model the resistance is a torque at the axle (SoilParams::rolling_resistance), paid in
  /// motor torque and energy but needing no traction from the ground, so it adds no slip (with
  /// 0.06, mixed multi's efficient stretches were estimated 1.5 % short, 7 of 10 runs ending
  /// 3.4-5 m off the goal). A soil whose resistance loads the contact would set it.
  double believed_rolling_resistance{0.0};
  double believed_reference_speed_mps{0.25};  ///< slip regularisation believed, (0, 10]

  template <class A>
  void Serialize(A* a) {
    a->Visit("wheel_speed_noise_frac", &wheel_speed_noise_frac);
    a->Visit("radius_error_frac", &radius_error_frac);
    a->Visit("attitude_gain", &attitude_gain);
    a->Visit("predict_slip", &predict_slip);
    a->Visit("believed_friction", &believed_friction);
    a->Visit("believed_slip_at_peak", &believed_slip_at_peak);
    a->Visit("believed_slip_angle_rad", &believed_slip_angle_rad);
    a->Visit("believed_rolling_resistance", &believed_rolling_resistance);
    a->Visit("believed_reference_speed_mps", &believed_reference_speed_mps);
  }
  void Validate() const;
};

/// Extra electrical load while a mode is active (the caller names the mode; sim knows no enum).
struct ModeLoad {
  std::string label;
  double sensing_w{0.0};  ///< lidar / depth camera / cameras
  double compute_w{0.0};  ///< perception and planning compute

  template <class A>
  void Serialize(A* a) {
    a->Visit("label", &label);
    a->Visit("sensing_w", &sensing_w);
    a->Visit("compute_w", &compute_w);
  }
  void Validate() const;
};

/// Power budget. Curiosity's MMRTG delivers ~110 W; its RAD750 computer draws ~5 W; MER needed
/// ~100 W to drive.
struct PowerParams {
  double avionics_base_w{40.0};  ///< computer, radios, heaters' baseline, always on
  std::vector<ModeLoad> mode_loads{
      {"efficient", 5.0, 5.0},      // hazcams only, shortest-path following
      {"safe", 20.0, 15.0},         // lidar + obstacle map
      {"conservative", 25.0, 30.0}  // lidar + depth + 2.5D elevation map and cost planning
  };

  template <class A>
  void Serialize(A* a) {
    a->Visit("avionics_base_w", &avionics_base_w);
    a->Visit("mode_loads", &mode_loads);
  }
  void Validate() const;
  /// The load of `label`; nullptr when no mode has that label.
  const ModeLoad* Find(const std::string& label) const;
};

/// What the safety monitor calls a hazard.
struct SafetyParams {
  double max_roll_deg{30.0};  ///< MSL's drive limit (rated 45° static)
  double max_pitch_deg{30.0};
  double rock_strike_impulse_ns{150.0};  ///< contact impulse in one step that counts as a strike
  double stuck_time_s{8.0};              ///< no progress for this long under a non-zero command
  double stuck_distance_m{0.10};         ///< "progress" = moved farther than this
  double rearm_s{2.0};                   ///< an ongoing condition is reported again after this gap

  template <class A>
  void Serialize(A* a) {
    a->Visit("max_roll_deg", &max_roll_deg);
    a->Visit("max_pitch_deg", &max_pitch_deg);
    a->Visit("rock_strike_impulse_ns", &rock_strike_impulse_ns);
    a->Visit("stuck_time_s", &stuck_time_s);
    a->Visit("stuck_distance_m", &stuck_distance_m);
    a->Visit("rearm_s", &rearm_s);
  }
  void Validate() const;
};

struct RoverModel {
  std::string name{"default"};
  ChassisParams chassis;
  WheelParams wheels;
  SuspensionParams suspension;
  DriveParams drive;
  SoilParams soil;
  LidarSpec lidar;
  DepthCameraSpec depth_camera;
  CameraMountParams camera;
  ImuParams imu;
  OdometryParams odometry;
  PowerParams power;
  SafetyParams safety;

  template <class A>
  void Serialize(A* a) {
    a->Visit("name", &name);
    a->Visit("chassis", &chassis);
    a->Visit("wheels", &wheels);
    a->Visit("suspension", &suspension);
    a->Visit("drive", &drive);
    a->Visit("soil", &soil);
    a->Visit("lidar", &lidar);
    a->Visit("depth_camera", &depth_camera);
    a->Visit("camera", &camera);
    a->Visit("imu", &imu);
    a->Visit("odometry", &odometry);
    a->Visit("power", &power);
    a->Visit("safety", &safety);
  }
  /// Checks each struct and the cross-field rules (body fits between the wheels, belly above the
  /// wheel tops' travel, centre of mass inside the body box).
  void Validate() const;

  static constexpr int kNumWheels = 6;
  /// Wheel hub position in R at rest (z = radius).
  Eigen::Vector3d WheelHub_R(int i) const;
};

}  // namespace rover::sim
