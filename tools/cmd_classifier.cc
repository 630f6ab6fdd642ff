// `rover classifier train|eval`: the onboard image classifier's training from rendered scenes
// labelled by the oracle, and its evaluation on held-out scenes and the Table I presets.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "nav/validate.h"
#include "perception/image/image_classifier.h"
#include "perception/image/image_features.h"
#include "perception/oracle_classifier.h"
#include "perception/vlm/sha256.h"
#include "sim/render/camera.h"
#include "sim/rover_model.h"
#include "sim/terrain/terrain_generator.h"
#include "tools/atomic_file.h"
#include "tools/classifier_setup.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/image_io.h"
#include "tools/scene_loader.h"
#include "tools/training_scenes.h"

namespace rover::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kUsage =
    "usage: rover classifier train [--spec FILE] [--out DIR] [--cache DIR]\n"
    "       rover classifier eval [--spec FILE] [--model DIR] [--no-presets] [--cache DIR] --out "
    "DIR\n\n"
    "train: generates scenes from the spec's per-class parameter ranges (seeds disjoint from the\n"
    "  presets), and transition scenes (one group's ground up to a boundary, another's beyond it,\n"
    "  viewed from before it, as on a route from one zone into the next), renders the navigation\n"
    "  camera at several poses in each, labels every image with the oracle (class raster, rock\n"
    "  cover and slope over the camera's footprint), extracts the image features and trains the\n"
    "  forests; writes the model directory (default\n"
    "  assets/models/<spec name>). Every validation_every-th training scene is first held out:\n"
    "  the forests fitted on the others are scored on it (model selection), then the model is\n"
    "  refitted on all training scenes.\n"
    "eval: the same on held-out scenes (the spec's eval_seed) and on the twelve Table I presets\n"
    "  (five survey poses each): confusion matrices, accuracy, mean absolute score error;\n"
    "  accuracy per scene group and for one-class and transition views apart; writes eval.json,\n"
    "  confusion.csv, samples.csv and report.md.\n\n"
    "options:\n"
    "  --spec FILE    training spec (default assets/classifier/default.json)\n"
    "  --model DIR    model to evaluate (default assets/models/rtrees-v4)\n"
    "  --no-presets   eval: skip the Table I presets\n"
    "  --out DIR      output directory (replaced atomically)\n"
    "  --validate-only  train: stop after the validation score (model selection), write nothing\n"
    "  --cache DIR    keep the rendered, labelled images of each generated scene here and reuse\n"
    "                 them (keyed by the scene, poses, camera and oracle; delete it when the\n"
    "                 renderer changes)\n\n"
    "examples:\n"
    "  rover classifier train --out assets/models/rtrees-v4\n"
    "  rover classifier eval --out results/classifier-eval\n";

struct LabelledImage {
  std::string scene;
  std::string group;
  std::string kind;    ///< "one-class" or "transition" (a generated scene), "preset"
  int scene_index{0};  ///< k of the generated scene (−1 for a preset)
  double x{0}, y{0}, yaw{0};
  perception::ImageSample sample;
};

