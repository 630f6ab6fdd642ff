#include "tools/training_scenes.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include "nav/validate.h"

namespace rover::tools {

namespace {

double Draw(const Range& r, std::mt19937_64& rng) {
  return r[0] == r[1] ? r[0] : std::uniform_real_distribution<double>(r[0], r[1])(rng);
}

// the entry that slot k falls to when entries take turns in proportion to their weights (the
// golden-ratio sequence spreads every group over the whole index range)
template <class T>
const T& TakeTurn(const std::vector<T>& entries, int k) {
  double total = 0;
  for (const auto& e : entries) total += e.weight;
  const double slot = std::fmod((k + 0.5) * 0.6180339887498949, 1.0) * total;
  double acc = 0;
  for (const auto& e : entries) {
    acc += e.weight;
    if (slot < acc) return e;
  }
  return entries.back();
}

const GroupSpec* FindGroup(const TrainingSpec& spec, const std::string& name) {
  for (const auto& g : spec.groups)
    if (g.name == name) return &g;
  return nullptr;
}

const GroupSpec& GroupNamed(const TrainingSpec& spec, const std::string& name) {
  if (const GroupSpec* g = FindGroup(spec, name)) return *g;
  throw std::invalid_argument("no group named '" + name + "'");  // Validate() rules this out
}

// the scene of group `g` with seed `seed`: one class everywhere, parameters drawn from the ranges
sim::SceneSpec GroupScene(const TrainingSpec& spec, const GroupSpec& g, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 7919 + 17);
  sim::SceneSpec s;
  s.name = g.name + "-" + std::to_string(seed);
  s.size_x_m = s.size_y_m = spec.scene_size_m;
  s.resolution_m = spec.resolution_m;
  s.seed = seed;
  s.ground_class = g.ground_class;
  s.terrain.octaves = static_cast<int>(std::lround(Draw(g.octaves, rng)));
  s.terrain.lacunarity = Draw(g.lacunarity, rng);
  s.terrain.persistence = Draw(g.persistence, rng);
  s.terrain.base_frequency_per_m = Draw(g.base_frequency_per_m, rng);
  s.terrain.height_variation_m = Draw(g.height_variation_m, rng);
  s.rocks.coverage = Draw(g.rock_coverage, rng);
  s.rocks.max_diameter_m = Draw(g.rock_max_diameter_m, rng);
  s.craters.count = static_cast<int>(std::lround(Draw(g.crater_count, rng)));
  s.hazards.pit_count = static_cast<int>(std::lround(Draw(g.pit_count, rng)));
  s.hazards.crack_count = static_cast<int>(std::lround(Draw(g.crack_count, rng)));
  s.start = {spec.scene_size_m * 0.1, spec.scene_size_m * 0.5, 0.0};
  s.goal_m = {spec.scene_size_m * 0.9, spec.scene_size_m * 0.5};
  s.clear_radius_m = 1.0;
  return s;
}

// the camera's deviation from its mount, drawn after the pose, so that a spec without jitter
// keeps the poses of one with it
void Jitter(const TrainingSpec& spec, std::mt19937_64& rng, ViewPose* v) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double jp = u(rng), jh = u(rng);
  v->pitch_offset_deg = spec.pitch_jitter_deg * jp;
  v->height_offset_m = spec.height_jitter_m * jh;
}

// random poses of a group scene, looking roughly toward the scene centre so that the view stays
// on generated ground
std::vector<ViewPose> GroupPoses(const TrainingSpec& spec, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 104729 + 3);
  std::uniform_real_distribution<double> u(spec.pose_margin_m,
                                           spec.scene_size_m - spec.pose_margin_m);
  std::uniform_real_distribution<double> turn(-1.0, 1.0);
  std::vector<ViewPose> poses;
  for (int i = 0; i < spec.poses_per_scene; ++i) {
    const double x = u(rng), y = u(rng);
    const double to_centre = std::atan2(0.5 * spec.scene_size_m - y, 0.5 * spec.scene_size_m - x);
    ViewPose v;
    v.pose = {x, y, to_centre + 1.2 * turn(rng)};
    Jitter(spec, rng, &v);
    poses.push_back(v);
  }
  return poses;
}

