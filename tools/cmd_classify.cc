// `rover classify`: the terrain class of one camera view (image, vlm, geometric or oracle
// classifier), of any picture (PNG, JPEG, PDS3 Navcam IMG), or the paper's Table I on the twelve
// presets.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "perception/elevation_map.h"
#include "perception/geometric_classifier.h"
#include "perception/image/image_classifier.h"
#include "perception/image/image_features.h"
#include "perception/oracle_classifier.h"
#include "sim/render/camera.h"
#include "sim/rover_model.h"
#include "sim/world.h"
#include "tools/atomic_file.h"
#include "tools/classifier_setup.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/image_io.h"
#include "tools/navcam_io.h"
#include "tools/perception_setup.h"
#include "tools/scene_loader.h"

namespace rover::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kUsage =
    "usage: rover classify SCENE --pose X,Y,YAW [--classifier image|vlm|geometric|oracle]\n"
    "       rover classify --image FILE.png|.jpg|.IMG [--classifier image|vlm]\n"
    "       rover classify --table1 [--classifiers geometric,image[,vlm]] --out DIR\n\n"
    "Prints one JSON answer (terrain class, rock and slope complexity, rationale, source) for the\n"
    "rover's navigation camera at a pose on a scene, or for a picture (PDS3 Navcam frames are "
    "read\n"
    "through GDAL). --table1 reproduces the paper's Table I on flat-1..4, rocky-1..4 and\n"
    "challenging-1..4 with five survey poses each: terrain parameters, the geometric method's "
    "rock\n"
    "grid number, slope value and slope variance, the average complexities and the accuracy of\n"
    "each method against the oracle (table1.md, table1.csv, poses.csv, config.json).\n"
    "Exit: 0 answered, 1 the classifier returned an error (printed as JSON), 2 bad input.\n\n"
    "options:\n"
    "  --classifier NAME    image (default), vlm, geometric or oracle\n"
    "  --classifiers LIST   --table1: comma-separated methods (default geometric,image)\n"
    "  --model DIR          image classifier model (default assets/models/rtrees-v4)\n"
    "  --vlm-config FILE    VLM config JSON (base URL, model, timeouts, cache); the key comes "
    "only\n"
    "                       from ROVER_VLM_API_KEY or OPENAI_API_KEY\n"
    "  --geometric FILE     geometric classifier thresholds (default\n"
    "                       assets/perception/geometric_classifier.json)\n"
    "  --save-image FILE    also write the camera image (.png or .jpg)\n"
    "  --out FILE|DIR       write the answer to FILE (JSON) / the Table I files to DIR\n\n"
    "examples:\n"
    "  rover classify rocky-2 --pose 40,40,0 --classifier image\n"
    "  rover classify --image ../shared/data/real/NLA_399621413EDR_F0030308NCAM00405M1.IMG\n"
    "  ROVER_VLM_BASE_URL=http://127.0.0.1:11434/v1 ROVER_VLM_MODEL=llava \\\n"
    "      rover classify challenging-1 --pose 20,20,0.785 --classifier vlm\n"
    "  rover classify --table1 --classifiers geometric,image --out results/table1\n";

enum class Method { kImage, kVlm, kGeometric, kOracle };

Method ParseMethod(const std::string& name, const std::string& flag) {
  if (name == "image") return Method::kImage;
  if (name == "vlm") return Method::kVlm;
  if (name == "geometric") return Method::kGeometric;
  if (name == "oracle") return Method::kOracle;
  throw UsageError(flag + ": expected image, vlm, geometric or oracle, got '" + name + "'");
}

const char* MethodName(Method m) {
  switch (m) {
    case Method::kImage:
      return "image";
    case Method::kVlm:
      return "vlm";
    case Method::kGeometric:
      return "geometric";
    case Method::kOracle:
      return "oracle";
  }
  return "?";
}

const char* StatusName(perception::ClassifierStatus s) {
  switch (s) {
    case perception::ClassifierStatus::kTimeout:
      return "timeout";
    case perception::ClassifierStatus::kTransportError:
      return "transport_error";
    case perception::ClassifierStatus::kBadAnswer:
      return "bad_answer";
    case perception::ClassifierStatus::kRefused:
      return "refused";
    case perception::ClassifierStatus::kNoData:
      return "no_data";
    case perception::ClassifierStatus::kCacheMiss:
      return "cache_miss";
  }
  return "?";
}

