// `rover drive SCENE --cmd V,W[@T;V,W@T...] --duration S --out DIR`: an open-loop drive of the
// simulated rover. Writes trajectory.csv (one row per control tick), events.jsonl (hazards),
// drive.json (summary) and rover.resolved.json + sim.resolved.json (the full configuration).
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "sim/rover_sim.h"
#include "tools/atomic_file.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/rover_model_io.h"
#include "tools/scene_loader.h"

namespace rover::tools {
namespace {

constexpr const char* kUsage =
    "usage: rover drive SCENE --cmd V,W[@T;V,W@T...] --duration S --out DIR\n"
    "                   [--rover NAME|FILE] [--start X,Y,YAW] [--seed N] [--rate-hz HZ]\n"
    "                   [--physics-hz HZ] [--mode LABEL]\n\n"
    "Drives the simulated rover open loop: each V,W@T sets the forward speed V (m/s) and yaw\n"
    "rate W (rad/s) from time T (s; the first segment starts at 0 when @T is left out).\n"
    "SCENE is a preset name, a scene JSON or a `rover terrain build` directory. The rover starts\n"
    "at the scene's start pose unless --start is given.\n\n"
    "  --rover      rover model (default: assets/rovers/default.json)\n"
    "  --seed       IMU and odometry noise seed (default 1)\n"
    "  --rate-hz    trajectory rows per second (default 10)\n"
    "  --physics-hz fixed physics step rate (default 240)\n"
    "  --mode       energy-meter mode label (default efficient)\n\n"
    "Writes DIR/trajectory.csv (t, true and estimated pose, speeds, per-wheel slip, power,\n"
    "energy), DIR/events.jsonl (hazards: time, position, kind, object, magnitude), DIR/drive.json\n"
    "and the resolved configuration. A physics blow-up ends the run with an error (exit 1) and\n"
    "keeps the data written so far.\n\n"
    "example:\n"
    "  rover drive flat --cmd '0.5,0;0.5,0.1@10;0,0@20' --duration 25 --out /tmp/drive\n";

struct Segment {
  double t_s;
  sim::DriveCommand command;
};

std::vector<Segment> ParseSchedule(const std::string& text) {
  std::vector<Segment> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ';')) {
    if (item.empty()) continue;
    double t = 0.0;
    std::string vw = item;
    const auto at = item.find('@');
    if (at != std::string::npos) {
      vw = item.substr(0, at);
      t = ParseNumbers(item.substr(at + 1), 1, "--cmd (time after @)")[0];
    } else if (!out.empty()) {
      throw UsageError("--cmd: segment '" + item + "' needs a start time (V,W@T)");
    }
    const std::vector<double> v = ParseNumbers(vw, 2, "--cmd");
    if (!out.empty() && t <= out.back().t_s)
      throw UsageError("--cmd: start times must increase, got " + std::to_string(t) + " after " +
                       std::to_string(out.back().t_s));
    if (t < 0) throw UsageError("--cmd: start times must be >= 0, got " + std::to_string(t));
    out.push_back({t, {v[0], v[1]}});
  }
  if (out.empty()) throw UsageError("--cmd: expected V,W[@T;V,W@T...], got '" + text + "'");
  return out;
}

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

nlohmann::json EventJson(const sim::HazardEvent& e) {
  return {{"t_s", e.t_s},
          {"type", "hazard"},
          {"kind", sim::ToString(e.kind)},
          {"object", e.object},
          {"part", e.part},
          {"p_W", {e.p_W.x(), e.p_W.y(), e.p_W.z()}},
          {"magnitude", e.magnitude}};
}

}  // namespace