// a transition scene: the near group's scene, lengthened east, with the far group's ground as a
// zone from the boundary to the east edge (blended over the scene's zone_blend_m, as the mixed
// scene's zones are); the camera stands before the boundary, looking east across it
TrainingScene TransitionScene(const TrainingSpec& spec, const TransitionSpec& t,
                              std::uint64_t seed) {
  std::mt19937_64 rng(seed * 15485863 + 11);
  const auto pick = [&](const std::vector<std::string>& names) -> const GroupSpec& {
    return GroupNamed(spec,
                      names[std::uniform_int_distribution<std::size_t>(0, names.size() - 1)(rng)]);
  };
  const GroupSpec& near = pick(t.near);
  const GroupSpec& far = pick(t.far);
  TrainingScene out;
  out.group = t.name;
  out.scene = GroupScene(spec, near, seed);
  // the far ground's parameters are drawn as for a scene of its own (another seed's draws)
  const sim::SceneSpec far_scene = GroupScene(spec, far, seed ^ 0x5bd1e995ULL);
  sim::SceneSpec& s = out.scene;
  s.name = t.name + "-" + near.name + "-" + far.name + "-" + std::to_string(seed);
  out.boundary_x_m = spec.pose_margin_m + std::max(0.0, spec.transition_view_m[1]);
  // far ground seen past the boundary to the camera's range and beyond, as on a route
  s.size_x_m =
      out.boundary_x_m + std::max(0.0, -spec.transition_view_m[0]) + 0.6 * spec.scene_size_m;
  s.goal_m = {s.size_x_m - spec.scene_size_m * 0.1, s.size_y_m * 0.5};
  sim::ZoneSpec z;
  z.name = far.name;
  z.ground_class = far.ground_class;
  z.min_m = {out.boundary_x_m, 0.0};
  z.max_m = {s.size_x_m, s.size_y_m};
  z.terrain = far_scene.terrain;
  z.rocks = far_scene.rocks;
  z.craters = far_scene.craters;
  z.hazards = far_scene.hazards;
  s.zones = {z};

  std::uniform_real_distribution<double> before(spec.transition_view_m[0],
                                                spec.transition_view_m[1]);
  std::uniform_real_distribution<double> across(0.25 * s.size_y_m, 0.75 * s.size_y_m);
  std::uniform_real_distribution<double> turn(-1.0, 1.0);
  for (int i = 0; i < spec.poses_per_scene; ++i) {
    ViewPose v;
    const double x = out.boundary_x_m - before(rng);
    v.pose = {x, across(rng), spec.transition_yaw_rad * turn(rng)};
    Jitter(spec, rng, &v);
    out.views.push_back(v);
  }
  return out;
}

}  // namespace

void GroupSpec::Validate() const {
  nav::CheckThat(!name.empty(), "name", "must not be empty");
  nav::CheckRange("weight", weight, 0.0, 1000.0);
  for (const auto& [field, r] : {std::pair<const char*, const Range*>{"octaves", &octaves},
                                 {"lacunarity", &lacunarity},
                                 {"persistence", &persistence},
                                 {"base_frequency_per_m", &base_frequency_per_m},
                                 {"height_variation_m", &height_variation_m},
                                 {"rock_coverage", &rock_coverage},
                                 {"rock_max_diameter_m", &rock_max_diameter_m},
                                 {"crater_count", &crater_count},
                                 {"pit_count", &pit_count},
                                 {"crack_count", &crack_count}})
    nav::CheckThat((*r)[0] <= (*r)[1], field, "range [lo, hi] needs lo <= hi");
  nav::CheckRange("rock_max_diameter_m", rock_max_diameter_m[0], 0.2, 10.0);
}