json ResultJson(const perception::ClassifierResult& r) {
  if (const auto* a = std::get_if<perception::TerrainAssessment>(&r)) {
    return {{"ok", true},
            {"terrain", nav::ToString(a->terrain)},
            {"rock_complexity", a->rock_complexity},
            {"slope_complexity", a->slope_complexity},
            {"rationale", a->rationale},
            {"source", a->source}};
  }
  const auto& e = std::get<perception::ClassifierError>(r);
  return {{"ok", false}, {"status", StatusName(e.status)}, {"reason", e.reason}};
}

/// Everything one classification at a pose needs, built once per scene.
struct SceneClassifiers {
  const sim::TerrainModel* terrain{nullptr};
  sim::RoverModel model;
  std::unique_ptr<sim::Renderer> renderer;
  nav::GridMap truth;
  std::unique_ptr<perception::ImageClassifier> image;
  std::unique_ptr<perception::VlmClassifier> vlm;
  perception::GeometricClassifierParams geometric;
};

struct PoseAnswer {
  perception::ClassifierResult result;
  double latency_s{0};
  perception::GeometricMetrics geometric_metrics;  ///< filled for the geometric method
};

perception::GeometricClassification GeometricAt(const SceneClassifiers& s, double x, double y,
                                                double yaw) {
  // the rover standing at the pose; its depth camera turning in place builds the elevation map
  const sim::World world(*s.terrain, s.model, sim::WorldParams{}, sim::Pose2Spec{x, y, yaw});
  const Eigen::Isometry3d X_WR = world.state().X_WR;
  std::mt19937_64 rng(1);
  const auto clouds = ScanAtPose(world, s.model, X_WR, RangeSensor::kDepth, 4, 1, rng);
  perception::ElevationMap elevation{perception::ElevationMapParams{}};
  elevation.MoveTo(X_WR.translation().head<2>());
  for (const auto& c : clouds) elevation.Update(c.points_L, c.X_WL);
  return perception::ClassifyGeometric(elevation.ToGridMap(), X_WR.translation().head<2>(),
                                       s.geometric);
}

