// The OSMesa camera renderer: an offscreen GL 4.5 core context (llvmpipe), the terrain as tiled
// height-texture grids with screen-space-error LOD, rocks as convex-hull meshes binned for culling,
// a sun shadow map fitted to the visible ground, a dusty sky and distance haze.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "sim/demand.h"
#include "sim/render/camera.h"
#include "sim/render/convex_hull.h"
#include "sim/render/osmesa_gl.h"
#include "sim/render/osmesa_shaders.h"
#include "sim/render/terrain_lod.h"

namespace rover::sim {

const bool kHasOsmesa = true;

namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr double kRockBinM = 8.0;
constexpr int kDetailSize = 256;
constexpr int kTerrainBands = 40;  // distance bands of the near-to-far terrain order

struct ContextDeleter {
  void operator()(std::remove_pointer_t<OSMesaContext>* c) const { OSMesaDestroyContext(c); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<OSMesaContext>, ContextDeleter>;

// splitmix64: a stateless hash for per-rock colour variation (deterministic, no global state)
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double Unit(std::uint64_t h) { return (h >> 11) * (1.0 / 9007199254740992.0); }

double LinearToSrgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

// a periodic fBm value-noise height field plus pebbles, as RGBA8: R albedo grain, G/B the slope
// (for normal perturbation), A unused; tiles seamlessly
std::vector<std::uint8_t> MakeDetailTexture() {
  const int n = kDetailSize;
  std::mt19937_64 rng(0x5eed'de7a'11ull);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  std::vector<float> height(static_cast<size_t>(n) * n, 0.0f), grain(height.size(), 0.0f);
  auto octave = [&](int period, float amp, std::vector<float>* out) {
    std::vector<float> lattice(static_cast<size_t>(period) * period);
    for (auto& v : lattice) v = u01(rng);
    const int cell = n / period;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const int gx = x / cell, gy = y / cell;
        float fx = static_cast<float>(x % cell) / cell, fy = static_cast<float>(y % cell) / cell;
        fx = fx * fx * (3 - 2 * fx), fy = fy * fy * (3 - 2 * fy);
        auto at = [&](int i, int j) { return lattice[((j % period) * period) + (i % period)]; };
        const float v = (1 - fy) * ((1 - fx) * at(gx, gy) + fx * at(gx + 1, gy)) +
                        fy * ((1 - fx) * at(gx, gy + 1) + fx * at(gx + 1, gy + 1));
        (*out)[static_cast<size_t>(y) * n + x] += amp * (v - 0.5f);
      }
  };
  for (int p = 4, k = 0; p <= 128; p *= 2, ++k) octave(p, std::pow(0.55f, k), &height);
  for (int p = 8, k = 0; p <= 256; p *= 2, ++k) octave(p, std::pow(0.6f, k), &grain);
  // pebbles: small raised discs, darker or lighter than the ground
  for (int i = 0; i < 420; ++i) {
    const float cx = u01(rng) * n, cy = u01(rng) * n, r = 1.0f + 3.5f * u01(rng) * u01(rng);
    const float tone = u01(rng) < 0.7f ? -0.55f : 0.4f;
    for (int dy = -6; dy <= 6; ++dy)
      for (int dx = -6; dx <= 6; ++dx) {
        const float d2 = (dx * dx + dy * dy) / (r * r);
        if (d2 >= 1.0f) continue;
        const int x = (static_cast<int>(cx) + dx + n) % n, y = (static_cast<int>(cy) + dy + n) % n;
        const size_t k = static_cast<size_t>(y) * n + x;
        height[k] += 0.6f * std::sqrt(1.0f - d2);
        grain[k] += tone * (1.0f - d2 * 0.5f);
      }
  }
  std::vector<std::uint8_t> rgba(static_cast<size_t>(n) * n * 4);
  auto byte = [](float v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0f, 255.0f)); };
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t k = static_cast<size_t>(y) * n + x;
      const float gx = height[y * n + (x + 1) % n] - height[y * n + (x + n - 1) % n];
      const float gy = height[((y + 1) % n) * n + x] - height[((y + n - 1) % n) * n + x];
      rgba[4 * k + 0] = byte(128.0f + 150.0f * grain[k]);
      rgba[4 * k + 1] = byte(128.0f - 160.0f * gx);
      rgba[4 * k + 2] = byte(128.0f - 160.0f * gy);
      rgba[4 * k + 3] = 255;
    }
  return rgba;
}

// terrain normals from central differences, RGBA8 (n·0.5 + 0.5)
std::vector<std::uint8_t> TerrainNormals(const TerrainModel& t) {
  const int nx = t.grid.size_x, ny = t.grid.size_y;
  const double res = t.grid.resolution_m;
  std::vector<std::uint8_t> out(static_cast<size_t>(nx) * ny * 4);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const int x0 = std::max(x - 1, 0), x1 = std::min(x + 1, nx - 1);
      const int y0 = std::max(y - 1, 0), y1 = std::min(y + 1, ny - 1);
      const double dzdx = (t.height_m[t.grid.Index(x1, y)] - t.height_m[t.grid.Index(x0, y)]) /
                          (std::max(x1 - x0, 1) * res);
      const double dzdy = (t.height_m[t.grid.Index(x, y1)] - t.height_m[t.grid.Index(x, y0)]) /
                          (std::max(y1 - y0, 1) * res);
      const Eigen::Vector3d n = Eigen::Vector3d(-dzdx, -dzdy, 1.0).normalized();
      const size_t k = 4 * static_cast<size_t>(t.grid.Index(x, y));
      for (int c = 0; c < 3; ++c)
        out[k + c] = static_cast<std::uint8_t>(std::lround((n[c] * 0.5 + 0.5) * 255.0));
      out[k + 3] = 255;
    }
  return out;
}

struct RockVertex {
  float p[3];
  std::int8_t n[4];
  std::uint8_t rgba[4];
};
static_assert(sizeof(RockVertex) == 20);

struct TileInstance {
  std::int32_t origin[2];
  std::int32_t scale;
  float skirt_z;
};
static_assert(sizeof(TileInstance) == 16);

struct LevelRange {
  std::uint32_t first_index{0};
  std::uint32_t index_count{0};
};

// the hull of at most `k` of the rock's vertices (farthest-point sampling from the top vertex):
// the low-detail mesh for rocks a few pixels wide and for the shadow pass; it lies inside the
// full hull, so it never shadows the rock's own sunlit faces
std::vector<std::array<int, 3>> CoarseHull(const std::vector<Eigen::Vector3d>& p, int k) {
  const int n = static_cast<int>(p.size());
  if (n <= k) return ConvexHullTriangles(p);
  std::vector<int> pick;
  std::vector<double> d2(n, std::numeric_limits<double>::max());
  int next = 0;
  for (int i = 1; i < n; ++i)
    if (p[i].z() > p[next].z()) next = i;
  for (int m = 0; m < k; ++m) {
    pick.push_back(next);
    int best = -1;
    for (int i = 0; i < n; ++i) {
      d2[i] = std::min(d2[i], (p[i] - p[next]).squaredNorm());
      if (best < 0 || d2[i] > d2[best]) best = i;
    }
    next = best;
  }
  std::vector<Eigen::Vector3d> sub;
  for (int i : pick) sub.push_back(p[i]);
  auto tris = ConvexHullTriangles(sub);
  for (auto& t : tris)
    for (int& v : t) v = pick[v];
  return tris.empty() ? ConvexHullTriangles(p) : tris;
}