void TransitionSpec::Validate() const {
  nav::CheckThat(!name.empty(), "name", "must not be empty");
  nav::CheckThat(!near.empty(), "near", "needs at least one group name");
  nav::CheckThat(!far.empty(), "far", "needs at least one group name");
  nav::CheckRange("weight", weight, 0.0, 1000.0);
}

void TrainingSpec::Validate() const {
  nav::CheckThat(!name.empty() && name.find('/') == std::string::npos, "name",
                 "must be a non-empty file name");
  nav::CheckRange("train_scenes", train_scenes, 1, 100000);
  nav::CheckRange("eval_scenes", eval_scenes, 0, 100000);
  nav::CheckRange("train_transition_scenes", train_transition_scenes, 0, 100000);
  nav::CheckRange("eval_transition_scenes", eval_transition_scenes, 0, 100000);
  nav::CheckRange("poses_per_scene", poses_per_scene, 1, 1000);
  nav::CheckRange("scene_size_m", scene_size_m, 20.0, 1000.0);
  nav::CheckRange("resolution_m", resolution_m, 0.02, 1.0);
  nav::CheckRange("pose_margin_m", pose_margin_m, 0.0, 0.45 * scene_size_m);
  nav::CheckRange("pitch_jitter_deg", pitch_jitter_deg, 0.0, 20.0);
  nav::CheckRange("height_jitter_m", height_jitter_m, 0.0, 1.0);
  nav::CheckThat(
      validation_every == 0 || (validation_every >= 2 && validation_every <= train_scenes),
      "validation_every", "must be 0 (no validation) or in [2, train_scenes]");
  nav::CheckRange("transition_view_m", transition_view_m[0], -50.0, 200.0);
  nav::CheckRange("transition_view_m", transition_view_m[1], -50.0, 200.0);
  nav::CheckThat(transition_view_m[0] <= transition_view_m[1], "transition_view_m",
                 "range [lo, hi] needs lo <= hi");
  nav::CheckRange("transition_yaw_rad", transition_yaw_rad, 0.0, 1.5);
  nav::CheckThat(!groups.empty(), "groups", "needs at least one group");
  const std::uint64_t train_end = train_seed + train_scenes + train_transition_scenes;
  const std::uint64_t eval_end = eval_seed + eval_scenes + eval_transition_scenes;
  nav::CheckThat(train_end <= eval_seed || eval_end <= train_seed, "eval_seed",
                 "training and evaluation seeds overlap");
  for (std::size_t i = 0; i < groups.size(); ++i)
    nav::ValidateNested("groups[" + std::to_string(i) + "]", groups[i]);
  nav::CheckThat(
      !transitions.empty() || (train_transition_scenes == 0 && eval_transition_scenes == 0),
      "transitions", "needs at least one transition when transition scenes are asked for");
  for (std::size_t i = 0; i < transitions.size(); ++i) {
    const TransitionSpec& t = transitions[i];
    const std::string field = "transitions[" + std::to_string(i) + "]";
    nav::ValidateNested(field, t);
    for (const auto& [side, names] : {std::pair{".near", &t.near}, std::pair{".far", &t.far}})
      for (const auto& n : *names)
        nav::CheckThat(FindGroup(*this, n) != nullptr, field + side,
                       "'" + n + "' is not the name of a group");
  }
  nav::ValidateNested("forest", forest);
  nav::ValidateNested("oracle", oracle);
}

TrainingScene TrainingSceneAt(const TrainingSpec& spec, std::uint64_t seed0, int k,
                              int group_scenes) {
  const std::uint64_t seed = seed0 + static_cast<std::uint64_t>(k);
  TrainingScene out;
  if (k < group_scenes) {
    const GroupSpec& g = TakeTurn(spec.groups, k);
    out.group = g.name;
    out.scene = GroupScene(spec, g, seed);
    out.views = GroupPoses(spec, seed);
  } else {
    out = TransitionScene(spec, TakeTurn(spec.transitions, k - group_scenes), seed);
  }
  out.scene.Validate();
  return out;
}

}  // namespace rover::tools