int RunDrive(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--cmd"},
                                        {"--duration"},
                                        {"--out"},
                                        {"--rover"},
                                        {"--start"},
                                        {"--seed"},
                                        {"--rate-hz"},
                                        {"--physics-hz"},
                                        {"--mode"}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (a.positional().size() != 1) throw UsageError("expected one SCENE argument");
  const std::vector<Segment> schedule = ParseSchedule(a.Require("--cmd"));
  const double duration = a.GetDouble("--duration", -1.0);
  if (!(duration > 0.0 && duration <= 1e6))
    throw UsageError("--duration: must be in (0, 1e6] s, got " + a.GetOr("--duration", "none"));
  const std::string out = a.Require("--out");
  const double rate_hz = a.GetDouble("--rate-hz", 10.0);
  if (!(rate_hz >= 0.1 && rate_hz <= 1000)) throw UsageError("--rate-hz: must be in [0.1, 1000]");
  const int seed = a.GetInt("--seed", 1);
  if (seed < 0) throw UsageError("--seed: must be >= 0");

  const sim::RoverModel model = LoadRoverModel(a.GetOr("--rover", "default"));
  const sim::TerrainModel terrain = LoadTerrain(a.positional()[0]);
  sim::RoverSimParams params;
  params.seed = static_cast<std::uint64_t>(seed);
  params.world.physics_rate_hz = a.GetDouble("--physics-hz", params.world.physics_rate_hz);
  params.initial_mode = a.GetOr("--mode", params.initial_mode);
  try {
    params.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  sim::Pose2Spec start = terrain.spec.start;
  if (const auto s = a.GetNumbers("--start", 3)) start = {(*s)[0], (*s)[1], (*s)[2]};

  sim::RoverSim sim(terrain, model, params, start);
  StagedDirectory dir(out);
  WriteFileAtomic((dir.path() / "rover.resolved.json").string(),
                  RoverModelToJson(model).dump(2) + "\n");
  WriteFileAtomic((dir.path() / "sim.resolved.json").string(),
                  nav::io::ToJson(params).dump(2) + "\n");

  // header, then one row per control tick
  std::string csv =
      "t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,est_x_m,est_y_m,est_z_m,est_yaw_rad,"
      "v_mps,yaw_rate_radps,cmd_v_mps,cmd_yaw_rate_radps";
  for (int i = 0; i < sim::RoverModel::kNumWheels; ++i) csv += ",slip_" + std::to_string(i);
  csv += ",power_w,energy_wh\n";
  std::string events;
  auto row = [&] {
    const sim::RoverState& s = sim.truth();
    const sim::PoseEstimate& e = sim.estimate();
    const Eigen::Vector3d p = s.X_WR.translation(), q = e.X_WR.translation();
    std::string r = Fmt(s.t_s);
    for (double v : {p.x(), p.y(), p.z(), s.roll_rad(), s.pitch_rad(), s.yaw_rad(), q.x(), q.y(),
                     q.z(), e.yaw_rad(), s.forward_speed_mps(), s.w_W.z(), s.command.v_mps,
                     s.command.yaw_rate_radps}) {
      r += ',';
      r += Fmt(v);
    }
    for (const auto& w : s.wheels) {
      r += ',';
      r += Fmt(w.slip);
    }
    // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "," + std::string temporaries
    r += ',';
    r += Fmt(sim.power().total_w());
    r += ',';
    r += Fmt(sim.energy().total_wh());
    r += '\n';
    csv += r;
  };

  // commands take effect at the physics step that reaches their start time
  std::size_t next_segment = 0;
  const double dt_row = 1.0 / rate_hz;
  double next_row = dt_row;
  row();
  sim::StepStatus status = sim::StepStatus::kOk;
  double distance = 0.0;
  Eigen::Vector3d last_p = sim.truth().X_WR.translation();
  while (sim.time_s() < duration - 1e-9) {
    while (next_segment < schedule.size() && schedule[next_segment].t_s <= sim.time_s() + 1e-9)
      sim.SetCommand(schedule[next_segment++].command);
    status = sim.Step();
    for (const auto& e : sim.TakeNewEvents()) events += EventJson(e).dump() + "\n";
    if (status == sim::StepStatus::kBlowUp) break;
    distance += (sim.truth().X_WR.translation() - last_p).head<2>().norm();
    last_p = sim.truth().X_WR.translation();
    if (sim.time_s() >= next_row - 1e-9) {
      row();
      next_row += dt_row;
    }
  }

  // summary
  const sim::RoverState& s = sim.truth();
  const double drift = (sim.estimate().X_WR.translation() - s.X_WR.translation()).head<2>().norm();
  nlohmann::json summary = {
      {"scene", terrain.spec.name},
      {"status", status == sim::StepStatus::kOk ? "ok" : "physics_blowup"},
      {"error", sim.world().blowup_reason()},
      {"t_s", sim.time_s()},
      {"distance_m", distance},
      {"final_pose", {s.X_WR.translation().x(), s.X_WR.translation().y(), s.yaw_rad()}},
      {"estimate_error_m", drift},
      {"estimate_drift_per_100m_m", distance > 1.0 ? drift / distance * 100.0 : 0.0},
      {"energy_wh", sim.energy().total_wh()},
      {"wheels_wh", sim.energy().wheels_wh()},
      {"energy_by_mode_wh", sim.energy().by_mode_wh()},
      {"hazards", sim.safety().events().size()},
      {"physics_steps", sim.world().step_count()}};
  WriteFileAtomic((dir.path() / "trajectory.csv").string(), csv);
  WriteFileAtomic((dir.path() / "events.jsonl").string(), events);
  WriteFileAtomic((dir.path() / "drive.json").string(), summary.dump(2) + "\n");
  dir.Commit();
  if (status == sim::StepStatus::kBlowUp) {
    std::fprintf(stderr, "rover drive: physics blew up: %s; the data so far is in %s\n",
                 sim.world().blowup_reason().c_str(), out.c_str());
    return kExitFailed;
  }
  std::printf("drove %.2f m in %.2f s: %zu hazard(s), %.3f Wh, estimate off by %.3f m -> %s\n",
              distance, sim.time_s(), sim.safety().events().size(), sim.energy().total_wh(), drift,
              out.c_str());
  return kExitOk;
}

}  // namespace rover::tools