constexpr int kCoarseRockVertices = 10;

// a rock's triangles, appended to the mesh with their area-weighted vertex normals; the coarse
// hull's triangles (same vertices) go to `coarse`
std::int64_t AppendRock(const Rock& rock, const AppearanceSpec& look, std::vector<RockVertex>* v,
                        std::vector<std::uint32_t>* idx, std::vector<std::uint32_t>* coarse) {
  const auto tris = ConvexHullTriangles(rock.hull_R);
  if (tris.empty()) return 0;
  const Eigen::Isometry3d X_WR = RockPose(rock);
  std::vector<Eigen::Vector3d> p_W(rock.hull_R.size()),
      n_W(rock.hull_R.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < p_W.size(); ++i) p_W[i] = X_WR * rock.hull_R[i];
  for (const auto& t : tris) {
    const Eigen::Vector3d a = (p_W[t[1]] - p_W[t[0]]).cross(p_W[t[2]] - p_W[t[0]]);
    for (int k : t) n_W[k] += a;
  }
  // per-rock albedo: the scene's rock colour, brighter or darker, slightly warmer or greyer
  const std::uint64_t h = Mix(static_cast<std::uint64_t>(rock.id) * 2654435761ull + 17);
  const double shade = 1.0 + look.variation * 2.2 * (Unit(h) - 0.5);
  const double warm = 0.06 * (Unit(Mix(h)) - 0.5);
  const Eigen::Vector3d rgb =
      (look.rock_rgb.cwiseProduct(Eigen::Vector3d(1 + warm, 1, 1 - warm)) * shade).cwiseMin(1.0);
  const auto base = static_cast<std::uint32_t>(v->size());
  for (size_t i = 0; i < p_W.size(); ++i) {
    RockVertex rv{};
    for (int c = 0; c < 3; ++c) rv.p[c] = static_cast<float>(p_W[i][c]);
    const Eigen::Vector3d n =
        n_W[i].norm() > 0 ? Eigen::Vector3d(n_W[i].normalized()) : Eigen::Vector3d::UnitZ();
    for (int c = 0; c < 3; ++c) rv.n[c] = static_cast<std::int8_t>(std::lround(n[c] * 127.0));
    for (int c = 0; c < 3; ++c)
      rv.rgba[c] = static_cast<std::uint8_t>(std::lround(std::clamp(rgb[c], 0.0, 1.0) * 255.0));
    rv.rgba[3] = 255;
    v->push_back(rv);
  }
  for (const auto& t : tris)
    for (int k : t) idx->push_back(base + static_cast<std::uint32_t>(k));
  for (const auto& t : CoarseHull(rock.hull_R, kCoarseRockVertices))
    for (int k : t) coarse->push_back(base + static_cast<std::uint32_t>(k));
  return static_cast<std::int64_t>(tris.size());
}

class OsmesaRenderer final : public Renderer {
 public:
  OsmesaRenderer(const TerrainModel& terrain, const RenderSettings& settings);
  ~OsmesaRenderer() override;
  OsmesaRenderer(const OsmesaRenderer&) = delete;
  OsmesaRenderer& operator=(const OsmesaRenderer&) = delete;

  CameraImage Render(const Eigen::Isometry3d& X_WC, const CameraSpec& camera) override;
  const RenderStats& last_stats() const override { return stats_; }
  const SceneStats& scene_stats() const override { return scene_stats_; }
  void set_profiling(bool on) override { profiling_ = on; }

 private:
  struct Program {
    GLuint id{0};
    GLint Loc(const gl::Api& g, const char* name) const { return g.GetUniformLocation(id, name); }
  };

  void MakeCurrent();
  void BeginPass();
  void EndPass(RenderStats::Pass* pass);
  void CheckGl(const std::string& what);
  GLuint Compile(GLenum type, const std::string& source);
  Program Link(const std::string& vs, const std::string& fs);
  void BuildPrograms();
  void CheckSceneFits(const TerrainModel& terrain);
  void UploadTerrain(const TerrainModel& terrain);
  void UploadRocks(const TerrainModel& terrain);
  void EnsureTargets(int width, int height);
  void SetLighting(const Program& p, const Eigen::Vector3d& eye_W, bool shadows_on);
  /// Draws the tiles, nearest to `eye_W` first when it is finite (see the definition).
  std::int64_t DrawTerrain(const std::vector<TileDraw>& tiles, const Eigen::Vector3d& eye_W);
  /// Rock size thresholds (bounding diameter, m, at 1 m distance; or absolute with no eye):
  /// smaller rocks are skipped, rocks from min to full use the coarse hull.
  struct RockDetail {
    double min_m_at_1m{0};
    double full_m_at_1m{0};
  };
  std::int64_t DrawRocks(const ConvexVolume& volume, const Eigen::Vector3d& eye_W,
                         const RockDetail& detail, int* rocks_drawn);
  void RenderShadowMap(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& k,
                       const CameraSpec& camera);

  RenderSettings settings_;
  Eigen::Vector3d sun_W_;
  std::vector<std::uint8_t> default_buffer_ = std::vector<std::uint8_t>(4 * 4 * 4);
  ContextPtr context_;
  gl::Api g_;
  GLint max_texture_px_{0};

  // scene (uploaded once)
  RasterGeometry grid_;
  TerrainTiling tiling_;
  std::vector<LevelRange> levels_;
  std::vector<RockBin> bins_;
  // per bin and mesh detail (0 full, 1 coarse): its first index, and the index count of its
  // first k rocks
  std::array<std::vector<std::uint32_t>, 2> bin_first_index_;
  std::array<std::vector<std::vector<std::uint32_t>>, 2> bin_cum_index_;
  GLuint tex_height_{0}, tex_normal_{0}, tex_albedo_{0}, tex_detail_{0}, tex_shadow_{0};
  GLuint vao_terrain_{0}, vbo_grid_{0}, ibo_grid_{0}, vbo_instances_{0};
  GLuint vao_rocks_{0}, vbo_rocks_{0}, ibo_rocks_{0};
  GLuint vao_empty_{0};
  Program terrain_, rock_, sky_, terrain_depth_, rock_depth_;

