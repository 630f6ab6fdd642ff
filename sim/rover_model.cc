#include "sim/rover_model.h"

#include <cmath>
#include <set>
#include <string>

#include "sim/validate.h"

namespace rover::sim {

void ChassisParams::Validate() const {
  CheckRange("mass_kg", mass_kg, 1.0, 100000.0);
  CheckRange("overall_length_m", overall_length_m, 0.1, 20.0);
  CheckRange("overall_width_m", overall_width_m, 0.1, 20.0);
  CheckRange("overall_height_m", overall_height_m, 0.1, 20.0);
  CheckRange("body_length_m", body_length_m, 0.05, overall_length_m);
  CheckRange("body_width_m", body_width_m, 0.05, overall_width_m);
  CheckRange("body_height_m", body_height_m, 0.05, overall_height_m);
  CheckRange("ground_clearance_m", ground_clearance_m, 0.01, overall_height_m);
  CheckRange("com_height_m", com_height_m, ground_clearance_m, ground_clearance_m + body_height_m);
}

void WheelParams::Validate() const {
  CheckRange("radius_m", radius_m, 0.02, 3.0);
  CheckRange("width_m", width_m, 0.01, 3.0);
  CheckRange("track_m", track_m, width_m, 20.0);
  CheckRange("wheelbase_m", wheelbase_m, 2.0 * radius_m, 20.0);
  CheckRange("middle_x_m", middle_x_m, -wheelbase_m / 2 + 2 * radius_m,
             wheelbase_m / 2 - 2 * radius_m);
  CheckRange("inertia_kgm2", inertia_kgm2, 0.01, 1000.0);
  CheckRange("max_steer_deg", max_steer_deg, 0.0, 90.0);
  CheckRange("steer_rate_degps", steer_rate_degps, 1.0, 3600.0);
}

void SuspensionParams::Validate() const {
  CheckRange("max_step_m", max_step_m, 0.0, 5.0);
  CheckRange("droop_m", droop_m, 0.01, 5.0);
  CheckRange("stiffness_npm", stiffness_npm, 10.0, 1e6);
  CheckRange("damping_nspm", damping_nspm, 0.0, 1e6);
  CheckRange("max_force_n", max_force_n, 1.0, 1e7);
}

void DriveParams::Validate() const {
  CheckRange("max_torque_nm", max_torque_nm, 0.1, 1e5);
  CheckRange("brake_torque_nm", brake_torque_nm, 0.1, 1e5);
  CheckRange("max_wheel_speed_radps", max_wheel_speed_radps, 0.01, 1000.0);
  CheckRange("speed_gain_nm_per_radps", speed_gain_nm_per_radps, 0.1, 1e6);
  CheckRange("speed_integral_time_s", speed_integral_time_s, 0.0, 100.0);
  CheckRange("motor_efficiency", motor_efficiency, 0.05, 1.0);
  CheckRange("copper_loss_w_per_nm2", copper_loss_w_per_nm2, 0.0, 10.0);
  CheckRange("max_speed_mps", max_speed_mps, 0.01, 50.0);
  CheckRange("max_accel_mps2", max_accel_mps2, 0.01, 50.0);
  CheckRange("max_yaw_rate_radps", max_yaw_rate_radps, 0.01, 10.0);
  CheckRange("max_yaw_accel_radps2", max_yaw_accel_radps2, 0.01, 100.0);
}

void SoilParams::Validate() const {
  CheckRange("friction_coefficient", friction_coefficient, 0.01, 3.0);
  CheckRange("slip_at_peak", slip_at_peak, 0.005, 1.0);
  CheckRange("slip_angle_at_peak_rad", slip_angle_at_peak_rad, 0.005, 1.0);
  CheckRange("slip_reference_speed_mps", slip_reference_speed_mps, 0.01, 5.0);
  CheckRange("standstill_speed_mps", standstill_speed_mps, 0.0, 1.0);
  CheckRange("hold_deflection_m", hold_deflection_m, 0.0, 0.5);
  for (int i = 0; i < 3; ++i)
    CheckRange("rolling_resistance[" + std::to_string(i) + "]", rolling_resistance[i], 0.0, 1.0);
}

void MountParams::Validate() const {
  CheckThat(p_R_m.allFinite(), "p_R_m", "must be finite");
  CheckRange("p_R_m[2]", p_R_m.z(), 0.0, 20.0);
  CheckRange("yaw_deg", yaw_deg, -180.0, 180.0);
  CheckRange("pitch_down_deg", pitch_down_deg, -90.0, 90.0);
}

Eigen::Isometry3d MountParams::Transform() const {
  return Eigen::Translation3d(p_R_m) *
         Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(pitch_down_deg * M_PI / 180.0, Eigen::Vector3d::UnitY());
}

void LidarSpec::Validate() const {
  ValidateNested("mount", mount);
  CheckRange("beams", beams, 1, 256);
  CheckRange("min_elevation_deg", min_elevation_deg, -90.0, 90.0);
  CheckRange("max_elevation_deg", max_elevation_deg, min_elevation_deg, 90.0);
  CheckRange("azimuth_samples", azimuth_samples, 1, 8192);
  CheckRange("min_range_m", min_range_m, 0.0, 100.0);
  CheckRange("max_range_m", max_range_m, min_range_m + 0.01, 1000.0);
  CheckRange("range_noise_m", range_noise_m, 0.0, 1.0);
}

void DepthCameraSpec::Validate() const {
  ValidateNested("mount", mount);
  CheckRange("width_px", width_px, 1, 4096);
  CheckRange("height_px", height_px, 1, 4096);
  CheckRange("horizontal_fov_deg", horizontal_fov_deg, 1.0, 170.0);
  CheckRange("min_range_m", min_range_m, 0.0, 100.0);
  CheckRange("max_range_m", max_range_m, min_range_m + 0.01, 1000.0);
  CheckRange("noise_const_m", noise_const_m, 0.0, 1.0);
  CheckRange("noise_quad_per_m", noise_quad_per_m, 0.0, 1.0);
}

void CameraMountParams::Validate() const {
  ValidateNested("mount", mount);
  CheckRange("horizontal_fov_deg", horizontal_fov_deg, 1.0, 170.0);
}

void ImuParams::Validate() const {
  CheckRange("gyro_bias_degph", gyro_bias_degph, 0.0, 36000.0);
  CheckRange("gyro_noise_degpsqrth", gyro_noise_degpsqrth, 0.0, 100.0);
  CheckRange("accel_bias_mps2", accel_bias_mps2, 0.0, 10.0);
  CheckRange("accel_noise_mps2_per_sqrthz", accel_noise_mps2_per_sqrthz, 0.0, 10.0);
}

void OdometryParams::Validate() const {
  CheckRange("wheel_speed_noise_frac", wheel_speed_noise_frac, 0.0, 1.0);
  CheckRange("radius_error_frac", radius_error_frac, 0.0, 0.5);
  CheckRange("attitude_gain", attitude_gain, 0.0, 1.0);
  CheckRange("believed_friction", believed_friction, 1e-3, 2.0);
  CheckRange("believed_slip_at_peak", believed_slip_at_peak, 1e-3, 1.0);
  CheckRange("believed_slip_angle_rad", believed_slip_angle_rad, 1e-3, 1.0);
  CheckRange("believed_rolling_resistance", believed_rolling_resistance, 0.0, 1.0);
  CheckRange("believed_reference_speed_mps", believed_reference_speed_mps, 1e-3, 10.0);
}

void ModeLoad::Validate() const {
  CheckThat(!label.empty(), "label", "must not be empty");
  CheckRange("sensing_w", sensing_w, 0.0, 1e5);
  CheckRange("compute_w", compute_w, 0.0, 1e5);
}

void PowerParams::Validate() const {
  CheckRange("avionics_base_w", avionics_base_w, 0.0, 1e5);
  std::set<std::string> seen;
  for (std::size_t i = 0; i < mode_loads.size(); ++i) {
    const std::string field = "mode_loads[" + std::to_string(i) + "]";
    ValidateNested(field, mode_loads[i]);
    CheckThat(seen.insert(mode_loads[i].label).second, field + ".label",
              "duplicate label \"" + mode_loads[i].label + "\"");
  }
}

const ModeLoad* PowerParams::Find(const std::string& label) const {
  for (const auto& m : mode_loads)
    if (m.label == label) return &m;
  return nullptr;
}

void SafetyParams::Validate() const {
  CheckRange("max_roll_deg", max_roll_deg, 1.0, 90.0);
  CheckRange("max_pitch_deg", max_pitch_deg, 1.0, 90.0);
  CheckRange("rock_strike_impulse_ns", rock_strike_impulse_ns, 0.0, 1e6);
  CheckRange("stuck_time_s", stuck_time_s, 0.1, 3600.0);
  CheckRange("stuck_distance_m", stuck_distance_m, 0.0, 100.0);
  CheckRange("rearm_s", rearm_s, 0.0, 3600.0);
}

void RoverModel::Validate() const {
  CheckThat(!name.empty(), "name", "must not be empty");
  ValidateNested("chassis", chassis);
  ValidateNested("wheels", wheels);
  ValidateNested("suspension", suspension);
  ValidateNested("drive", drive);
  ValidateNested("soil", soil);
  ValidateNested("lidar", lidar);
  ValidateNested("depth_camera", depth_camera);
  ValidateNested("camera", camera);
  ValidateNested("imu", imu);
  ValidateNested("odometry", odometry);
  ValidateNested("power", power);
  ValidateNested("safety", safety);
  // the body box sits between the wheel rows and ahead of nothing
  CheckRange("chassis.body_width_m", chassis.body_width_m, 0.05, wheels.track_m - wheels.width_m);
  CheckRange("chassis.body_length_m", chassis.body_length_m, 0.05,
             wheels.wheelbase_m + 2.0 * wheels.radius_m);
  CheckRange("wheels.track_m", wheels.track_m, wheels.width_m, chassis.overall_width_m);
  CheckRange("wheels.wheelbase_m", wheels.wheelbase_m, 2.0 * wheels.radius_m,
             chassis.overall_length_m);
  // the belly must clear the wheel hubs at rest, or the rover rests on its belly
  CheckRange("suspension.max_step_m", suspension.max_step_m, 0.0, 0.95 * wheels.radius_m);
  CheckRange("chassis.ground_clearance_m", chassis.ground_clearance_m, wheels.radius_m,
             chassis.overall_height_m);
}

Eigen::Vector3d RoverModel::WheelHub_R(int i) const {
  const double x[3] = {wheels.wheelbase_m / 2, wheels.middle_x_m, -wheels.wheelbase_m / 2};
  const double y = (i % 2 == 0) ? wheels.track_m / 2 : -wheels.track_m / 2;
  return {x[i / 2], y, wheels.radius_m};
}

}  // namespace rover::sim
