#include "perception/image/image_classifier.h"

#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "perception/image/image_features.h"

namespace rover::perception {
namespace {

namespace fs = std::filesystem;

// synthetic "terrain" pictures with the cue of each class: smooth sandy ground (flat), dark
// blobs with shadows (rocky), broad bands of light and shade (challenging relief)
RgbImage Synthetic(int cls, std::uint64_t seed, int w = 640, int h = 480) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> g(static_cast<std::size_t>(w) * h);
  const double base = 0.55 + 0.1 * u(rng);
  const double phase = u(rng) * 6.28;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = base + 0.03 * (u(rng) - 0.5);
      if (cls == 2) v += 0.25 * std::sin(0.03 * x + 0.02 * y + phase) * (y / double(h));
      g[y * w + x] = v;
    }
  if (cls == 1) {
    for (int k = 0; k < 60; ++k) {
      const double cx = u(rng) * w, cy = h * (0.3 + 0.7 * u(rng)), r = 4 + 14 * u(rng);
      for (int y = std::max(0, int(cy - r)); y < std::min(h, int(cy + r)); ++y)
        for (int x = std::max(0, int(cx - r)); x < std::min(w, int(cx + r)); ++x)
          if (std::hypot(x - cx, y - cy) < r) g[y * w + x] = 0.25 + 0.1 * (x > cx);
    }
  }
  RgbImage img;
  img.width = w;
  img.height = h;
  img.data.resize(g.size() * 3);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double v = std::clamp(g[i], 0.0, 1.0) * 255.0;
    img.data[3 * i] = static_cast<std::uint8_t>(v);
    img.data[3 * i + 1] = static_cast<std::uint8_t>(v * 0.7);
    img.data[3 * i + 2] = static_cast<std::uint8_t>(v * 0.5);
  }
  return img;
}

std::vector<ImageSample> Samples(int per_class, std::uint64_t seed0) {
  std::vector<ImageSample> out;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < per_class; ++k) {
      ImageSample s;
      s.features = ExtractImageFeatures(Synthetic(c, seed0 + 100 * c + k, 320, 240));
      s.label = c;
      s.rock_complexity = c == 1 ? 0.7f : 0.05f;
      s.slope_complexity = c == 2 ? 0.8f : 0.1f;
      out.push_back(std::move(s));
    }
  return out;
}