  // per frame
  GLuint fbo_{0}, rb_colour_{0}, rb_lindepth_{0}, rb_depth_{0}, fbo_shadow_{0};
  int target_w_{0}, target_h_{0};
  Eigen::Matrix4f light_{Eigen::Matrix4f::Identity()};
  Eigen::Matrix4d shadow_map_M_{Eigen::Matrix4d::Zero()};  // light volume of the map's content
  bool shadow_map_valid_{false};
  double shadow_texel_m_{0.0};
  std::vector<TileInstance> instances_;
  std::vector<int> group_first_, group_fill_, tile_group_;
  std::vector<std::pair<double, size_t>> bin_order_;
  std::vector<GLsizei> draw_counts_;
  std::vector<const void*> draw_offsets_;
  std::vector<std::uint8_t> readback_;
  std::vector<float> readback_depth_;
  RenderStats stats_;
  SceneStats scene_stats_;
  bool profiling_{false};
  GLuint query_{0};
  Clock::time_point pass_t0_;
};

OsmesaRenderer::OsmesaRenderer(const TerrainModel& terrain, const RenderSettings& settings)
    : settings_(settings), sun_W_(settings.sun_direction_W.normalized()), grid_(terrain.grid) {
  // context: GL 3.3 core asked for, llvmpipe answers 4.5 core; we need 4.5 (ClipControl)
  const auto t_context = Clock::now();
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  // Mesa 22.3's OSMesa dereferences a null screen (SIGSEGV in OSMesaCreateContextAttribs) when
  // GALLIUM_DRIVER names a driver it cannot create: refuse those names before calling it
  if (const char* driver = std::getenv("GALLIUM_DRIVER"); driver != nullptr && *driver != '\0' &&
                                                          std::strcmp(driver, "llvmpipe") != 0 &&
                                                          std::strcmp(driver, "softpipe") != 0)
    throw std::runtime_error(std::string("OSMesa: cannot create a context: GALLIUM_DRIVER=") +
                             driver + " is not a software driver OSMesa has (llvmpipe); unset it");
  context_.reset(OSMesaCreateContextAttribs(attribs, nullptr));
  if (!context_)
    throw std::runtime_error(
        "OSMesa: cannot create a GL 3.3+ core context (is Mesa's llvmpipe installed? "
        "LIBGL_ALWAYS_SOFTWARE and GALLIUM_DRIVER may select another driver)");
  MakeCurrent();
  g_.Load();
  GLint major = 0, minor = 0;
  g_.GetIntegerv(GL_MAJOR_VERSION, &major);
  g_.GetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 45)
    throw std::runtime_error("OSMesa: the context is GL " + std::to_string(major) + "." +
                             std::to_string(minor) + ", the renderer needs GL 4.5 core");
  g_.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture_px_);
  BuildPrograms();
  scene_stats_.context_s = SecondsSince(t_context);

  // scene: checked against the limits before anything is allocated, then uploaded once
  const auto t_upload = Clock::now();
  CheckSceneFits(terrain);
  UploadTerrain(terrain);
  UploadRocks(terrain);
  g_.Finish();
  CheckGl("uploading the scene");
  scene_stats_.upload_s = SecondsSince(t_upload);

  // warm-up: llvmpipe renders the first frame size after context creation 2–3× slower until one
  // size switch; two tiny frames of different sizes take that cost here, not in the first Render
  if (!settings_.warm_up) return;
  const auto t_warm = Clock::now();
  CameraSpec warm;
  warm.width_px = 64, warm.height_px = 48;
  const Eigen::Isometry3d X_WC =
      MastCameraPose(terrain, 0.5 * grid_.size_x * grid_.resolution_m,
                     0.5 * grid_.size_y * grid_.resolution_m, 0.0, 1.85, 0.2);
  Render(X_WC, warm);
  warm.width_px = 48, warm.height_px = 32;
  Render(X_WC, warm);
  scene_stats_.warmup_s = SecondsSince(t_warm);
  stats_ = {};
}

OsmesaRenderer::~OsmesaRenderer() {
  // every GL object dies with the context; make it current so Mesa can free them
  if (context_) OSMesaMakeCurrent(context_.get(), default_buffer_.data(), GL_UNSIGNED_BYTE, 4, 4);
}

void OsmesaRenderer::MakeCurrent() {
  if (!OSMesaMakeCurrent(context_.get(), default_buffer_.data(), GL_UNSIGNED_BYTE, 4, 4))
    throw std::runtime_error("OSMesa: cannot make the context current");
}

// profiling: each pass runs alone (finished before and after) under a fragment-shader counter
void OsmesaRenderer::BeginPass() {
  if (!profiling_) return;
  if (query_ == 0) g_.GenQueries(1, &query_);
  g_.Finish();
  pass_t0_ = Clock::now();
  g_.BeginQuery(GL_FRAGMENT_SHADER_INVOCATIONS, query_);
}

void OsmesaRenderer::EndPass(RenderStats::Pass* pass) {
  if (!profiling_) return;
  g_.EndQuery(GL_FRAGMENT_SHADER_INVOCATIONS);
  g_.Finish();
  pass->s = SecondsSince(pass_t0_);
  GLuint64 n = 0;
  g_.GetQueryObjectui64v(query_, GL_QUERY_RESULT, &n);
  pass->fragments = static_cast<std::int64_t>(n);
}

void OsmesaRenderer::CheckGl(const std::string& what) {
  const GLenum e = g_.GetError();
  if (e == GL_NO_ERROR) return;
  if (e == GL_OUT_OF_MEMORY)
    throw std::runtime_error("OSMesa: out of memory while " + what + " (scene data " +
                             std::to_string(static_cast<int>(scene_stats_.memory_mb)) +
                             " MB); use a coarser resolution or a smaller scene");
  std::ostringstream os;
  os << "OSMesa: GL error 0x" << std::hex << e << " while " << what;
  throw std::runtime_error(os.str());
}

GLuint OsmesaRenderer::Compile(GLenum type, const std::string& source) {
  const GLuint s = g_.CreateShader(type);
  const char* text = source.c_str();
  g_.ShaderSource(s, 1, &text, nullptr);
  g_.CompileShader(s);
  GLint ok = 0;
  g_.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    g_.GetShaderInfoLog(s, sizeof(log), nullptr, log);
    // a shader that does not compile is a bug in this file, not bad input
    std::fprintf(stderr, "rovernav: shader compile error:\n%s\n", log);
    ROVER_DEMAND(ok);
  }
  return s;
}

OsmesaRenderer::Program OsmesaRenderer::Link(const std::string& vs, const std::string& fs) {
  Program p;
  p.id = g_.CreateProgram();
  const GLuint v = Compile(GL_VERTEX_SHADER, vs), f = Compile(GL_FRAGMENT_SHADER, fs);
  g_.AttachShader(p.id, v);
  g_.AttachShader(p.id, f);
  g_.LinkProgram(p.id);
  GLint ok = 0;
  g_.GetProgramiv(p.id, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    g_.GetProgramInfoLog(p.id, sizeof(log), nullptr, log);
    std::fprintf(stderr, "rovernav: shader link error:\n%s\n", log);
    ROVER_DEMAND(ok);
  }
  g_.DeleteShader(v);
  g_.DeleteShader(f);
  return p;
}

