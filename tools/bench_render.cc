// `rover bench render`: camera frame time on a scene (default: the mixed scene, 640×480, shadows
// on), with context creation, scene upload and warm-up reported apart from the frames, and the
// onboard image classifier's inference on those frames (what the closed loop does with each).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "perception/image/image_classifier.h"
#include "sim/render/camera.h"
#include "sim/render/camera_poses.h"
#include "tools/atomic_file.h"
#include "tools/benches.h"
#include "tools/classifier_setup.h"
#include "tools/cli.h"
#include "tools/scene_loader.h"

namespace rover::tools {

namespace {

struct FrameFigures {
  double mean_ms{0}, median_ms{0}, p95_ms{0}, max_ms{0}, first_ms{0};
  double cpu_ms{0};  // process CPU time per frame, all threads (wall ≈ cpu / cores when idle)
  double triangles{0}, shadow_triangles{0}, tiles{0}, rocks{0};
};

FrameFigures Measure(sim::Renderer& renderer, const std::vector<Eigen::Isometry3d>& poses,
                     const sim::CameraSpec& camera, int rounds) {
  std::vector<double> ms;
  FrameFigures f;
  const std::clock_t c0 = std::clock();
  for (int r = 0; r < rounds; ++r)
    for (const auto& X_WC : poses) {
      renderer.Render(X_WC, camera);
      const auto& s = renderer.last_stats();
      ms.push_back(s.cpu_s * 1e3);
      f.triangles += static_cast<double>(s.triangles);
      f.shadow_triangles += static_cast<double>(s.shadow_triangles);
      f.tiles += s.terrain_tiles;
      f.rocks += s.rocks;
    }
  const double n = static_cast<double>(ms.size());
  f.cpu_ms = 1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / n;
  f.first_ms = ms.front();
  f.triangles /= n, f.shadow_triangles /= n, f.tiles /= n, f.rocks /= n;
  for (double m : ms) f.mean_ms += m / n;
  f.max_ms = *std::max_element(ms.begin(), ms.end());
  std::sort(ms.begin(), ms.end());
  f.median_ms = ms[ms.size() / 2];
  f.p95_ms = ms[std::min(ms.size() - 1, static_cast<size_t>(std::ceil(0.95 * n)) - 1)];
  return f;
}

// one profiled round: each pass finished and timed alone, fragment-shader invocations counted
struct PassFigures {
  const char* name;
  double ms{0}, fragments{0};
};
std::vector<PassFigures> Profile(sim::Renderer& renderer,
                                 const std::vector<Eigen::Isometry3d>& poses,
                                 const sim::CameraSpec& camera) {
  std::vector<PassFigures> out = {{"shadow map"}, {"terrain"}, {"rocks"}, {"sky"}, {"readback"}};
  renderer.set_profiling(true);
  for (const auto& X_WC : poses) {
    renderer.Render(X_WC, camera);
    const auto& s = renderer.last_stats();
    const sim::RenderStats::Pass* p[] = {&s.shadow_pass, &s.terrain_pass, &s.rock_pass, &s.sky_pass,
                                         &s.readback_pass};
    for (size_t i = 0; i < out.size(); ++i) {
      out[i].ms += p[i]->s * 1e3 / poses.size();
      out[i].fragments += static_cast<double>(p[i]->fragments) / poses.size();
    }
  }
  renderer.set_profiling(false);
  return out;
}

nlohmann::json ToJson(const FrameFigures& f) {
  return {{"mean_ms", f.mean_ms},     {"median_ms", f.median_ms},
          {"p95_ms", f.p95_ms},       {"max_ms", f.max_ms},
          {"first_ms", f.first_ms},   {"cpu_ms", f.cpu_ms},
          {"triangles", f.triangles}, {"shadow_triangles", f.shadow_triangles},
          {"tiles", f.tiles},         {"rocks", f.rocks}};
}

}  // namespace

int BenchRender(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--scene"},
                                        {"--poses"},
                                        {"--rounds"},
                                        {"--width"},
                                        {"--height"},
                                        {"--settings"},
                                        {"--profile", false},
                                        {"--shadows-only", false},
                                        {"--json"}});
  if (a.help()) {
    std::printf(
        "usage: rover bench render [--scene SCENE] [--poses N] [--rounds R] [--width W]\n"
        "                          [--height H] [--settings FILE] [--profile] [--shadows-only]\n"
        "                          [--json FILE]\n\n"
        "Times the OSMesa camera: context creation, scene upload and warm-up once, then R rounds\n"
        "of N frames along the scene's route (mast camera, 20° down, 70° FOV) with shadows on\n"
        "and off. Also measures Mesa's first-frame-size slowdown with the warm-up switched off.\n"
        "--profile adds one round with every pass finished and timed alone (shadow map, terrain,\n"
        "rocks, sky, read-back) and its fragment-shader invocations counted; --shadows-only skips\n"
        "the shadows-off and no-warm-up renderers.\n"
        "Then the shipped onboard image classifier on the same frames (CPU time per call).\n"
        "Targets: <= 50 ms per 640×480 frame with shadows on the mixed scene; <= 20 ms of CPU\n"
        "per classification.\n\n"
        "example:\n  rover bench render --scene mixed --poses 20 --rounds 2\n");
    return kExitOk;
  }
  const std::string scene = a.GetOr("--scene", "mixed");
  const int n = a.GetInt("--poses", 20), rounds = a.GetInt("--rounds", 2);
  if (n < 1 || n > 1000) throw UsageError("--poses: must be in [1, 1000]");
  if (rounds < 1 || rounds > 100) throw UsageError("--rounds: must be in [1, 100]");
  sim::CameraSpec camera;
  camera.width_px = a.GetInt("--width", 640);
  camera.height_px = a.GetInt("--height", 480);
  camera.horizontal_fov_rad = 70.0 * std::numbers::pi / 180.0;
  camera.Validate();

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const sim::TerrainModel terrain = LoadTerrain(scene);
  const double load_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& p : sim::PosesAlongRoute(terrain.spec, n))
    poses.push_back(sim::MastCameraPose(terrain, p.x_m, p.y_m, p.yaw_rad, 1.85,
                                        20.0 * std::numbers::pi / 180.0));

  std::printf("scene %s: %d×%d cells at %.3g m, %zu rocks (loaded in %.2f s)\n",
              terrain.spec.name.c_str(), terrain.grid.size_x, terrain.grid.size_y,
              terrain.grid.resolution_m, terrain.rocks.size(), load_s);
  nlohmann::json out = {{"scene", terrain.spec.name},
                        {"width_px", camera.width_px},
                        {"height_px", camera.height_px},
                        {"poses", n},
                        {"rounds", rounds}};

  // the renderer as every command makes it: setup costs, then frames with shadows on and off
  sim::RenderSettings settings;
  if (const auto path = a.Get("--settings"))
    settings = nav::io::LoadJsonFile<sim::RenderSettings>(*path);
  auto renderer = sim::MakeRenderer(terrain, settings);
  const auto& ss = renderer->scene_stats();
  std::printf(
      "  setup: context %.1f ms, upload %.1f ms (%.0f MB, %d tiles, %d rocks, %lld rock "
      "triangles), warm-up %.1f ms\n",
      ss.context_s * 1e3, ss.upload_s * 1e3, ss.memory_mb, ss.tiles, ss.rocks,
      static_cast<long long>(ss.rock_triangles), ss.warmup_s * 1e3);
  out["setup"] = {{"context_ms", ss.context_s * 1e3},
                  {"upload_ms", ss.upload_s * 1e3},
                  {"warmup_ms", ss.warmup_s * 1e3},
                  {"memory_mb", ss.memory_mb},
                  {"tiles", ss.tiles},
                  {"rocks", ss.rocks},
                  {"rock_triangles", ss.rock_triangles}};
  const FrameFigures on = Measure(*renderer, poses, camera, rounds);
  std::printf("\n  %-26s %8s %8s %8s %8s %8s %8s %10s %10s %6s %6s\n", "frames", "mean ms",
              "median", "p95", "max", "first", "cpu ms", "triangles", "shadow tri", "tiles",
              "rocks");
  auto row = [](const char* name, const FrameFigures& f) {
    std::printf("  %-26s %8.1f %8.1f %8.1f %8.1f %8.1f %8.1f %10.0f %10.0f %6.0f %6.0f\n", name,
                f.mean_ms, f.median_ms, f.p95_ms, f.max_ms, f.first_ms, f.cpu_ms, f.triangles,
                f.shadow_triangles, f.tiles, f.rocks);
  };
  row("shadows on (target <= 50)", on);
  out["shadows_on"] = ToJson(on);
  if (!a.Has("--shadows-only")) {
    settings.shadows = false;
    auto no_shadow = sim::MakeRenderer(terrain, settings);
    const FrameFigures off = Measure(*no_shadow, poses, camera, rounds);
    no_shadow.reset();
    // Mesa's first-size effect: a renderer without warm-up, the same frames
    settings.shadows = true;
    settings.warm_up = false;
    auto cold = sim::MakeRenderer(terrain, settings);
    const FrameFigures cold_figures = Measure(*cold, poses, camera, 1);
    row("shadows off", off);
    row("shadows on, no warm-up", cold_figures);
    out["shadows_off"] = ToJson(off);
    out["no_warmup"] = ToJson(cold_figures);
  }

  // the shipped onboard classifier on the same frames: process CPU time per call (all threads)
  {
    const perception::ImageClassifier model =
        perception::ImageClassifier::Load(DefaultImageModelDir().string());
    std::vector<double> ms;
    for (const auto& X_WC : poses) {
      const perception::RgbImage image = ToRgbImage(renderer->Render(X_WC, camera));
      const std::clock_t c0 = std::clock();
      (void)model.Classify(image);
      ms.push_back(1e3 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    }
    std::sort(ms.begin(), ms.end());
    const double median = ms[ms.size() / 2];
    std::printf("\n  %-26s %8.1f ms CPU median, %.1f max (target <= 20)\n",
                "image classifier inference", median, ms.back());
    out["classifier"] = {{"median_cpu_ms", median}, {"max_cpu_ms", ms.back()}};
  }

  if (a.Has("--profile")) {
    const auto passes = Profile(*renderer, poses, camera);
    std::printf("\n  %-26s %8s %12s %10s\n", "profiled pass (shadows on)", "ms", "fragments",
                "per pixel");
    nlohmann::json pj = nlohmann::json::object();
    for (const auto& p : passes) {
      std::printf("  %-26s %8.2f %12.0f %10.2f\n", p.name, p.ms, p.fragments,
                  p.fragments / (camera.width_px * camera.height_px));
      pj[p.name] = {{"ms", p.ms}, {"fragments", p.fragments}};
    }
    out["profile"] = pj;
  }
  if (const auto path = a.Get("--json")) WriteFileAtomic(*path, out.dump(2) + "\n");
  return kExitOk;
}

}  // namespace rover::tools