fs::path TempDir(const std::string& name) {
  const auto dir =
      fs::temp_directory_path() / ("rover_image_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

ImageTrainParams SmallForest() {
  ImageTrainParams p;
  p.trees = 30;
  p.regression_trees = 60;
  return p;
}

TEST_CASE("Image features have a fixed length and are deterministic") {
  const RgbImage img = Synthetic(1, 7);
  const auto f = ExtractImageFeatures(img);
  CHECK(static_cast<int>(f.size()) == ImageFeatureCount());
  CHECK(f == ExtractImageFeatures(img));
  for (float v : f) CHECK(std::isfinite(v));
}

TEST_CASE("A square frame is centre-cropped to 4:3 before its features are taken") {
  const RgbImage square = Synthetic(2, 11, 512, 512);
  RgbImage crop;
  crop.width = 512;
  crop.height = 384;
  crop.data.assign(square.data.begin() + 64 * 512 * 3, square.data.begin() + (64 + 384) * 512 * 3);
  const auto a = ExtractImageFeatures(square);
  const auto b = ExtractImageFeatures(crop);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) CHECK(a[i] == doctest::Approx(b[i]).epsilon(1e-6));
}

TEST_CASE("Invalid or tiny images are rejected with the reason") {
  RgbImage bad = Synthetic(0, 1, 64, 64);
  bad.data.pop_back();
  CHECK_THROWS_WITH_AS(ExtractImageFeatures(bad), doctest::Contains("not a valid RGB image"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(ExtractImageFeatures(Synthetic(0, 1, 32, 32)),
                       doctest::Contains("smaller than 64"), std::invalid_argument);
  const ImageClassifier model = ImageClassifier::Train(Samples(4, 1), SmallForest(), "tiny");
  const auto r = model.Classify(Synthetic(0, 1, 32, 32));
  REQUIRE_FALSE(Ok(r));
  CHECK(std::get<ClassifierError>(r).status == ClassifierStatus::kNoData);
}

TEST_CASE("A forest trained on the three synthetic cues classifies held-out pictures") {
  // ~1000 luminance features: two dozen pictures per class for 30 trees to find the cues
  const ImageClassifier model = ImageClassifier::Train(Samples(24, 1000), SmallForest(), "synth");
  int right = 0, total = 0;
  double rock_rocky = 0, rock_other = 0, slope_ch = 0, slope_other = 0;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 6; ++k) {
      const auto r = model.Classify(Synthetic(c, 90000 + 10 * c + k));
      REQUIRE(Ok(r));
      const auto& a = std::get<TerrainAssessment>(r);
      right += static_cast<int>(a.terrain) == c;
      ++total;
      CHECK(a.source == "image:synth");
      (c == 1 ? rock_rocky : rock_other) += a.rock_complexity;
      (c == 2 ? slope_ch : slope_other) += a.slope_complexity;
    }
  CHECK(right >= total - 1);
  // the regressions rank the classes as their labels do (rocky 0.7 vs 0.05, relief 0.8 vs 0.1)
  CHECK(rock_rocky / 6 > rock_other / 12 + 0.2);
  CHECK(slope_ch / 6 > slope_other / 12 + 0.2);
}

TEST_CASE("A saved model loads back and gives the same answers") {
  const auto dir = TempDir("roundtrip");
  const ImageClassifier model = ImageClassifier::Train(Samples(6, 2000), SmallForest(), "rt");
  model.Save(dir.string(), R"({"note": "test"})");
  const ImageClassifier loaded = ImageClassifier::Load(dir.string());
  CHECK(loaded.name() == "rt");
  for (int c = 0; c < 3; ++c) {
    const auto f = ExtractImageFeatures(Synthetic(c, 5000 + c));
    const auto a = model.ClassifyFeatures(f);
    const auto b = loaded.ClassifyFeatures(f);
    CHECK(a.terrain == b.terrain);
    CHECK(a.rock_complexity == doctest::Approx(b.rock_complexity).epsilon(1e-6));
    CHECK(a.slope_complexity == doctest::Approx(b.slope_complexity).epsilon(1e-6));
  }
  fs::remove_all(dir);
}

TEST_CASE("A corrupt, missing or incompatible model file is an error naming the file") {
  const auto dir = TempDir("corrupt");
  CHECK_THROWS_WITH_AS(ImageClassifier::Load(dir.string()), doctest::Contains("model.json"),
                       std::runtime_error);
  ImageClassifier::Train(Samples(4, 3000), SmallForest(), "c").Save(dir.string());
  // a truncated forest
  {
    std::ofstream out(dir / "rock.yml.gz", std::ios::binary | std::ios::trunc);
    out << "\x1f\x8b garbage";
  }
  CHECK_THROWS_WITH_AS(ImageClassifier::Load(dir.string()), doctest::Contains("rock.yml.gz"),
                       std::runtime_error);
  // a model of another feature version
  ImageClassifier::Train(Samples(4, 3000), SmallForest(), "c").Save(dir.string());
  {
    std::ofstream out(dir / "model.json", std::ios::trunc);
    out << R"({"name": "c", "feature_version": 999, "feature_count": 3})";
  }
  CHECK_THROWS_WITH_AS(ImageClassifier::Load(dir.string()), doctest::Contains("feature_version"),
                       std::runtime_error);
  {
    std::ofstream out(dir / "model.json", std::ios::trunc);
    out << "{ not json";
  }
  CHECK_THROWS_WITH_AS(ImageClassifier::Load(dir.string()), doctest::Contains("not valid JSON"),
                       std::runtime_error);
  fs::remove_all(dir);
}

TEST_CASE("Training rejects an empty set, one class only, ragged features and flat responses") {
  CHECK_THROWS_WITH_AS(ImageClassifier::Train({}, SmallForest(), "x"),
                       doctest::Contains("no samples"), std::invalid_argument);
  auto one = Samples(3, 1);
  one.resize(3);  // class 0 only
  CHECK_THROWS_WITH_AS(ImageClassifier::Train(one, SmallForest(), "x"),
                       doctest::Contains("two classes"), std::invalid_argument);
  auto ragged = Samples(3, 1);
  ragged[4].features.pop_back();
  CHECK_THROWS_WITH_AS(ImageClassifier::Train(ragged, SmallForest(), "x"),
                       doctest::Contains("sample 4"), std::invalid_argument);
  // scenes without rocks give every view rock complexity 0: a clear error, not OpenCV's assert
  auto rockless = Samples(3, 1);
  for (auto& s : rockless) s.rock_complexity = 0.0f;
  CHECK_THROWS_WITH_AS(ImageClassifier::Train(rockless, SmallForest(), "x"),
                       doctest::Contains("rock_complexity is 0"), std::invalid_argument);
}

// its speed (at most 20 ms of CPU a call) is measured by `rover bench render`, not here
TEST_CASE("The shipped model loads and gives the same class for the same 640x480 image") {
  const std::string dir = std::string(ROVER_SOURCE_DIR) + "/assets/models/rtrees-v4";
  REQUIRE_MESSAGE(fs::exists(fs::path(dir) / "model.json"), "no shipped model at " << dir);
  const ImageClassifier model = ImageClassifier::Load(dir);
  const RgbImage img = Synthetic(1, 42);
  const auto first = model.Classify(img);
  REQUIRE(Ok(first));
  for (int k = 0; k < 3; ++k) {
    const auto again = model.Classify(img);
    REQUIRE(Ok(again));
    CHECK(std::get<TerrainAssessment>(again).terrain == std::get<TerrainAssessment>(first).terrain);
    CHECK(std::get<TerrainAssessment>(again).source == "image:rtrees-v4");
  }
}

}  // namespace
}  // namespace rover::perception