void OsmesaRenderer::BuildPrograms() {
  const std::string head = std::string("#version 330 core\n") + shaders::kLighting;
  terrain_ = Link(shaders::kTerrainVertex, head + shaders::kTerrainFragment);
  rock_ = Link(shaders::kRockVertex, head + shaders::kRockFragment);
  sky_ = Link(shaders::kSkyVertex, head + shaders::kSkyFragment);
  terrain_depth_ = Link(shaders::kTerrainVertex, shaders::kDepthOnlyFragment);
  rock_depth_ = Link(shaders::kRockVertex, shaders::kDepthOnlyFragment);
  for (const Program* p : {&terrain_, &rock_, &sky_, &terrain_depth_, &rock_depth_}) {
    g_.UseProgram(p->id);
    g_.Uniform1i(p->Loc(g_, "u_height"), 0);
    g_.Uniform1i(p->Loc(g_, "u_normal"), 1);
    g_.Uniform1i(p->Loc(g_, "u_albedo"), 2);
    g_.Uniform1i(p->Loc(g_, "u_detail"), 3);
    g_.Uniform1i(p->Loc(g_, "u_shadow_map"), 4);
  }
  g_.GenVertexArrays(1, &vao_empty_);
  CheckGl("compiling the shaders");
}

void OsmesaRenderer::CheckSceneFits(const TerrainModel& terrain) {
  const int nx = terrain.grid.size_x, ny = terrain.grid.size_y;
  if (nx > max_texture_px_ || ny > max_texture_px_) {
    std::ostringstream os;
    os << "camera: scene raster " << nx << "×" << ny << " cells exceeds the renderer's texture "
       << "limit of " << max_texture_px_ << " cells a side; use a coarser resolution_m";
    throw std::runtime_error(os.str());
  }
  std::int64_t rock_vertices = 0, rock_faces = 0;
  for (const auto& r : terrain.rocks) {
    rock_vertices += static_cast<std::int64_t>(r.hull_R.size());
    rock_faces += 2 * static_cast<std::int64_t>(r.hull_R.size());
  }
  const double cells = static_cast<double>(nx) * ny;
  const double bytes = cells * (4.0 + 2.0 * 4.0 * 4.0 / 3.0) +
                       static_cast<double>(rock_vertices) * sizeof(RockVertex) +
                       static_cast<double>(rock_faces) * 12.0;
  scene_stats_.memory_mb = bytes / (1024.0 * 1024.0);
  if (scene_stats_.memory_mb > settings_.max_scene_memory_mb) {
    std::ostringstream os;
    os << "camera: the scene needs " << static_cast<int>(scene_stats_.memory_mb)
       << " MB of render data (" << nx << "×" << ny << " cells, " << terrain.rocks.size()
       << " rocks), more than max_scene_memory_mb = " << settings_.max_scene_memory_mb;
    throw std::runtime_error(os.str());
  }
}

void OsmesaRenderer::UploadTerrain(const TerrainModel& terrain) {
  const int nx = grid_.size_x, ny = grid_.size_y;
  g_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);

  // height: exact texels, fetched by the vertex shader (and the rock contact shading)
  g_.GenTextures(1, &tex_height_);
  g_.ActiveTexture(GL_TEXTURE0);
  g_.BindTexture(GL_TEXTURE_2D, tex_height_);
  g_.TexImage2D(GL_TEXTURE_2D, 0, GL_R32F, nx, ny, 0, GL_RED, GL_FLOAT, terrain.height_m.data());
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  CheckGl("uploading the height texture");

  // normals (full resolution, mipmapped): shading detail independent of the geometric LOD
  const auto normals = TerrainNormals(terrain);
  g_.GenTextures(1, &tex_normal_);
  g_.ActiveTexture(GL_TEXTURE1);
  g_.BindTexture(GL_TEXTURE_2D, tex_normal_);
  g_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, nx, ny, 0, GL_RGBA, GL_UNSIGNED_BYTE, normals.data());
  g_.GenerateMipmap(GL_TEXTURE_2D);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  CheckGl("uploading the normal texture");

  // albedo (sRGB, decoded to linear by the sampler); the scene's ground colour when absent
  std::vector<std::uint8_t> albedo = terrain.albedo_rgb;
  if (albedo.size() != static_cast<size_t>(nx) * ny * 3) {
    albedo.resize(static_cast<size_t>(nx) * ny * 3);
    for (size_t i = 0; i < albedo.size(); ++i)
      albedo[i] = static_cast<std::uint8_t>(
          std::lround(LinearToSrgb(terrain.spec.appearance.ground_rgb[i % 3]) * 255.0));
  }
  g_.GenTextures(1, &tex_albedo_);
  g_.ActiveTexture(GL_TEXTURE2);
  g_.BindTexture(GL_TEXTURE_2D, tex_albedo_);
  g_.TexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, nx, ny, 0, GL_RGB, GL_UNSIGNED_BYTE,
                albedo.data());
  g_.GenerateMipmap(GL_TEXTURE_2D);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  CheckGl("uploading the albedo texture");

  // detail: a small tiling texture, repeated over ground and rocks
  const auto detail = MakeDetailTexture();
  g_.GenTextures(1, &tex_detail_);
  g_.ActiveTexture(GL_TEXTURE3);
  g_.BindTexture(GL_TEXTURE_2D, tex_detail_);
  g_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, kDetailSize, kDetailSize, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                detail.data());
  g_.GenerateMipmap(GL_TEXTURE_2D);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);

  // shadow map: depth texture with hardware comparison; outside it everything is lit
  g_.GenTextures(1, &tex_shadow_);
  g_.ActiveTexture(GL_TEXTURE4);
  g_.BindTexture(GL_TEXTURE_2D, tex_shadow_);
  const int s = settings_.shadows ? settings_.shadow_map_size_px : 1;
  g_.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, s, s, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
                nullptr);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
  const float border[4] = {1, 1, 1, 1};
  g_.TexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  g_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  g_.GenFramebuffers(1, &fbo_shadow_);
  g_.BindFramebuffer(GL_FRAMEBUFFER, fbo_shadow_);
  g_.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, tex_shadow_, 0);
  g_.DrawBuffer(GL_NONE);
  g_.ReadBuffer(GL_NONE);
  if (g_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("OSMesa: the shadow-map framebuffer is incomplete");
  g_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  CheckGl("creating the shadow map");

  // tiles and the nested grid of every level: vertices (x, y, skirt) in level-0 steps
  tiling_ = BuildTerrainTiling(terrain, settings_.tile_cells, settings_.apron_m);
  scene_stats_.tiles = static_cast<int>(tiling_.tiles.size());
  const int T = tiling_.tile_cells;
  std::vector<std::int16_t> verts;
  std::vector<std::uint32_t> idx;
  for (int l = 0; l < tiling_.levels; ++l) {
    const int step = 1 << l, n = T / step;
    const auto base = static_cast<std::uint32_t>(verts.size() / 3);
    auto vid = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (n + 1) + i); };
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        verts.insert(verts.end(),
                     {static_cast<std::int16_t>(i * step), static_cast<std::int16_t>(j * step), 0});
    LevelRange range;
    range.first_index = static_cast<std::uint32_t>(idx.size());
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const auto a = vid(i, j), b = vid(i + 1, j), c = vid(i + 1, j + 1), d = vid(i, j + 1);
        idx.insert(idx.end(), {a, b, c, a, c, d});
      }
    // skirt: the border ring again, lowered, stitched to the ring
    std::vector<std::pair<int, int>> ring;
    for (int i = 0; i < n; ++i) ring.push_back({i, 0});
    for (int j = 0; j < n; ++j) ring.push_back({n, j});
    for (int i = n; i > 0; --i) ring.push_back({i, n});
    for (int j = n; j > 0; --j) ring.push_back({0, j});
    const auto skirt_base = static_cast<std::uint32_t>(verts.size() / 3);
    for (const auto& [i, j] : ring)
      verts.insert(verts.end(),
                   {static_cast<std::int16_t>(i * step), static_cast<std::int16_t>(j * step), 1});
    const auto m = static_cast<std::uint32_t>(ring.size());
    for (std::uint32_t k = 0; k < m; ++k) {
      const std::uint32_t k1 = (k + 1) % m;
      const auto top0 = vid(ring[k].first, ring[k].second);
      const auto top1 = vid(ring[k1].first, ring[k1].second);
      idx.insert(idx.end(), {top0, skirt_base + k, skirt_base + k1, top0, skirt_base + k1, top1});
    }
    range.index_count = static_cast<std::uint32_t>(idx.size()) - range.first_index;
    levels_.push_back(range);
  }
  g_.GenVertexArrays(1, &vao_terrain_);
  g_.BindVertexArray(vao_terrain_);
  g_.GenBuffers(1, &vbo_grid_);
  g_.BindBuffer(GL_ARRAY_BUFFER, vbo_grid_);
  g_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(std::int16_t)),
                verts.data(), GL_STATIC_DRAW);
  g_.EnableVertexAttribArray(0);
  g_.VertexAttribIPointer(0, 3, GL_SHORT, 3 * sizeof(std::int16_t), nullptr);
  g_.GenBuffers(1, &ibo_grid_);
  g_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_grid_);
  g_.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * 4), idx.data(),
                GL_STATIC_DRAW);
  g_.GenBuffers(1, &vbo_instances_);
  g_.BindBuffer(GL_ARRAY_BUFFER, vbo_instances_);
  g_.BufferData(GL_ARRAY_BUFFER, sizeof(TileInstance), nullptr, GL_STREAM_DRAW);
  g_.EnableVertexAttribArray(1);
  g_.VertexAttribIPointer(1, 3, GL_INT, sizeof(TileInstance), nullptr);
  g_.VertexAttribDivisor(1, 1);
  g_.EnableVertexAttribArray(2);
  g_.VertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, sizeof(TileInstance),
                         reinterpret_cast<const void*>(offsetof(TileInstance, skirt_z)));
  g_.VertexAttribDivisor(2, 1);
  g_.BindVertexArray(0);
  CheckGl("uploading the terrain grids");
}

