#pragma once
/// The rover camera: a pinhole camera rendered offscreen from the terrain (a sensor model).
///
/// This header has no GL types (Drake's render_gl / MuJoCo's split between the abstract scene and
/// its renderer): the OSMesa implementation lives in sim/render/osmesa_renderer.cc; a build without
/// OSMesa links sim/render/no_osmesa.cc, where MakeRenderer() throws and kHasOsmesa is false.
///
/// Camera frame C (the computer-vision convention): origin at the optical centre, +z along the
/// optical axis (forward), +x to the right of the image, +y down the image. X_WC maps camera-frame
/// points to the world: p_W = X_WC · p_C.
///
/// Pixel coordinates: (0, 0) is the top-left corner of the top-left pixel, u grows right, v down;
/// the centre of pixel (column i, row j) is (i + 0.5, j + 0.5). A point p_C projects to
///   u = fx · x / z + cx,   v = fy · y / z + cy.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "sim/terrain/terrain_model.h"

namespace rover::sim {

/// True when this build renders (OSMesa); false in a build with -DROVER_WITH_OSMESA=OFF.
extern const bool kHasOsmesa;

/// Pinhole camera intrinsics and resolution.
struct CameraSpec {
  int width_px{640};                                  ///< 16..1280
  int height_px{480};                                 ///< 16..960
  double horizontal_fov_rad{std::numbers::pi / 3.0};  ///< full horizontal FOV (60°), 10°..150°
  double near_m{0.05};                                ///< near clip plane, 0.001..10 m
  double far_m{1000.0};                               ///< far clip plane, > near_m, up to 100 km
  bool with_depth{false};  ///< also return linear depth (z along the optical axis)

  template <class A>
  void Serialize(A* a) {
    a->Visit("width_px", &width_px);
    a->Visit("height_px", &height_px);
    a->Visit("horizontal_fov_rad", &horizontal_fov_rad);
    a->Visit("near_m", &near_m);
    a->Visit("far_m", &far_m);
    a->Visit("with_depth", &with_depth);
  }
  /// @throws std::invalid_argument "field: must be in [lo, hi], got v".
  void Validate() const;
};

/// Pinhole intrinsics (pixels), square pixels, principal point at the image centre.
struct CameraIntrinsics {
  double fx{0}, fy{0}, cx{0}, cy{0};
};
/// fx = fy = (width / 2) / tan(hfov / 2), cx = width / 2, cy = height / 2.
CameraIntrinsics IntrinsicsOf(const CameraSpec& camera);

/// Projects a world point; std::nullopt when it is behind the camera (z_C <= 0). Returns (u, v).
std::optional<Eigen::Vector2d> ProjectToPixel(const CameraIntrinsics& k,
                                              const Eigen::Isometry3d& X_WC,
                                              const Eigen::Vector3d& p_W);

/// The camera pose of a mast camera on a level rover standing at (x, y) with heading yaw (rad
/// about +z from +x): optical centre `mast_height_m` above the ground (TerrainModel::HeightAt),
/// optical axis along the heading, pitched down by `pitch_down_rad` (negative looks up).
Eigen::Isometry3d MastCameraPose(const TerrainModel& terrain, double x_m, double y_m,
                                 double yaw_rad, double mast_height_m, double pitch_down_rad);

/// The same from a rover body pose X_WB (FLU: x forward, y left, z up) and the camera's mount:
/// optical centre at p_BC in the body frame, panned by `pan_rad` about the body's z (positive to
/// the left, as a pan-tilt mast turns its head), then pitched down by `pitch_down_rad`.
Eigen::Isometry3d CameraPoseOnBody(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& p_BC,
                                   double pitch_down_rad, double pan_rad = 0.0);

/// Lighting, atmosphere and level of detail. Colours are linear RGB; radiances are relative
/// (the image is exposed and tone-mapped to sRGB). Defaults: Mars in the late afternoon.
struct RenderSettings {
  /// Direction toward the sun in the world frame (need not be unit; z > 0). Default: 20° above
  /// the horizon, from the south-east, so that along an eastward route the shadows fall toward
  /// the camera on its left, where they are seen, and slopes facing the sun stand out.
  Eigen::Vector3d sun_direction_W{0.604, -0.720, 0.342};
  Eigen::Vector3d sun_rgb{2.1, 1.70, 1.25};           ///< warm low sun, each 0..20
  Eigen::Vector3d ambient_rgb{0.17, 0.14, 0.13};      ///< sky light from above, each 0..20
  bool shadows{true};                                 ///< shadow mapping of terrain and rocks
  int shadow_map_size_px{1024};                       ///< square shadow map, 256..8192
  double shadow_distance_m{45.0};                     ///< shadows drawn up to this range, 1..1000 m
  Eigen::Vector3d sky_horizon_rgb{0.78, 0.60, 0.44};  ///< dusty butterscotch horizon
  Eigen::Vector3d sky_zenith_rgb{0.42, 0.33, 0.28};   ///< darker, browner zenith
  double haze_distance_m{220.0};  ///< e-folding distance of the dust haze, 1..1e6 m (1e6 ≈ none)
  bool detail_texture{true};      ///< tiling detail texture (grain, pebbles) on ground and rocks
  double detail_strength{0.35};   ///< relative albedo and normal variation of the detail, 0..1
  double exposure{1.3};           ///< scale before tone mapping, 0.05..20
  double apron_m{300.0};  ///< ground drawn beyond the scene border (border heights), 0..5000 m
  int tile_cells{32};     ///< terrain tile edge in raster cells (power of two), 8..256
  double lod_max_error_px{1.0};  ///< coarsest terrain level whose height error projects below this
  double rock_min_size_px{1.5};  ///< rocks smaller than this on screen are not drawn, 0..100
  double rock_full_detail_px{16.0};    ///< smaller rocks use a 10-vertex hull, 0..10000
  double max_scene_memory_mb{3072.0};  ///< refuse scenes whose GPU data exceed this, 16..65536
  bool warm_up{true};  ///< render the warm-up frames in MakeRenderer (off only to measure why)