PoseAnswer ClassifyAt(SceneClassifiers& s, Method m, double x, double y, double yaw,
                      sim::CameraImage* image_out) {
  const NavCamera cam = NavCameraAt(*s.terrain, s.model, x, y, yaw);
  PoseAnswer out;
  const auto t0 = Clock::now();
  if (m == Method::kOracle) {
    out.result = perception::ClassifyOracle(s.truth, cam.view).result;
  } else if (m == Method::kGeometric) {
    const auto g = GeometricAt(s, x, y, yaw);
    out.result = g.result;
    out.geometric_metrics = g.metrics;
  } else {
    const sim::CameraImage img = s.renderer->Render(cam.X_WC, cam.spec);
    if (image_out != nullptr) *image_out = img;
    const auto t1 = Clock::now();
    out.result =
        m == Method::kImage ? s.image->Classify(ToRgbImage(img)) : s.vlm->Classify(ToRgbImage(img));
    out.latency_s = std::chrono::duration<double>(Clock::now() - t1).count();
    return out;
  }
  out.latency_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

void Prepare(SceneClassifiers& s, const std::vector<Method>& methods, const ParsedArgs& a) {
  bool camera = false;
  for (Method m : methods) {
    camera = camera || m == Method::kImage || m == Method::kVlm;
    if (m == Method::kImage && !s.image)
      s.image = std::make_unique<perception::ImageClassifier>(
          perception::ImageClassifier::Load(a.GetOr("--model", DefaultImageModelDir().string())));
    if (m == Method::kVlm && !s.vlm)
      s.vlm = MakeVlmClassifier(a.GetOr("--vlm-config", ""), s.model);
    if (m == Method::kGeometric)
      s.geometric = LoadGeometricClassifierParams(a.GetOr("--geometric", ""));
  }
  if (camera && !s.renderer) s.renderer = sim::MakeRenderer(*s.terrain);
  s.truth = OracleGrid(*s.terrain);
}

void Emit(const ParsedArgs& a, const json& j) {
  const std::string text = j.dump(2) + "\n";
  if (const auto out = a.Get("--out")) WriteFileAtomic(*out, text);
  std::printf("%s", text.c_str());
}

int ClassifyImageFile(const ParsedArgs& a) {
  const std::string path = *a.Get("--image");
  const Method m = ParseMethod(a.GetOr("--classifier", "image"), "--classifier");
  if (m != Method::kImage && m != Method::kVlm)
    throw UsageError("--image: only the image and vlm classifiers see pictures, got '" +
                     std::string(MethodName(m)) + "'");
  const perception::RgbImage image = ReadClassifierImage(path);
  if (image.width < perception::kMinImageSide || image.height < perception::kMinImageSide)
    throw std::invalid_argument(path + ": " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " px is too small (at least " +
                                std::to_string(perception::kMinImageSide) + " px a side)");
  perception::ClassifierResult r;
  const auto t0 = Clock::now();
  if (m == Method::kImage) {
    const auto model =
        perception::ImageClassifier::Load(a.GetOr("--model", DefaultImageModelDir().string()));
    const auto t1 = Clock::now();
    r = model.Classify(image);
    (void)t1;
  } else {
    r = MakeVlmClassifier(a.GetOr("--vlm-config", ""), sim::RoverModel{})->Classify(image);
  }
  json j = ResultJson(r);
  j["classifier"] = MethodName(m);
  j["image"] = {{"path", path}, {"width", image.width}, {"height", image.height}};
  j["latency_s"] = std::chrono::duration<double>(Clock::now() - t0).count();
  Emit(a, j);
  return perception::Ok(r) ? kExitOk : kExitFailed;
}

int ClassifyScenePose(const ParsedArgs& a) {
  if (a.positional().size() != 1) throw UsageError("expected one SCENE argument");
  const auto pose = a.GetNumbers("--pose", 3);
  if (!pose) throw UsageError("--pose: required (X,Y,YAW)");
  const Method m = ParseMethod(a.GetOr("--classifier", "image"), "--classifier");
  const sim::TerrainModel terrain = LoadTerrain(a.positional()[0]);
  const double x = (*pose)[0], y = (*pose)[1], yaw = (*pose)[2];
  if (!(x >= 0 && y >= 0 && x <= terrain.spec.size_x_m && y <= terrain.spec.size_y_m))
    throw UsageError("--pose: " + std::to_string(x) + "," + std::to_string(y) +
                     " is off the scene (0.." + std::to_string(terrain.spec.size_x_m) + ", 0.." +
                     std::to_string(terrain.spec.size_y_m) + ")");
  SceneClassifiers s;
  s.terrain = &terrain;
  Prepare(s, {m}, a);
  sim::CameraImage image;
  const PoseAnswer ans = ClassifyAt(s, m, x, y, yaw, &image);
  json j = ResultJson(ans.result);
  j["classifier"] = MethodName(m);
  j["scene"] = a.positional()[0];
  j["pose"] = {{"x_m", x}, {"y_m", y}, {"yaw_rad", yaw}};
  j["latency_s"] = ans.latency_s;
  const auto oracle =
      perception::ClassifyOracle(s.truth, NavCameraAt(terrain, s.model, x, y, yaw).view);
  j["ground_truth"] = ResultJson(oracle.result);
  if (m == Method::kGeometric) j["geometric_metrics"] = nav::io::ToJson(ans.geometric_metrics);
  if (const auto save = a.Get("--save-image")) {
    if (image.rgb.empty())
      throw UsageError("--save-image: the " + std::string(MethodName(m)) +
                       " classifier renders no image");
    WriteImage(*save, Image8{image.width, image.height, 3, image.rgb});
  }
  Emit(a, j);
  return perception::Ok(ans.result) ? kExitOk : kExitFailed;
}

// Table I --------------------------------------------------------------------------------------

const char* const kPresets[] = {"flat-1",        "flat-2",        "flat-3",        "flat-4",
                                "rocky-1",       "rocky-2",       "rocky-3",       "rocky-4",
                                "challenging-1", "challenging-2", "challenging-3", "challenging-4"};

std::string Fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

int Table1(const ParsedArgs& a) {
  const std::string out = a.Require("--out");
  std::vector<Method> methods;
  for (const std::string& item : SplitList(a.GetOr("--classifiers", "geometric,image")))
    methods.push_back(ParseMethod(item, "--classifiers"));
  if (methods.empty()) throw UsageError("--classifiers: needs at least one method");
  std::vector<Method> with_oracle = methods;
  with_oracle.push_back(Method::kOracle);

  std::string poses_csv =
      "scene,pose,x_m,y_m,yaw_rad,truth,method,ok,terrain,rock_complexity,"
      "slope_complexity,latency_s,rock_cells,mean_slope_deg,slope_variance_deg2\n";
  json rows = json::array();
  std::map<std::string, std::pair<int, int>> totals;  // method -> right, total
  for (const char* name : kPresets) {
    const sim::TerrainModel terrain = LoadTerrain(name);
    SceneClassifiers s;
    s.terrain = &terrain;
    Prepare(s, with_oracle, a);
    json row;
    row["scene"] = name;
    row["scene_class"] = sim::ToString(terrain.spec.ground_class);
    row["octaves"] = terrain.spec.terrain.octaves;
    row["lacunarity"] = terrain.spec.terrain.lacunarity;
    row["height_variation_m"] = terrain.spec.terrain.height_variation_m;
    row["rock_coverage"] = terrain.spec.rocks.coverage;
    std::map<std::string, std::vector<double>> acc;  // per method: right flags, rock, slope
    double rock_cells = 0, slope = 0, slope_var = 0;
    int geometric_n = 0;
    const auto& poses = terrain.spec.survey_poses;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const auto& p = poses[k];
      const auto truth_ans = ClassifyAt(s, Method::kOracle, p.x_m, p.y_m, p.yaw_rad, nullptr);
      const std::string truth =
          perception::Ok(truth_ans.result)
              ? nav::ToString(std::get<perception::TerrainAssessment>(truth_ans.result).terrain)
              : "none";
      for (Method m : methods) {
        const PoseAnswer ans = ClassifyAt(s, m, p.x_m, p.y_m, p.yaw_rad, nullptr);
        const std::string mname = MethodName(m);
        const auto* as = std::get_if<perception::TerrainAssessment>(&ans.result);
        const bool right = as != nullptr && truth == nav::ToString(as->terrain);
        acc[mname + ":right"].push_back(right);
        if (as) {
          acc[mname + ":rock"].push_back(as->rock_complexity);
          acc[mname + ":slope"].push_back(as->slope_complexity);
        }
        totals[mname].first += right;
        totals[mname].second += 1;
        if (m == Method::kGeometric) {
          rock_cells += ans.geometric_metrics.rock_cells;
          slope += ans.geometric_metrics.mean_slope_deg;
          slope_var += ans.geometric_metrics.slope_variance_deg2;
          ++geometric_n;
        }
        poses_csv +=
            std::string(name) + "," + std::to_string(k) + "," + Fmt(p.x_m, 2) + "," +
            Fmt(p.y_m, 2) + "," + Fmt(p.yaw_rad, 4) + "," + truth + "," + mname + "," +
            (as ? "1" : "0") + "," + (as ? nav::ToString(as->terrain) : "") + "," +
            (as ? Fmt(as->rock_complexity, 3) : "") + "," +
            (as ? Fmt(as->slope_complexity, 3) : "") + "," + Fmt(ans.latency_s, 4) + "," +
            (m == Method::kGeometric ? std::to_string(ans.geometric_metrics.rock_cells) + "," +
                                           Fmt(ans.geometric_metrics.mean_slope_deg, 3) + "," +
                                           Fmt(ans.geometric_metrics.slope_variance_deg2, 3)
                                     : ",,") +
            "\n";
      }
    }
    auto mean = [](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x;
      return v.empty() ? std::nan("") : s / v.size();
    };
    if (geometric_n > 0) {
      row["geometric_rock_cells"] = rock_cells / geometric_n;
      row["geometric_mean_slope_deg"] = slope / geometric_n;
      row["geometric_slope_variance_deg2"] = slope_var / geometric_n;
    }
    for (Method m : methods) {
      const std::string mname = MethodName(m);
      row["accuracy"][mname] = mean(acc[mname + ":right"]);
      if (m != Method::kGeometric) {
        row["rock_complexity"][mname] = mean(acc[mname + ":rock"]);
        row["slope_complexity"][mname] = mean(acc[mname + ":slope"]);
      }
    }
    rows.push_back(row);
    std::fprintf(stderr, "table1: %s done\n", name);
  }

  // markdown and CSV in the paper's layout
  auto num = [](const json& v, int d) {
    return v.is_number() && std::isfinite(v.get<double>()) ? Fmt(v.get<double>(), d)
                                                           : std::string("–");
  };
  std::ostringstream md, csv;
  md << "# Table I: terrain classification (" << std::size(kPresets)
     << " presets, their survey poses)\n\n";
  md << "| group | octaves | lacunarity | height var. (m) | rock coverage | rock grid num. | slope "
        "value (deg) | slope variance (deg²) |";
  csv << "scene,scene_class,octaves,lacunarity,height_variation_m,rock_coverage,"
         "geometric_rock_cells,geometric_mean_slope_deg,geometric_slope_variance_deg2";
  for (Method m : methods) {
    if (m == Method::kGeometric) continue;
    md << " " << MethodName(m) << " rock cx. | " << MethodName(m) << " slope cx. |";
    csv << "," << MethodName(m) << "_rock_complexity," << MethodName(m) << "_slope_complexity";
  }
  for (Method m : methods) {
    md << " acc. " << MethodName(m) << " |";
    csv << ",accuracy_" << MethodName(m);
  }
  md << "\n|" << std::string("---|").c_str();
  for (int i = 0; i < 7; ++i) md << "---|";
  for (Method m : methods) md << (m == Method::kGeometric ? "---|" : "---|---|---|");
  md << "\n";
  csv << "\n";
  for (const auto& r : rows) {
    md << "| " << r["scene"].get<std::string>() << " | " << r["octaves"] << " | "
       << num(r["lacunarity"], 1) << " | " << num(r["height_variation_m"], 1) << " | "
       << num(r["rock_coverage"], 2) << " | " << num(r.value("geometric_rock_cells", json()), 1)
       << " | " << num(r.value("geometric_mean_slope_deg", json()), 3) << " | "
       << num(r.value("geometric_slope_variance_deg2", json()), 3) << " |";
    csv << r["scene"].get<std::string>() << "," << r["scene_class"].get<std::string>() << ","
        << r["octaves"] << "," << num(r["lacunarity"], 2) << "," << num(r["height_variation_m"], 2)
        << "," << num(r["rock_coverage"], 3) << ","
        << num(r.value("geometric_rock_cells", json()), 1) << ","
        << num(r.value("geometric_mean_slope_deg", json()), 3) << ","
        << num(r.value("geometric_slope_variance_deg2", json()), 3);
    for (Method m : methods) {
      if (m == Method::kGeometric) continue;
      md << " " << num(r["rock_complexity"][MethodName(m)], 2) << " | "
         << num(r["slope_complexity"][MethodName(m)], 2) << " |";
      csv << "," << num(r["rock_complexity"][MethodName(m)], 3) << ","
          << num(r["slope_complexity"][MethodName(m)], 3);
    }
    for (Method m : methods) {
      md << " " << Fmt(100.0 * r["accuracy"][MethodName(m)].get<double>(), 0) << "% |";
      csv << "," << num(r["accuracy"][MethodName(m)], 3);
    }
    md << "\n";
    csv << "\n";
  }
  md << "\noverall accuracy:";
  json overall;
  for (const auto& [mname, rt] : totals) {
    const double acc = rt.second > 0 ? static_cast<double>(rt.first) / rt.second : 0.0;
    overall[mname] = {{"right", rt.first}, {"poses", rt.second}, {"accuracy", acc}};
    md << " " << mname << " " << Fmt(100.0 * acc, 1) << "% (" << rt.first << "/" << rt.second
       << ");";
  }
  md << "\nground truth: the oracle (class raster over the camera's footprint).\n";
  json config;
  config["classifiers"] = json::array();
  for (Method m : methods) config["classifiers"].push_back(MethodName(m));
  config["model"] = a.GetOr("--model", DefaultImageModelDir().string());
  config["geometric"] = nav::io::ToJson(LoadGeometricClassifierParams(a.GetOr("--geometric", "")));
  config["presets"] = json::array();
  for (const char* p : kPresets) config["presets"].push_back(p);
  config["overall"] = overall;
  config["rows"] = rows;
  StagedDirectory dir(out);
  WriteFileAtomic((dir.path() / "table1.md").string(), md.str());
  WriteFileAtomic((dir.path() / "table1.csv").string(), csv.str());
  WriteFileAtomic((dir.path() / "poses.csv").string(), poses_csv);
  WriteFileAtomic((dir.path() / "config.json").string(), config.dump(2) + "\n");
  dir.Commit();
  std::printf("%s", md.str().c_str());
  return kExitOk;
}

}  // namespace

int RunClassify(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--pose"},
                                        {"--classifier"},
                                        {"--classifiers"},
                                        {"--model"},
                                        {"--vlm-config"},
                                        {"--geometric"},
                                        {"--save-image"},
                                        {"--out"},
                                        {"--image"},
                                        {"--table1", false}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (a.Has("--table1")) return Table1(a);
  if (a.Has("--image")) {
    if (!a.positional().empty()) throw UsageError("--image takes no SCENE argument");
    return ClassifyImageFile(a);
  }
  return ClassifyScenePose(a);
}

}  // namespace rover::tools