void OsmesaRenderer::UploadRocks(const TerrainModel& terrain) {
  bins_ = BinRocks(terrain, kRockBinM);
  std::vector<RockVertex> vertices;
  std::vector<std::uint32_t> indices, coarse;
  std::vector<std::uint32_t> coarse_first;
  for (const auto& bin : bins_) {
    bin_first_index_[0].push_back(static_cast<std::uint32_t>(indices.size()));
    coarse_first.push_back(static_cast<std::uint32_t>(coarse.size()));
    std::vector<std::uint32_t> cum{0}, cum_coarse{0};
    for (int r : bin.rocks) {
      scene_stats_.rock_triangles +=
          AppendRock(terrain.rocks[r], terrain.spec.appearance, &vertices, &indices, &coarse);
      cum.push_back(static_cast<std::uint32_t>(indices.size()) - bin_first_index_[0].back());
      cum_coarse.push_back(static_cast<std::uint32_t>(coarse.size()) - coarse_first.back());
      ++scene_stats_.rocks;
    }
    bin_cum_index_[0].push_back(std::move(cum));
    bin_cum_index_[1].push_back(std::move(cum_coarse));
  }
  // one index buffer: the full meshes, then the coarse ones
  for (auto f : coarse_first)
    bin_first_index_[1].push_back(static_cast<std::uint32_t>(indices.size()) + f);
  indices.insert(indices.end(), coarse.begin(), coarse.end());
  g_.GenVertexArrays(1, &vao_rocks_);
  g_.BindVertexArray(vao_rocks_);
  g_.GenBuffers(1, &vbo_rocks_);
  g_.BindBuffer(GL_ARRAY_BUFFER, vbo_rocks_);
  g_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(RockVertex)),
                vertices.data(), GL_STATIC_DRAW);
  g_.EnableVertexAttribArray(0);
  g_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(RockVertex), nullptr);
  g_.EnableVertexAttribArray(1);
  g_.VertexAttribPointer(1, 3, GL_BYTE, GL_TRUE, sizeof(RockVertex),
                         reinterpret_cast<const void*>(offsetof(RockVertex, n)));
  g_.EnableVertexAttribArray(2);
  g_.VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(RockVertex),
                         reinterpret_cast<const void*>(offsetof(RockVertex, rgba)));
  g_.GenBuffers(1, &ibo_rocks_);
  g_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_rocks_);
  g_.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * 4),
                indices.data(), GL_STATIC_DRAW);
  g_.BindVertexArray(0);
  CheckGl("uploading the rocks");
}

void OsmesaRenderer::EnsureTargets(int width, int height) {
  if (width == target_w_ && height == target_h_) return;
  if (fbo_) {
    g_.DeleteFramebuffers(1, &fbo_);
    const GLuint rbs[3] = {rb_colour_, rb_lindepth_, rb_depth_};
    g_.DeleteRenderbuffers(3, rbs);
  }
  g_.GenFramebuffers(1, &fbo_);
  g_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  auto rb = [&](GLenum format, GLenum attachment) {
    GLuint id = 0;
    g_.GenRenderbuffers(1, &id);
    g_.BindRenderbuffer(GL_RENDERBUFFER, id);
    g_.RenderbufferStorage(GL_RENDERBUFFER, format, width, height);
    g_.FramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, id);
    return id;
  };
  rb_colour_ = rb(GL_RGBA8, GL_COLOR_ATTACHMENT0);
  rb_lindepth_ = rb(GL_R32F, GL_COLOR_ATTACHMENT1);
  rb_depth_ = rb(GL_DEPTH_COMPONENT32F, GL_DEPTH_ATTACHMENT);
  if (g_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("OSMesa: the " + std::to_string(width) + "×" + std::to_string(height) +
                             " framebuffer is incomplete");
  CheckGl("creating the framebuffer");
  target_w_ = width, target_h_ = height;
}