  template <class A>
  void Serialize(A* a) {
    a->Visit("sun_direction_W", &sun_direction_W);
    a->Visit("sun_rgb", &sun_rgb);
    a->Visit("ambient_rgb", &ambient_rgb);
    a->Visit("shadows", &shadows);
    a->Visit("shadow_map_size_px", &shadow_map_size_px);
    a->Visit("shadow_distance_m", &shadow_distance_m);
    a->Visit("sky_horizon_rgb", &sky_horizon_rgb);
    a->Visit("sky_zenith_rgb", &sky_zenith_rgb);
    a->Visit("haze_distance_m", &haze_distance_m);
    a->Visit("detail_texture", &detail_texture);
    a->Visit("detail_strength", &detail_strength);
    a->Visit("exposure", &exposure);
    a->Visit("apron_m", &apron_m);
    a->Visit("tile_cells", &tile_cells);
    a->Visit("lod_max_error_px", &lod_max_error_px);
    a->Visit("rock_min_size_px", &rock_min_size_px);
    a->Visit("rock_full_detail_px", &rock_full_detail_px);
    a->Visit("max_scene_memory_mb", &max_scene_memory_mb);
    a->Visit("warm_up", &warm_up);
  }
  /// @throws std::invalid_argument naming the field.
  void Validate() const;
};

/// A rendered frame with everything needed to interpret it.
struct CameraImage {
  int width{0};
  int height{0};
  std::vector<std::uint8_t> rgb;  ///< sRGB, width·height·3 bytes, row-major, top row first
  /// Linear depth z_C in metres per pixel (same layout), +infinity where the ray sees sky; empty
  /// unless CameraSpec::with_depth.
  std::vector<float> depth_m;
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_WC{Eigen::Isometry3d::Identity()};  ///< camera frame: see the file comment
};

/// What the last Render() drew (for benchmarks and tests).
struct RenderStats {
  int terrain_tiles{0};              ///< tiles drawn in the camera pass
  std::int64_t triangles{0};         ///< triangles submitted in the camera pass (terrain + rocks)
  int rocks{0};                      ///< rocks drawn in the camera pass
  std::int64_t shadow_triangles{0};  ///< triangles submitted in the shadow pass (0 if reused)
  /// The shadow map of the previous frame was reused: its light volume (fitted to the view)
  /// came out exactly the same, e.g. the same pose rendered again at another size.
  bool shadow_map_reused{false};
  double cpu_s{0};  ///< wall time of the whole Render() call
  /// With Renderer::set_profiling(true) only (else 0): each pass is finished (glFinish) and
  /// timed, and the fragment-shader invocations of each pass are counted. Profiling costs time.
  struct Pass {
    double s{0};                ///< wall time of the pass
    std::int64_t fragments{0};  ///< fragment-shader invocations
  };
  Pass shadow_pass, terrain_pass, rock_pass, sky_pass, readback_pass;
};

/// What it cost to set up the renderer.
struct SceneStats {
  double context_s{0};  ///< creating the GL context and compiling shaders
  double upload_s{0};   ///< building and uploading the terrain and rock data
  double warmup_s{0};   ///< the warm-up frames (see MakeRenderer)
  double memory_mb{0};  ///< GPU data uploaded
  int tiles{0};         ///< terrain tiles (apron included)
  int rocks{0};
  std::int64_t rock_triangles{0};
};

/// Renders camera images of one terrain. The scene is uploaded once by MakeRenderer(); Render()
/// never re-uploads it (only per-frame tile lists and uniforms change).
/// Not thread-safe: use one renderer from one thread at a time (several renderers may coexist).
class Renderer {
 public:
  virtual ~Renderer() = default;
  /// Renders the view from X_WC. Deterministic: the same terrain, settings, pose and camera give
  /// the same bytes. @throws std::invalid_argument for an invalid camera (CameraSpec::Validate).
  virtual CameraImage Render(const Eigen::Isometry3d& X_WC, const CameraSpec& camera) = 0;
  virtual const RenderStats& last_stats() const = 0;
  virtual const SceneStats& scene_stats() const = 0;
  /// Times and counts every pass in RenderStats (slower: the passes no longer overlap).
  virtual void set_profiling(bool on) = 0;
};

/// Creates the GL context, uploads terrain and rocks once and renders warm-up frames (Mesa's
/// llvmpipe draws the first frame size after context creation 2–3× slower until one size switch).
/// @throws std::invalid_argument for invalid settings or an empty terrain;
/// @throws std::runtime_error when no OSMesa context can be created (or the build has no OSMesa),
///         or the scene exceeds the texture size limit or max_scene_memory_mb (the message says
///         which size and limit).
std::unique_ptr<Renderer> MakeRenderer(const TerrainModel& terrain,
                                       const RenderSettings& settings = {});

}  // namespace rover::sim
