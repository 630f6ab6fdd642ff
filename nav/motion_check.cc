#include "nav/motion_check.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>
#include <optional>

#include "nav/path.h"
#include "nav/pose2.h"
#include "nav/straddle.h"
#include "nav/validate.h"

namespace rover::nav {

void MotionCheckParams::Validate() const {
  CheckRange("horizon_s", horizon_s, 1e-3, 30.0);
  CheckRange("dt_s", dt_s, 1e-3, 1.0);
  CheckRange("max_yaw_step_rad", max_yaw_step_rad, 1e-3, 1.0);
  CheckRange("max_turn_start_speed_mps", max_turn_start_speed_mps, 0.0, 5.0);
  CheckRange("turn_margin_m", turn_margin_m, 0.0, 2.0);
  CheckRange("track_margin_m", track_margin_m, 0.0, 2.0);
}

std::vector<Eigen::Isometry2d> ProjectCommand(const Eigen::Isometry2d& X_WR,
                                              const DriveCommand& cmd, double duration_s,
                                              const MotionCheckParams& params) {
  std::vector<Eigen::Isometry2d> poses;
  if (!(duration_s > 0.0)) return poses;
  const double yaw_span = std::abs(cmd.omega_radps) * duration_s;
  const int n = std::max({1, static_cast<int>(std::ceil(duration_s / params.dt_s - 1e-9)),
                          static_cast<int>(std::ceil(yaw_span / params.max_yaw_step_rad - 1e-9))});
  const double yaw0 = Yaw(X_WR);
  const Eigen::Vector2d p0 = X_WR.translation();
  poses.reserve(n);
  for (int i = 1; i <= n; ++i) {
    const double t = duration_s * i / n;
    const double yaw = yaw0 + cmd.omega_radps * t;
    Eigen::Vector2d p = p0;
    if (std::abs(cmd.omega_radps) < 1e-9) {
      p += cmd.v_mps * t * Eigen::Vector2d(std::cos(yaw0), std::sin(yaw0));
    } else {
      const double r = cmd.v_mps / cmd.omega_radps;
      p += r * Eigen::Vector2d(std::sin(yaw) - std::sin(yaw0), std::cos(yaw0) - std::cos(yaw));
    }
    poses.push_back(MakePose2(p.x(), p.y(), yaw));
  }
  return poses;
}

StartJudgement JudgeStart(const GridMap& map, const std::string& layer,
                          const StraddleParams& tracks, const StraddleParams& start_tracks,
                          const Eigen::Isometry2d& X_WR) {
  if (TracksClearAt(map, layer, start_tracks, X_WR)) return {tracks, {}};
  StraddleParams bare = tracks;
  bare.margin_m = 0.0;
  return {bare, TrackObstacleCells(map, layer, bare, X_WR)};
}

namespace {

// CommandClear and PosesClear: the poses after X_WR tested with the judged tracks
bool PosesClearFrom(const GridMap& map, const std::string& layer, const StraddleParams& tracks,
                    const Eigen::Isometry2d& X_WR, const std::vector<Eigen::Isometry2d>& poses,
                    Eigen::Vector2d* blocking_W, bool unknown_blocks,
                    const StraddleParams& start_tracks,
                    const std::vector<int>* more_exempt = nullptr) {
  if (!tracks.enabled()) return true;
  StartJudgement judged = JudgeStart(map, layer, tracks, start_tracks, X_WR);
  if (more_exempt && !more_exempt->empty()) {
    std::vector<int> both;
    std::set_union(judged.exempt.begin(), judged.exempt.end(), more_exempt->begin(),
                   more_exempt->end(), std::back_inserter(both));
    judged.exempt = std::move(both);
  }
  const std::vector<int>* exempt = judged.exempt.empty() ? nullptr : &judged.exempt;
  for (const auto& X : poses)
    if (!TracksClearAt(map, layer, judged.tracks, X, blocking_W,
                       unknown_blocks ? &X_WR : nullptr, exempt))
      return false;
  return true;
}

}  // namespace

bool CommandClear(const GridMap& map, const std::string& layer, const StraddleParams& tracks,
                  const Eigen::Isometry2d& X_WR, const DriveCommand& cmd, double duration_s,
                  const MotionCheckParams& params, Eigen::Vector2d* blocking_W, bool unknown_blocks,
                  const StraddleParams* start_tracks) {
  return PosesClearFrom(map, layer, tracks, X_WR, ProjectCommand(X_WR, cmd, duration_s, params),
                        blocking_W, unknown_blocks, start_tracks ? *start_tracks : tracks);
}

std::vector<Eigen::Isometry2d> RolloutPursuit(const Eigen::Isometry2d& X_WR, const Path2& path_W,
                                              double target_speed_mps, double measured_speed_mps,
                                              const PurePursuitParams& pursuit,
                                              const PurePursuitState& state, double duration_s,
                                              const MotionCheckParams& params) {
  std::vector<Eigen::Isometry2d> poses;
  if (path_W.empty() || !(duration_s > 0.0)) return poses;
  PurePursuitState s = state;
  Eigen::Isometry2d X = X_WR;
  double speed = measured_speed_mps;
  const int steps = std::max(1, static_cast<int>(std::ceil(duration_s / params.dt_s - 1e-9)));
  const double dt = duration_s / steps;
  for (int i = 0; i < steps; ++i) {
    const PurePursuitOutput out = PurePursuitStep(X, path_W, target_speed_mps, speed, pursuit, &s);
    if (out.goal_reached) break;
    const auto arc = ProjectCommand(X, out.cmd, dt, params);
    poses.insert(poses.end(), arc.begin(), arc.end());
    if (!arc.empty()) X = arc.back();
    speed = out.cmd.v_mps;
  }
  return poses;
}

bool PosesClear(const GridMap& map, const std::string& layer, const StraddleParams& tracks,
                const Eigen::Isometry2d& X_WR, const std::vector<Eigen::Isometry2d>& poses,
                Eigen::Vector2d* blocking_W, const std::vector<int>* exempt_cells) {
  return PosesClearFrom(map, layer, tracks, X_WR, poses, blocking_W, false, tracks, exempt_cells);
}

std::vector<int> PathTrackCells(const GridMap& map, const std::string& layer,
                                const StraddleParams& tracks, const Path2& path_W,
                                double spacing_m) {
  std::vector<int> cells;
  if (!tracks.enabled() || path_W.size() < 2) return cells;
  StraddleParams bare = tracks;
  bare.margin_m = 0.0;
  const double length = PathLength(path_W);
  const double step = std::max(0.01, spacing_m);
  for (double s = 0.0;; s += step) {
    const double at = std::min(s, length);
    const Eigen::Vector2d p = PointAtArcLength(path_W, at);
    const Eigen::Vector2d d =
        PointAtArcLength(path_W, std::min(length, at + 0.05)) -
        PointAtArcLength(path_W, std::max(0.0, at - 0.05));
    if (d.norm() > 1e-9) {
      const std::vector<int> here =
          TrackObstacleCells(map, layer, bare, MakePose2(p.x(), p.y(), std::atan2(d.y(), d.x())));
      cells.insert(cells.end(), here.begin(), here.end());
    }
    if (at >= length) break;
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return cells;
}

std::uint8_t BlockedTurnDirections(const GridMap& map, const std::string& layer,
                                   const StraddleParams& tracks, const Eigen::Isometry2d& X_WR,
                                   const MotionCheckParams& params,
                                   const StraddleParams* start_tracks) {
  if (!tracks.enabled() || !TracksClearAt(map, layer, start_tracks ? *start_tracks : tracks, X_WR))
    return 0;
  const double yaw0 = Yaw(X_WR);
  const Eigen::Vector2d p = X_WR.translation();
  const double step = 0.5 * params.max_yaw_step_rad;
  const int n = static_cast<int>(std::ceil(std::numbers::pi / step));
  // one sweep each way from the heading, to the first blocked heading (π if none): a direction
  // is blocked when the shorter turn to it reaches that far
  double reach[2];  // [0]: counter-clockwise, [1]: clockwise
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    reach[side] = std::numbers::pi + 1.0;
    for (int i = 1; i <= n; ++i) {
      const double delta = std::numbers::pi * i / n;
      if (!TracksClearAt(map, layer, tracks, MakePose2(p.x(), p.y(), yaw0 + sign * delta))) {
        reach[side] = delta;
        break;
      }
    }
  }
  std::uint8_t blocked = 0;
  for (int k = 0; k < 8; ++k) {
    const double delta = std::remainder(k * std::numbers::pi / 4.0 - yaw0, 2.0 * std::numbers::pi);
    // blocked when the sweep's first blocked heading (sampled every π/n) lies within the turn
    if (std::abs(delta) >= reach[delta >= 0.0 ? 0 : 1] - 1e-9)
      blocked = static_cast<std::uint8_t>(blocked | (1u << k));
  }
  return blocked == 0xff ? 0 : blocked;
}

}  // namespace rover::nav