void OsmesaRenderer::SetLighting(const Program& p, const Eigen::Vector3d& eye_W, bool shadows_on) {
  const auto& s = settings_;
  g_.Uniform3f(p.Loc(g_, "u_sun_dir"), sun_W_.x(), sun_W_.y(), sun_W_.z());
  g_.Uniform3f(p.Loc(g_, "u_sun_rgb"), s.sun_rgb.x(), s.sun_rgb.y(), s.sun_rgb.z());
  g_.Uniform3f(p.Loc(g_, "u_ambient_rgb"), s.ambient_rgb.x(), s.ambient_rgb.y(), s.ambient_rgb.z());
  g_.Uniform3f(p.Loc(g_, "u_eye"), eye_W.x(), eye_W.y(), eye_W.z());
  g_.Uniform3f(p.Loc(g_, "u_horizon_rgb"), s.sky_horizon_rgb.x(), s.sky_horizon_rgb.y(),
               s.sky_horizon_rgb.z());
  g_.Uniform3f(p.Loc(g_, "u_zenith_rgb"), s.sky_zenith_rgb.x(), s.sky_zenith_rgb.y(),
               s.sky_zenith_rgb.z());
  g_.Uniform1f(p.Loc(g_, "u_haze_m"), s.haze_distance_m);
  g_.Uniform1f(p.Loc(g_, "u_exposure"), s.exposure);
  g_.Uniform1i(p.Loc(g_, "u_shadows"), shadows_on ? 1 : 0);
  g_.UniformMatrix4fv(p.Loc(g_, "u_light"), 1, GL_FALSE, light_.data());
  g_.Uniform1f(p.Loc(g_, "u_shadow_dist_m"), s.shadow_distance_m);
  g_.Uniform1f(p.Loc(g_, "u_shadow_texel_m"), shadow_texel_m_);
  g_.Uniform1f(p.Loc(g_, "u_detail_strength"), s.detail_texture ? s.detail_strength : 0.0);
}

std::int64_t OsmesaRenderer::DrawTerrain(const std::vector<TileDraw>& tiles,
                                         const Eigen::Vector3d& eye_W) {
  // near to far, so that the depth test rejects hidden ground before it is shaded (llvmpipe
  // shades a fragment only after its early depth test): tiles go into distance bands growing
  // by 1.25× from 2 m, and within a band into one instanced draw per level (a counting sort by
  // band, then level, keeps the tile order within a group); one band with no eye
  const int levels = tiling_.levels;
  auto band = [&](const TerrainTile& tile) {
    if (!eye_W.allFinite()) return 0;
    const double d = std::sqrt(tile.box_W.squaredExteriorDistance(eye_W));
    return d < 2.0 ? 0
                   : std::min(kTerrainBands - 1,
                              1 + static_cast<int>(std::log(d / 2.0) / std::log(1.25)));
  };
  group_first_.assign(static_cast<size_t>(kTerrainBands) * levels + 1, 0);
  tile_group_.resize(tiles.size());
  for (size_t i = 0; i < tiles.size(); ++i) {
    tile_group_[i] = band(tiling_.tiles[tiles[i].tile]) * levels + tiles[i].level;
    ++group_first_[tile_group_[i] + 1];
  }
  for (size_t g = 1; g < group_first_.size(); ++g) group_first_[g] += group_first_[g - 1];
  instances_.resize(tiles.size());
  group_fill_.assign(group_first_.begin(), group_first_.end() - 1);
  for (size_t i = 0; i < tiles.size(); ++i) {
    const TileDraw& t = tiles[i];
    const TerrainTile& tile = tiling_.tiles[t.tile];
    TileInstance& in = instances_[group_fill_[tile_group_[i]]++];
    in.origin[0] = tile.origin_cell.x(), in.origin[1] = tile.origin_cell.y();
    in.scale = tile.scale;
    in.skirt_z = static_cast<float>(tile.box_W.min().z() - 0.05 - tile.error_m[t.level]);
  }
  g_.BindVertexArray(vao_terrain_);
  g_.BindBuffer(GL_ARRAY_BUFFER, vbo_instances_);
  g_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instances_.size() * sizeof(TileInstance)),
                instances_.data(), GL_STREAM_DRAW);
  std::int64_t triangles = 0;
  for (size_t g = 0; g + 1 < group_first_.size(); ++g) {
    const int n = group_first_[g + 1] - group_first_[g];
    if (n == 0) continue;
    const int l = static_cast<int>(g) % levels;
    g_.DrawElementsInstancedBaseInstance(
        GL_TRIANGLES, static_cast<GLsizei>(levels_[l].index_count), GL_UNSIGNED_INT,
        reinterpret_cast<const void*>(static_cast<std::uintptr_t>(levels_[l].first_index) * 4), n,
        static_cast<GLuint>(group_first_[g]));
    triangles += static_cast<std::int64_t>(n) * levels_[l].index_count / 3;
  }
  return triangles;
}

std::int64_t OsmesaRenderer::DrawRocks(const ConvexVolume& volume, const Eigen::Vector3d& eye_W,
                                       const RockDetail& detail, int* rocks_drawn) {
  draw_counts_.clear();
  draw_offsets_.clear();
  std::int64_t indices = 0;
  // diameters descend: the rocks at or above a size threshold are a prefix of the bin
  auto prefix = [](const RockBin& bin, double threshold) {
    return static_cast<size_t>(std::upper_bound(bin.diameter_m.begin(), bin.diameter_m.end(),
                                                threshold,
                                                [](double t, double d) { return d < t; }) -
                               bin.diameter_m.begin());
  };
  auto emit = [&](int mesh, size_t b, size_t from, size_t to) {
    if (to <= from) return;
    const std::uint32_t first = bin_cum_index_[mesh][b][from];
    const std::uint32_t count = bin_cum_index_[mesh][b][to] - first;
    draw_counts_.push_back(static_cast<GLsizei>(count));
    draw_offsets_.push_back(reinterpret_cast<const void*>(
        static_cast<std::uintptr_t>(bin_first_index_[mesh][b] + first) * 4));
    indices += count;
  };
  // visible bins, near to far from a perspective eye (ties by index: deterministic)
  bin_order_.clear();
  for (size_t b = 0; b < bins_.size(); ++b) {
    if (!volume.MayIntersect(bins_[b].box_W)) continue;
    const double d =
        eye_W.allFinite() ? std::sqrt(bins_[b].box_W.squaredExteriorDistance(eye_W)) : 1.0;
    bin_order_.push_back({d, b});
  }
  if (eye_W.allFinite()) std::sort(bin_order_.begin(), bin_order_.end());
  for (const auto& [d, b] : bin_order_) {
    const RockBin& bin = bins_[b];
    // perspective: thresholds grow with the distance to the bin; orthographic: fixed sizes
    const size_t k_min = prefix(bin, detail.min_m_at_1m * d);
    const size_t k_full = std::min(k_min, prefix(bin, detail.full_m_at_1m * d));
    emit(0, b, 0, k_full);
    emit(1, b, k_full, k_min);
    if (rocks_drawn) *rocks_drawn += static_cast<int>(k_min);
  }
  if (draw_counts_.empty()) return 0;
  g_.BindVertexArray(vao_rocks_);
  g_.MultiDrawElements(GL_TRIANGLES, draw_counts_.data(), GL_UNSIGNED_INT, draw_offsets_.data(),
                       static_cast<GLsizei>(draw_counts_.size()));
  return indices / 3;
}

