#pragma once
/// The generated scenes the onboard image classifier is trained and evaluated on
/// (`rover classifier train|eval`), and the camera poses in each.
///
/// Two kinds of scene:
///  - a group scene: one class everywhere, its parameters drawn from the group's ranges, viewed
///    from random poses looking roughly toward the scene centre;
///  - a transition scene: the ground of one group ("near") up to a straight boundary, that of
///    another ("far") beyond it, as on a route from one zone into the next (the mixed scene's
///    flat → rocky → challenging → flat), viewed from poses before the boundary looking across it.
///    Group scenes alone never show a view whose foreground and background differ in class, and
///    the oracle labels such a view by the ground that fills the picture: a classifier trained on
///    them alone called half of the rocky views before the mixed scene's challenging zones
///    challenging (275 of 547 along the routes of mixed multi seeds 1–10).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "perception/image/image_classifier.h"
#include "perception/oracle_classifier.h"
#include "sim/terrain/scene_spec.h"

namespace rover::tools {

using Range = std::array<double, 2>;

/// Parameter ranges of one kind of training scene.
struct GroupSpec {
  std::string name;
  sim::GroundClass ground_class{sim::GroundClass::kFlat};
  double weight{1.0};  ///< share of the scenes, relative to the other groups
  Range octaves{3, 3};
  Range lacunarity{1.0, 1.0};
  Range persistence{0.5, 0.5};
  Range base_frequency_per_m{1.0 / 35.0, 1.0 / 35.0};
  Range height_variation_m{0.2, 0.2};
  Range rock_coverage{0.0, 0.0};
  Range rock_max_diameter_m{2.0, 2.0};  ///< largest rock footprint (the flat presets use 0.35 m)
  Range crater_count{0, 0};
  Range pit_count{0, 0};
  Range crack_count{0, 0};

  template <class A>
  void Serialize(A* a) {
    a->Visit("name", &name);
    a->Visit("ground_class", &ground_class);
    a->Visit("weight", &weight);
    a->Visit("octaves", &octaves);
    a->Visit("lacunarity", &lacunarity);
    a->Visit("persistence", &persistence);
    a->Visit("base_frequency_per_m", &base_frequency_per_m);
    a->Visit("height_variation_m", &height_variation_m);
    a->Visit("rock_coverage", &rock_coverage);
    a->Visit("rock_max_diameter_m", &rock_max_diameter_m);
    a->Visit("crater_count", &crater_count);
    a->Visit("pit_count", &pit_count);
    a->Visit("crack_count", &crack_count);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// A kind of transition scene: near ground from one of `near`'s groups, far ground from one of
/// `far`'s (each drawn per scene).
struct TransitionSpec {
  std::string name;
  std::vector<std::string> near;  ///< group names, at least one
  std::vector<std::string> far;   ///< group names, at least one
  double weight{1.0};             ///< share of the transition scenes, 0..1000

  template <class A>
  void Serialize(A* a) {
    a->Visit("name", &name);
    a->Visit("near", &near);
    a->Visit("far", &far);
    a->Visit("weight", &weight);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

struct TrainingSpec {
  std::string name{"rtrees-v1"};
  std::uint64_t train_seed{500000};  ///< scene k of training has seed train_seed + k
  std::uint64_t eval_seed{900000};   ///< scene k of evaluation has seed eval_seed + k
  int train_scenes{60};              ///< group scenes of training, 1..100000
  int eval_scenes{24};               ///< group scenes of evaluation, 0..100000
  /// Transition scenes, after the group scenes (scene k = train_scenes + j), 0..100000.
  int train_transition_scenes{0};
  int eval_transition_scenes{0};  ///< the same for evaluation, 0..100000
  int poses_per_scene{8};
  double scene_size_m{60.0};
  double resolution_m{0.1};
  double pose_margin_m{10.0};    ///< poses at least this far from the scene border
  double pitch_jitter_deg{0.0};  ///< camera pitch drawn uniformly in ±this about the mount's
  double height_jitter_m{0.0};   ///< camera height drawn uniformly in ±this about the mount's
  int validation_every{5};       ///< training scenes k with k % this == this − 1 validate; 0 none
  /// A transition view's camera stands this far before the boundary (negative: past it), drawn
  /// uniformly, within [-50, 200] m.
  Range transition_view_m{-6.0, 40.0};
  /// A transition view's heading off the boundary's normal, drawn uniformly in ±this, [0, 1.5] rad.
  double transition_yaw_rad{0.7};
  std::vector<GroupSpec> groups;
  std::vector<TransitionSpec> transitions;
  perception::ImageTrainParams forest;
  perception::OracleParams oracle;

  template <class A>
  void Serialize(A* a) {
    a->Visit("name", &name);
    a->Visit("train_seed", &train_seed);
    a->Visit("eval_seed", &eval_seed);
    a->Visit("train_scenes", &train_scenes);
    a->Visit("eval_scenes", &eval_scenes);
    a->Visit("train_transition_scenes", &train_transition_scenes);
    a->Visit("eval_transition_scenes", &eval_transition_scenes);
    a->Visit("poses_per_scene", &poses_per_scene);
    a->Visit("scene_size_m", &scene_size_m);
    a->Visit("resolution_m", &resolution_m);
    a->Visit("pose_margin_m", &pose_margin_m);
    a->Visit("pitch_jitter_deg", &pitch_jitter_deg);
    a->Visit("height_jitter_m", &height_jitter_m);
    a->Visit("validation_every", &validation_every);
    a->Visit("transition_view_m", &transition_view_m);
    a->Visit("transition_yaw_rad", &transition_yaw_rad);
    a->Visit("groups", &groups);
    a->Visit("transitions", &transitions);
    a->Visit("forest", &forest);
    a->Visit("oracle", &oracle);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// A survey pose with the camera's deviation from its mount.
struct ViewPose {
  sim::Pose2Spec pose;
  double pitch_offset_deg{0.0};
  double height_offset_m{0.0};
};

/// One generated scene and the poses it is viewed from.
struct TrainingScene {
  sim::SceneSpec scene;
  std::string group;  ///< the group's or the transition's name
  std::vector<ViewPose> views;
  double boundary_x_m{0.0};  ///< a transition scene's boundary (far ground at x ≥ it), else 0
};

/// Scene k (0-based) of a set whose first scene has seed `seed0`, with `group_scenes` group
/// scenes before the transition scenes: its seed is seed0 + k. Groups (and transitions) take
/// turns in proportion to their weights.
TrainingScene TrainingSceneAt(const TrainingSpec& spec, std::uint64_t seed0, int k,
                              int group_scenes);

}  // namespace rover::tools