// the rendered image and oracle label of one view, as kept in the image cache
struct RenderedView {
  ViewPose view;
  Image8 image;
  int label{0};
  double rock_complexity{0}, slope_complexity{0};
};

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// renders `views` of one terrain, labels them by the oracle (views with no ground are dropped)
std::vector<RenderedView> RenderViews(const sim::TerrainModel& terrain,
                                      const std::vector<ViewPose>& views,
                                      const perception::OracleParams& oracle_params) {
  const sim::RoverModel nominal;
  const nav::GridMap truth = OracleGrid(terrain);
  auto renderer = sim::MakeRenderer(terrain);
  std::vector<RenderedView> out;
  for (const auto& v : views) {
    // the mast camera moved by the view's jitter
    sim::RoverModel model = nominal;
    model.camera.mount.pitch_down_deg += v.pitch_offset_deg;
    model.camera.mount.p_R_m.z() += v.height_offset_m;
    const NavCamera cam = NavCameraAt(terrain, model, v.pose.x_m, v.pose.y_m, v.pose.yaw_rad);
    const auto oracle = perception::ClassifyOracle(truth, cam.view, oracle_params);
    if (!perception::Ok(oracle.result)) continue;
    const auto& a = std::get<perception::TerrainAssessment>(oracle.result);
    const sim::CameraImage image = renderer->Render(cam.X_WC, cam.spec);
    RenderedView r;
    r.view = v;
    r.image = Image8{image.width, image.height, 3, image.rgb};
    r.label = static_cast<int>(a.terrain);
    r.rock_complexity = a.rock_complexity;
    r.slope_complexity = a.slope_complexity;
    out.push_back(std::move(r));
  }
  return out;
}

// the cache key of a scene's views: everything the images and labels depend on
std::string CacheKey(const sim::SceneSpec& scene, const std::vector<ViewPose>& views,
                     const perception::OracleParams& oracle) {
  json j;
  j["scene"] = nav::io::ToJson(scene);
  j["oracle"] = nav::io::ToJson(oracle);
  j["camera"] = nav::io::ToJson(sim::RoverModel{}.camera);
  for (const auto& v : views)
    j["views"].push_back(
        {v.pose.x_m, v.pose.y_m, v.pose.yaw_rad, v.pitch_offset_deg, v.height_offset_m});
  perception::Sha256 h;
  h.Update(j.dump());
  return h.FinishHex().substr(0, 24);
}

// the views of one scene: from the cache directory when it holds them, else rendered (and
// stored there when a cache is given)
std::vector<RenderedView> ViewsOf(const sim::SceneSpec& scene, const std::vector<ViewPose>& views,
                                  const perception::OracleParams& oracle,
                                  const std::function<sim::TerrainModel()>& make_terrain,
                                  const std::string& cache_dir) {
  fs::path dir;
  if (!cache_dir.empty()) {
    dir = fs::path(cache_dir) / (scene.name + "-" + CacheKey(scene, views, oracle));
    if (fs::exists(dir / "labels.json")) {
      const json labels = json::parse(ReadTextFile((dir / "labels.json").string()));
      std::vector<RenderedView> out;
      for (const auto& l : labels) {
        RenderedView r;
        r.view.pose = {l["x_m"].get<double>(), l["y_m"].get<double>(), l["yaw_rad"].get<double>()};
        r.view.pitch_offset_deg = l["pitch_offset_deg"].get<double>();
        r.view.height_offset_m = l["height_offset_m"].get<double>();
        r.label = l["label"].get<int>();
        r.rock_complexity = l["rock_complexity"].get<double>();
        r.slope_complexity = l["slope_complexity"].get<double>();
        r.image = ReadImage((dir / l["image"].get<std::string>()).string());
        out.push_back(std::move(r));
      }
      return out;
    }
  }
  const sim::TerrainModel terrain = make_terrain();
  std::vector<RenderedView> out = RenderViews(terrain, views, oracle);
  if (!cache_dir.empty()) {
    StagedDirectory staged(dir);
    json labels = json::array();
    for (std::size_t i = 0; i < out.size(); ++i) {
      const std::string name = "view-" + std::to_string(i) + ".png";
      WriteImage((staged.path() / name).string(), out[i].image);
      const auto& r = out[i];
      labels.push_back({{"image", name},
                        {"x_m", r.view.pose.x_m},
                        {"y_m", r.view.pose.y_m},
                        {"yaw_rad", r.view.pose.yaw_rad},
                        {"pitch_offset_deg", r.view.pitch_offset_deg},
                        {"height_offset_m", r.view.height_offset_m},
                        {"label", r.label},
                        {"rock_complexity", r.rock_complexity},
                        {"slope_complexity", r.slope_complexity}});
    }
    WriteFileAtomic((staged.path() / "labels.json").string(), labels.dump(1) + "\n");
    staged.Commit();
  }
  return out;
}