void OsmesaRenderer::RenderShadowMap(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& k,
                                     const CameraSpec& camera) {
  // light frame: z toward the sun
  const Eigen::Vector3d z_l = sun_W_;
  const Eigen::Vector3d hint =
      std::abs(z_l.z()) < 0.99 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x_l = hint.cross(z_l).normalized(), y_l = z_l.cross(x_l);
  auto to_light = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(x_l.dot(p), y_l.dot(p), z_l.dot(p));
  };

  // receivers: the camera frustum up to the shadow distance, cut to the slab of the scene
  // heights (vertices of frustum ∩ slab = frustum corners inside + frustum edges ∩ slab planes)
  const double zlo = tiling_.bounds_W.min().z() - 0.1, zhi = tiling_.bounds_W.max().z() + 0.1;
  const double dn = camera.near_m, df = std::min(camera.far_m, settings_.shadow_distance_m);
  const double l = -k.cx / k.fx, r = (camera.width_px - k.cx) / k.fx, t = -k.cy / k.fy,
               b = (camera.height_px - k.cy) / k.fy;
  std::array<Eigen::Vector3d, 8> c;
  int i = 0;
  for (double d : {dn, df})
    for (const auto& [u, v] : {std::pair{l, t}, {r, t}, {r, b}, {l, b}})
      c[i++] = X_WC * Eigen::Vector3d(u * d, v * d, d);
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : c)
    if (p.z() >= zlo && p.z() <= zhi) pts.push_back(p);
  const int edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                            {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (const auto& e : edges)
    for (double zp : {zlo, zhi}) {
      const Eigen::Vector3d &a = c[e[0]], &q = c[e[1]];
      if ((a.z() - zp) * (q.z() - zp) >= 0.0 || a.z() == q.z()) continue;
      pts.push_back(a + (q - a) * ((zp - a.z()) / (q.z() - a.z())));
    }
  if (pts.empty()) {  // looking at the sky: nothing receives a shadow
    light_ = Eigen::Matrix4f::Identity();
    shadow_texel_m_ = 0.0;
    return;
  }
  Eigen::AlignedBox3d box_l;
  for (const auto& p : pts) box_l.extend(to_light(p));
  // casters: anything of the scene between the receivers and the sun
  double z_top = box_l.max().z();
  for (int corner = 0; corner < 8; ++corner)
    z_top = std::max(
        z_top,
        to_light(tiling_.bounds_W.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)))
            .z());
  const double x0 = box_l.min().x(), x1 = box_l.max().x(), y0 = box_l.min().y(),
               y1 = box_l.max().y();
  const double z0 = box_l.min().z() - 0.5, z1 = z_top + 0.5;
  const int size = settings_.shadow_map_size_px;
  shadow_texel_m_ = std::max(x1 - x0, y1 - y0) / size;

  // world → [0,1]³ (x, y across the map, depth 0 at the sun's side)
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.block<1, 3>(0, 0) = x_l.transpose() / (x1 - x0);
  M(0, 3) = -x0 / (x1 - x0);
  M.block<1, 3>(1, 0) = y_l.transpose() / (y1 - y0);
  M(1, 3) = -y0 / (y1 - y0);
  M.block<1, 3>(2, 0) = -z_l.transpose() / (z1 - z0);
  M(2, 3) = z1 / (z1 - z0);
  M(3, 3) = 1.0;
  // the scene and the sun are static: the same light volume gives the same map
  if (shadow_map_valid_ && M == shadow_map_M_) {
    light_ = M.cast<float>();
    stats_.shadow_map_reused = true;
    return;
  }
  shadow_map_M_ = M;
  shadow_map_valid_ = true;
  light_ = M.cast<float>();
  Eigen::Matrix4d clip = Eigen::Matrix4d::Identity();  // [0,1] → NDC x, y (depth stays [0,1])
  clip(0, 0) = 2, clip(0, 3) = -1, clip(1, 1) = 2, clip(1, 3) = -1;
  const Eigen::Matrix4f view_proj = (clip * M).cast<float>();

  ConvexVolume volume;
  volume.planes = {{x_l.x(), x_l.y(), x_l.z(), -x0}, {-x_l.x(), -x_l.y(), -x_l.z(), x1},
                   {y_l.x(), y_l.y(), y_l.z(), -y0}, {-y_l.x(), -y_l.y(), -y_l.z(), y1},
                   {z_l.x(), z_l.y(), z_l.z(), -z0}, {-z_l.x(), -z_l.y(), -z_l.z(), z1}};
  const Eigen::Vector3d no_eye =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // terrain to about one texel of height error; rocks down to two texels across
  const auto tiles = SelectTiles(tiling_, volume, no_eye, 1.0 / shadow_texel_m_, 1.0);

  g_.BindFramebuffer(GL_FRAMEBUFFER, fbo_shadow_);
  g_.Viewport(0, 0, size, size);
  g_.DepthMask(GL_TRUE);
  g_.ClearDepth(1.0);
  g_.Clear(GL_DEPTH_BUFFER_BIT);
  g_.DepthFunc(GL_LESS);
  g_.Disable(GL_CULL_FACE);
  g_.Enable(GL_POLYGON_OFFSET_FILL);
  g_.PolygonOffset(1.5f, 2.0f);
  g_.UseProgram(terrain_depth_.id);
  g_.UniformMatrix4fv(terrain_depth_.Loc(g_, "u_view_proj"), 1, GL_FALSE, view_proj.data());
  g_.Uniform2i(terrain_depth_.Loc(g_, "u_size"), grid_.size_x, grid_.size_y);
  g_.Uniform1f(terrain_depth_.Loc(g_, "u_res"), static_cast<float>(grid_.resolution_m));
  g_.Uniform1i(terrain_depth_.Loc(g_, "u_extend_xy"), settings_.apron_m > 0 ? 1 : 0);
  stats_.shadow_triangles = DrawTerrain(tiles, no_eye);
  g_.UseProgram(rock_depth_.id);
  g_.UniformMatrix4fv(rock_depth_.Loc(g_, "u_view_proj"), 1, GL_FALSE, view_proj.data());
  // rocks two texels across and up: coarse hulls below 24 texels (their shadows are blurred anyway)
  stats_.shadow_triangles +=
      DrawRocks(volume, no_eye, {2.0 * shadow_texel_m_, 24.0 * shadow_texel_m_}, nullptr);
  g_.Disable(GL_POLYGON_OFFSET_FILL);
}