std::vector<LabelledImage> Labelled(const std::vector<RenderedView>& views,
                                    const std::string& scene, const std::string& group,
                                    const std::string& kind, int scene_index) {
  std::vector<LabelledImage> out;
  for (const auto& r : views) {
    LabelledImage li;
    li.scene = scene;
    li.group = group;
    li.kind = kind;
    li.scene_index = scene_index;
    li.x = r.view.pose.x_m, li.y = r.view.pose.y_m, li.yaw = r.view.pose.yaw_rad;
    perception::RgbImage rgb;
    rgb.width = r.image.width;
    rgb.height = r.image.height;
    rgb.data = r.image.data;
    li.sample.features = perception::ExtractImageFeatures(rgb);
    li.sample.label = r.label;
    li.sample.rock_complexity = static_cast<float>(r.rock_complexity);
    li.sample.slope_complexity = static_cast<float>(r.slope_complexity);
    out.push_back(std::move(li));
  }
  return out;
}

// the labelled images of `group_scenes` group scenes and then `transition_scenes` transition
// scenes, the first with seed seed0
std::vector<LabelledImage> GeneratedSet(const TrainingSpec& spec, std::uint64_t seed0,
                                        int group_scenes, int transition_scenes, const char* what,
                                        const std::string& cache_dir) {
  std::vector<LabelledImage> all;
  const bool tty = ::isatty(STDOUT_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  const int scenes = group_scenes + transition_scenes;
  for (int k = 0; k < scenes; ++k) {
    const TrainingScene ts = TrainingSceneAt(spec, seed0, k, group_scenes);
    const auto views = ViewsOf(
        ts.scene, ts.views, spec.oracle, [&] { return sim::GenerateTerrain(ts.scene); }, cache_dir);
    const char* kind = k < group_scenes ? "one-class" : "transition";
    for (auto& i : Labelled(views, ts.scene.name, ts.group, kind, k)) all.push_back(std::move(i));
    if (tty) {
      const double el =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("\r%s: scene %d/%d (%s), %zu images, %.0f s", what, k + 1, scenes,
                  ts.group.c_str(), all.size(), el);
      std::fflush(stdout);
    }
  }
  if (tty) std::printf("\n");
  return all;
}

TrainingSpec LoadSpec(const std::string& path) {
  const std::string file =
      path.empty() ? (AssetsDir() / "classifier" / "default.json").string() : path;
  return nav::io::LoadJsonFile<TrainingSpec>(file);
}

// accuracy, confusion and score errors of a model on labelled images
json Evaluate(const perception::ImageClassifier& model, const std::vector<LabelledImage>& set,
              std::string* samples_csv, const std::string& set_name) {
  int confusion[3][3] = {{0}};
  double rock_err = 0, slope_err = 0;
  int right = 0;
  std::map<std::string, std::pair<int, int>> per_group, per_kind;  // right, total
  for (const auto& li : set) {
    const auto a = model.ClassifyFeatures(li.sample.features);
    const int p = static_cast<int>(a.terrain);
    ++confusion[li.sample.label][p];
    right += p == li.sample.label;
    per_group[li.group].first += p == li.sample.label;
    ++per_group[li.group].second;
    per_kind[li.kind].first += p == li.sample.label;
    ++per_kind[li.kind].second;
    if (samples_csv == nullptr) continue;
    rock_err += std::abs(a.rock_complexity - li.sample.rock_complexity);
    slope_err += std::abs(a.slope_complexity - li.sample.slope_complexity);
    char row[320];
    std::snprintf(row, sizeof(row), "%s,%s,%s,%.2f,%.2f,%.4f,%s,%s,%.3f,%.3f,%.3f,%.3f\n",
                  set_name.c_str(), li.scene.c_str(), li.group.c_str(), li.x, li.y, li.yaw,
                  nav::ToString(static_cast<nav::TerrainClass>(li.sample.label)),
                  nav::ToString(a.terrain), li.sample.rock_complexity, a.rock_complexity,
                  li.sample.slope_complexity, a.slope_complexity);
    *samples_csv += row;
  }
  const int n = static_cast<int>(set.size());
  json j;
  j["images"] = n;
  j["accuracy"] = n > 0 ? static_cast<double>(right) / n : 0.0;
  j["confusion_truth_by_predicted"] = json::array();
  for (auto& r : confusion) j["confusion_truth_by_predicted"].push_back({r[0], r[1], r[2]});
  j["rock_complexity_mae"] = n > 0 ? rock_err / n : 0.0;
  j["slope_complexity_mae"] = n > 0 ? slope_err / n : 0.0;
  for (int c = 0; c < 3; ++c) {
    const int row = confusion[c][0] + confusion[c][1] + confusion[c][2];
    j["accuracy_per_class"][nav::ToString(static_cast<nav::TerrainClass>(c))] =
        row > 0 ? static_cast<double>(confusion[c][c]) / row : 0.0;
  }
  for (const auto& [g, rt] : per_group)
    j["accuracy_per_group"][g] = {{"right", rt.first},
                                  {"images", rt.second},
                                  {"accuracy", static_cast<double>(rt.first) / rt.second}};
  // one-class and transition views apart: a set of mostly one-class views hides how the model
  // reads a view whose foreground and background differ
  for (const auto& [k, rt] : per_kind)
    j["accuracy_per_kind"][k] = {{"right", rt.first},
                                 {"images", rt.second},
                                 {"accuracy", static_cast<double>(rt.first) / rt.second}};
  return j;
}

std::string GroupMarkdown(const json& e) {
  std::ostringstream os;
  os << "| group | images | accuracy |\n|---|---|---|\n";
  for (const auto& [g, v] : e["accuracy_per_group"].items()) {
    char line[160];
    std::snprintf(line, sizeof(line), "| %s | %d | %.1f %% |\n", g.c_str(), v["images"].get<int>(),
                  100.0 * v["accuracy"].get<double>());
    os << line;
  }
  return os.str();
}

// "one-class views 237/240 (98.8 %); transition views 109/120 (90.8 %)", when both kinds are in
std::string KindMarkdown(const json& e) {
  if (!e.contains("accuracy_per_kind") || e["accuracy_per_kind"].size() < 2) return "";
  std::ostringstream os;
  const char* sep = "";
  for (const auto& [k, v] : e["accuracy_per_kind"].items()) {
    char part[160];
    std::snprintf(part, sizeof(part), "%s%s views %d/%d (%.1f %%)", sep, k.c_str(),
                  v["right"].get<int>(), v["images"].get<int>(),
                  100.0 * v["accuracy"].get<double>());
    os << part;
    sep = "; ";
  }
  os << "\n\n";
  return os.str();
}

std::string ConfusionMarkdown(const json& e) {
  std::ostringstream os;
  os << "| truth \\ predicted | flat | rocky | challenging |\n|---|---|---|---|\n";
  const char* names[3] = {"flat", "rocky", "challenging"};
  for (int c = 0; c < 3; ++c) {
    os << "| " << names[c];
    for (int p = 0; p < 3; ++p) os << " | " << e["confusion_truth_by_predicted"][c][p].get<int>();
    os << " |\n";
  }
  return os.str();
}

int Train(const ParsedArgs& a) {
  const TrainingSpec spec = LoadSpec(a.GetOr("--spec", ""));
  const std::string out = a.GetOr("--out", (AssetsDir() / "models" / spec.name).string());
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<LabelledImage> set =
      GeneratedSet(spec, spec.train_seed, spec.train_scenes, spec.train_transition_scenes, "train",
                   a.GetOr("--cache", ""));
  const double render_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<perception::ImageSample> samples, fit_part;
  std::vector<LabelledImage> validation;
  int per_class[3] = {0, 0, 0};
  for (const auto& li : set) {
    samples.push_back(li.sample);
    ++per_class[li.sample.label];
    const bool validates = spec.validation_every > 0 &&
                           li.scene_index % spec.validation_every == spec.validation_every - 1;
    if (validates) {
      validation.push_back(li);
    } else {
      fit_part.push_back(li.sample);
    }
  }
  json meta;
  // model selection: the forests fitted without the validation scenes, scored on them
  const auto t1 = std::chrono::steady_clock::now();
  if (!validation.empty()) {
    perception::ImageTrainParams params = spec.forest;
    if (a.Has("--validate-only")) params.regression_trees = 1;  // only the class is scored
    const perception::ImageClassifier held = perception::ImageClassifier::Train(
        fit_part, params, spec.name, /*variable_importance=*/a.Has("--validate-only"));
    meta["validation"] = Evaluate(held, validation, nullptr, "validation");
    std::printf(
        "validation (%zu images of %d scenes, fitted on %zu): accuracy %.3f\n%s%s%s",
        validation.size(),
        (spec.train_scenes + spec.train_transition_scenes) / spec.validation_every, fit_part.size(),
        meta["validation"]["accuracy"].get<double>(), KindMarkdown(meta["validation"]).c_str(),
        ConfusionMarkdown(meta["validation"]).c_str(), GroupMarkdown(meta["validation"]).c_str());
    if (a.Has("--validate-only")) {
      // the features the class forest leaned on most (feature engineering)
      const std::vector<float> imp = held.ClassVariableImportance();
      std::vector<int> order(imp.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
      std::sort(order.begin(), order.end(), [&](int x, int y) { return imp[x] > imp[y]; });
      std::printf("most important features:");
      for (std::size_t i = 0; i < std::min<std::size_t>(25, order.size()); ++i)
        std::printf(" %d (%.4f)", order[i], imp[order[i]]);
      std::printf("\n");
      return kExitOk;
    }
  }
  const perception::ImageClassifier model =
      perception::ImageClassifier::Train(samples, spec.forest, spec.name);
  const double fit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  const json train_eval = Evaluate(model, set, nullptr, "train");

  meta["spec"] = nav::io::ToJson(spec);
  meta["images"] = samples.size();
  meta["images_per_class"] = {per_class[0], per_class[1], per_class[2]};
  meta["render_and_label_s"] = render_s;
  meta["fit_s"] = fit_s;
  meta["training_set_accuracy"] = train_eval["accuracy"];
  StagedDirectory dir(out);
  model.Save(dir.path().string(), meta.dump());
  WriteFileAtomic((dir.path() / "spec.resolved.json").string(),
                  nav::io::ToJson(spec).dump(2) + "\n");
  dir.Commit();
  std::printf(
      "trained %s on %zu images (flat %d, rocky %d, challenging %d) from %d scenes: "
      "render+label+features %.0f s, fit %.1f s, training-set accuracy %.3f -> %s\n",
      spec.name.c_str(), samples.size(), per_class[0], per_class[1], per_class[2],
      spec.train_scenes + spec.train_transition_scenes, render_s, fit_s,
      train_eval["accuracy"].get<double>(), out.c_str());
  return kExitOk;
}

const char* const kTableIPresets[] = {
    "flat-1",  "flat-2",  "flat-3",        "flat-4",        "rocky-1",       "rocky-2",
    "rocky-3", "rocky-4", "challenging-1", "challenging-2", "challenging-3", "challenging-4"};

int Eval(const ParsedArgs& a) {
  const TrainingSpec spec = LoadSpec(a.GetOr("--spec", ""));
  const std::string model_dir = a.GetOr("--model", DefaultImageModelDir().string());
  const std::string out = a.Require("--out");
  const perception::ImageClassifier model = perception::ImageClassifier::Load(model_dir);
  std::string csv =
      "set,scene,group,x_m,y_m,yaw_rad,truth,predicted,rock_truth,rock_predicted,slope_truth,"
      "slope_predicted\n";
  json report;
  report["model"] = model_dir;
  report["spec"] = nav::io::ToJson(spec);
  const std::string cache = a.GetOr("--cache", "");
  const auto held_out = GeneratedSet(spec, spec.eval_seed, spec.eval_scenes,
                                     spec.eval_transition_scenes, "eval", cache);
  report["held_out"] = Evaluate(model, held_out, &csv, "held_out");
  if (!a.Has("--no-presets")) {
    std::vector<LabelledImage> presets;
    for (const char* name : kTableIPresets) {
      // the presets' survey poses with the nominal camera (scored here, never trained on)
      const sim::TerrainModel terrain = LoadTerrain(name);
      std::vector<ViewPose> views;
      for (const auto& p : terrain.spec.survey_poses) views.push_back(ViewPose{p, 0.0, 0.0});
      const auto rendered = ViewsOf(
          terrain.spec, views, spec.oracle, [&] { return terrain; }, cache);
      for (auto& i : Labelled(rendered, name, name, "preset", -1)) presets.push_back(std::move(i));
    }
    report["table1_presets"] = Evaluate(model, presets, &csv, "table1_presets");
  }
  std::ostringstream md;
  md << "# Image classifier evaluation: " << model.name() << "\n\n";
  for (const char* set : {"held_out", "table1_presets"}) {
    if (!report.contains(set)) continue;
    const json& e = report[set];
    char line[256];
    std::snprintf(line, sizeof(line),
                  "## %s\n\n%d images, accuracy %.1f %%, rock complexity MAE %.3f, slope "
                  "complexity MAE %.3f\n\n",
                  set, e["images"].get<int>(), 100.0 * e["accuracy"].get<double>(),
                  e["rock_complexity_mae"].get<double>(), e["slope_complexity_mae"].get<double>());
    md << line << KindMarkdown(e) << ConfusionMarkdown(e) << "\n" << GroupMarkdown(e) << "\n";
  }
  StagedDirectory dir(out);
  WriteFileAtomic((dir.path() / "eval.json").string(), report.dump(2) + "\n");
  WriteFileAtomic((dir.path() / "samples.csv").string(), csv);
  WriteFileAtomic((dir.path() / "report.md").string(), md.str());
  std::string confusion = "set,truth,flat,rocky,challenging\n";
  for (const char* set : {"held_out", "table1_presets"}) {
    if (!report.contains(set)) continue;
    for (int c = 0; c < 3; ++c) {
      const auto& r = report[set]["confusion_truth_by_predicted"][c];
      confusion += std::string(set) + "," + nav::ToString(static_cast<nav::TerrainClass>(c)) + "," +
                   std::to_string(r[0].get<int>()) + "," + std::to_string(r[1].get<int>()) + "," +
                   std::to_string(r[2].get<int>()) + "\n";
    }
  }
  WriteFileAtomic((dir.path() / "confusion.csv").string(), confusion);
  dir.Commit();
  std::printf("%s", md.str().c_str());
  return kExitOk;
}

}  // namespace

int RunClassifier(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::printf("%s", kUsage);
    return args.empty() ? kExitUsage : kExitOk;
  }
  const std::string verb = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  const ParsedArgs a = ParseArgs(rest, {{"--spec"},
                                        {"--out"},
                                        {"--model"},
                                        {"--cache"},
                                        {"--no-presets", false},
                                        {"--validate-only", false}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
  if (verb == "train") return Train(a);
  if (verb == "eval") return Eval(a);
  throw UsageError("expected 'train' or 'eval', got '" + verb + "'");
}

}  // namespace rover::tools