CameraImage OsmesaRenderer::Render(const Eigen::Isometry3d& X_WC, const CameraSpec& camera) {
  const auto t0 = Clock::now();
  camera.Validate();
  MakeCurrent();
  stats_ = {};
  const int w = camera.width_px, h = camera.height_px;
  EnsureTargets(w, h);
  const CameraIntrinsics k = IntrinsicsOf(camera);
  const Eigen::Vector3d eye_W = X_WC.translation();

  // camera → clip: reversed depth (1 at near, 0 at far) for precision far away
  const double n = camera.near_m, f = camera.far_m;
  Eigen::Matrix4d P_C = Eigen::Matrix4d::Zero();  // from camera-frame coordinates (x right, y down)
  P_C(0, 0) = 2 * k.fx / w;
  P_C(0, 2) = 2 * k.cx / w - 1;
  P_C(1, 1) = -2 * k.fy / h;
  P_C(1, 2) = 1 - 2 * k.cy / h;
  P_C(2, 2) = -n / (f - n);
  P_C(2, 3) = n * f / (f - n);
  P_C(3, 2) = 1;
  const Eigen::Matrix4d X_CW = X_WC.inverse().matrix();
  const Eigen::Matrix4f view_proj = (P_C * X_CW).cast<float>();
  const Eigen::Vector4f depth_row = X_CW.row(2).cast<float>();
  g_.ClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);

  // shadow map first
  const bool shadows_on = settings_.shadows;
  if (shadows_on) {
    BeginPass();
    RenderShadowMap(X_WC, k, camera);
    EndPass(&stats_.shadow_pass);
  }

  // camera pass: rocks, terrain, then the sky where nothing was drawn
  g_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  g_.DrawBuffers(camera.with_depth ? 2 : 1, buffers);
  g_.Viewport(0, 0, w, h);
  g_.DepthMask(GL_TRUE);
  g_.ClearDepth(0.0);
  const float black[4] = {0, 0, 0, 1}, zero[4] = {0, 0, 0, 0};
  g_.ClearBufferfv(GL_COLOR, 0, black);
  if (camera.with_depth) g_.ClearBufferfv(GL_COLOR, 1, zero);
  g_.Clear(GL_DEPTH_BUFFER_BIT);
  g_.Enable(GL_DEPTH_TEST);
  g_.DepthFunc(GL_GREATER);

  const ConvexVolume frustum =
      ViewFrustum(X_WC, k.fx, k.fy, k.cx, k.cy, w, h, camera.near_m, camera.far_m);
  const auto tiles = SelectTiles(tiling_, frustum, eye_W, k.fx, settings_.lod_max_error_px);
  stats_.terrain_tiles = static_cast<int>(tiles.size());
  // rocks first, then the ground they hide is rejected by the depth test before shading
  g_.Enable(GL_CULL_FACE);
  g_.CullFace(GL_BACK);
  g_.UseProgram(rock_.id);
  SetLighting(rock_, eye_W, shadows_on && shadow_texel_m_ > 0);
  g_.UniformMatrix4fv(rock_.Loc(g_, "u_view_proj"), 1, GL_FALSE, view_proj.data());
  g_.Uniform4f(rock_.Loc(g_, "u_depth_row"), depth_row[0], depth_row[1], depth_row[2],
               depth_row[3]);
  g_.Uniform2i(rock_.Loc(g_, "u_size"), grid_.size_x, grid_.size_y);
  g_.Uniform1f(rock_.Loc(g_, "u_res"), static_cast<float>(grid_.resolution_m));
  BeginPass();
  stats_.triangles = DrawRocks(
      frustum, eye_W, {settings_.rock_min_size_px / k.fx, settings_.rock_full_detail_px / k.fx},
      &stats_.rocks);
  EndPass(&stats_.rock_pass);
  g_.Disable(GL_CULL_FACE);
  g_.UseProgram(terrain_.id);
  SetLighting(terrain_, eye_W, shadows_on && shadow_texel_m_ > 0);
  g_.UniformMatrix4fv(terrain_.Loc(g_, "u_view_proj"), 1, GL_FALSE, view_proj.data());
  g_.Uniform4f(terrain_.Loc(g_, "u_depth_row"), depth_row[0], depth_row[1], depth_row[2],
               depth_row[3]);
  g_.Uniform2i(terrain_.Loc(g_, "u_size"), grid_.size_x, grid_.size_y);
  g_.Uniform1f(terrain_.Loc(g_, "u_res"), static_cast<float>(grid_.resolution_m));
  g_.Uniform1i(terrain_.Loc(g_, "u_extend_xy"), settings_.apron_m > 0 ? 1 : 0);
  g_.Uniform2f(terrain_.Loc(g_, "u_extent"), static_cast<float>(grid_.size_x * grid_.resolution_m),
               static_cast<float>(grid_.size_y * grid_.resolution_m));
  BeginPass();
  stats_.triangles += DrawTerrain(tiles, eye_W);
  EndPass(&stats_.terrain_pass);

  g_.DepthFunc(GL_GEQUAL);
  g_.DepthMask(GL_FALSE);
  g_.UseProgram(sky_.id);
  SetLighting(sky_, eye_W, false);
  const Eigen::Matrix3f R_WC = X_WC.linear().cast<float>();
  g_.UniformMatrix3fv(sky_.Loc(g_, "u_R_WC"), 1, GL_FALSE, R_WC.data());
  g_.Uniform4f(sky_.Loc(g_, "u_k"), k.fx, k.fy, k.cx, k.cy);
  g_.Uniform1f(sky_.Loc(g_, "u_height_px"), static_cast<float>(h));
  g_.BindVertexArray(vao_empty_);
  BeginPass();
  g_.DrawArrays(GL_TRIANGLES, 0, 3);
  EndPass(&stats_.sky_pass);
  g_.DepthMask(GL_TRUE);

  // read back, bottom row first in GL: flip to top row first
  CameraImage image;
  image.width = w, image.height = h;
  image.intrinsics = k;
  image.X_WC = X_WC;
  const size_t row = static_cast<size_t>(w) * 3;
  BeginPass();
  readback_.resize(row * h);
  g_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  g_.ReadBuffer(GL_COLOR_ATTACHMENT0);
  g_.ReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, readback_.data());
  image.rgb.resize(row * h);
  for (int y = 0; y < h; ++y) std::memcpy(&image.rgb[row * y], &readback_[row * (h - 1 - y)], row);
  if (camera.with_depth) {
    readback_depth_.resize(static_cast<size_t>(w) * h);
    g_.ReadBuffer(GL_COLOR_ATTACHMENT1);
    g_.ReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, readback_depth_.data());
    image.depth_m.resize(readback_depth_.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float d = readback_depth_[static_cast<size_t>(h - 1 - y) * w + x];
        image.depth_m[static_cast<size_t>(y) * w + x] =
            d > 0.0f ? d : std::numeric_limits<float>::infinity();
      }
  }
  EndPass(&stats_.readback_pass);
  CheckGl("rendering");
  stats_.cpu_s = SecondsSince(t0);
  return image;
}

}  // namespace

std::unique_ptr<Renderer> MakeRenderer(const TerrainModel& terrain,
                                       const RenderSettings& settings) {
  settings.Validate();
  if (terrain.grid.num_cells() <= 0 ||
      terrain.height_m.size() != static_cast<size_t>(terrain.grid.num_cells()))
    throw std::invalid_argument("camera: terrain: empty raster or height_m of the wrong size");
  return std::make_unique<OsmesaRenderer>(terrain, settings);
}

}  // namespace rover::sim
