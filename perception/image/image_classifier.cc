#include "perception/image/image_classifier.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <sstream>
#include <stdexcept>

#include "nav/validate.h"
#include "perception/image/image_features.h"

namespace rover::perception {

namespace fs = std::filesystem;

struct ImageClassifier::Forests {
  cv::Ptr<cv::ml::RTrees> cls;
  cv::Ptr<cv::ml::RTrees> rock;
  cv::Ptr<cv::ml::RTrees> slope;
};

namespace {

cv::Ptr<cv::ml::RTrees> MakeForest(int trees, int max_depth, int min_samples, int active_vars,
                                   bool importance = false) {
  auto f = cv::ml::RTrees::create();
  f->setMaxDepth(max_depth);
  f->setMinSampleCount(min_samples);
  f->setActiveVarCount(active_vars);
  f->setCalculateVarImportance(importance);
  f->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, trees, 0.0));
  return f;
}

cv::Ptr<cv::ml::RTrees> LoadForest(const fs::path& path, int expected_vars) {
  if (!fs::exists(path)) throw std::runtime_error(path.string() + ": missing");
  cv::Ptr<cv::ml::RTrees> f;
  try {
    f = cv::Algorithm::load<cv::ml::RTrees>(path.string());
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path.string() + ": not a readable OpenCV forest (" + e.msg + ")");
  }
  if (f.empty() || !f->isTrained())
    throw std::runtime_error(path.string() + ": not a trained OpenCV forest");
  if (f->getVarCount() != expected_vars)
    throw std::runtime_error(path.string() + ": has " + std::to_string(f->getVarCount()) +
                             " features, this build computes " + std::to_string(expected_vars));
  return f;
}

void AtomicWrite(const fs::path& path, const std::string& contents) {
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << contents;
    if (!out) throw std::runtime_error(path.string() + ": cannot be written");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(path.string() + ": cannot be written (" + ec.message() + ")");
}

void SaveForest(const cv::Ptr<cv::ml::RTrees>& f, const fs::path& path) {
  // OpenCV picks the format from the name, so the temporary keeps the .yml.gz ending
  const fs::path tmp =
      path.parent_path() / (".tmp-" + std::to_string(::getpid()) + "-" + path.filename().string());
  try {
    f->save(tmp.string());
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path.string() + ": cannot be written (" + e.msg + ")");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(path.string() + ": cannot be written (" + ec.message() + ")");
}

}  // namespace

void ImageTrainParams::Validate() const {
  nav::CheckRange("trees", trees, 1, 2000);
  nav::CheckRange("max_depth", max_depth, 1, 64);
  nav::CheckRange("min_sample_count", min_sample_count, 1, 1000);
  nav::CheckRange("active_var_count", active_var_count, 0, 100000);
  nav::CheckRange("regression_trees", regression_trees, 1, 2000);
  nav::CheckRange("regression_max_depth", regression_max_depth, 1, 64);
  nav::CheckRange("regression_min_sample_count", regression_min_sample_count, 1, 1000);
  nav::CheckRange("regression_active_var_count", regression_active_var_count, 0, 100000);
}

ImageClassifier::ImageClassifier() = default;
ImageClassifier::~ImageClassifier() = default;
ImageClassifier::ImageClassifier(ImageClassifier&&) noexcept = default;
ImageClassifier& ImageClassifier::operator=(ImageClassifier&&) noexcept = default;

ImageClassifier ImageClassifier::Train(const std::vector<ImageSample>& samples,
                                       const ImageTrainParams& params, const std::string& name,
                                       bool variable_importance) {
  params.Validate();
  if (samples.empty()) throw std::invalid_argument("training: no samples");
  if (name.empty()) throw std::invalid_argument("training: the model needs a name");
  const int n = static_cast<int>(samples.size());
  const int d = static_cast<int>(samples[0].features.size());
  // the sample matrix and the three responses
  cv::Mat x(n, d, CV_32F), label(n, 1, CV_32S), rock(n, 1, CV_32F), slope(n, 1, CV_32F);
  std::array<int, 3> per_class{0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const auto& s = samples[i];
    if (static_cast<int>(s.features.size()) != d)
      throw std::invalid_argument("training: sample " + std::to_string(i) + " has " +
                                  std::to_string(s.features.size()) + " features, expected " +
                                  std::to_string(d));
    if (s.label < 0 || s.label > 2)
      throw std::invalid_argument("training: sample " + std::to_string(i) + " has label " +
                                  std::to_string(s.label));
    std::copy(s.features.begin(), s.features.end(), x.ptr<float>(i));
    label.at<int>(i) = s.label;
    rock.at<float>(i) = s.rock_complexity;
    slope.at<float>(i) = s.slope_complexity;
    ++per_class[s.label];
  }
  if (std::count_if(per_class.begin(), per_class.end(), [](int c) { return c > 0; }) < 2)
    throw std::invalid_argument("training: samples of at least two classes are needed");
  // OpenCV's regression forest cannot fit responses that are all zero (it asserts), so say why
  for (const auto& [what, m] : {std::pair<const char*, const cv::Mat*>{"rock_complexity", &rock},
                                {"slope_complexity", &slope}})
    if (cv::countNonZero(*m) == 0)
      throw std::invalid_argument(std::string("training: every sample's ") + what +
                                  " is 0 (no view shows any), so its regression has nothing to "
                                  "fit; give some of the training scenes " +
                                  (what[0] == 'r' ? "rocks" : "relief"));

  ImageClassifier out;
  out.name_ = name;
  out.forests_ = std::make_unique<Forests>();
  const int active = params.active_var_count > 0
                         ? params.active_var_count
                         : std::max(1, static_cast<int>(std::lround(std::sqrt(d))));
  out.forests_->cls = MakeForest(params.trees, params.max_depth, params.min_sample_count, active,
                                 variable_importance);
  out.forests_->cls->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, label));
  const int regression_active = params.regression_active_var_count > 0
                                    ? std::min(params.regression_active_var_count, d)
                                    : std::max(1, d / 3);
  out.forests_->rock = MakeForest(params.regression_trees, params.regression_max_depth,
                                  params.regression_min_sample_count, regression_active);
  out.forests_->rock->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, rock));
  out.forests_->slope = MakeForest(params.regression_trees, params.regression_max_depth,
                                   params.regression_min_sample_count, regression_active);
  out.forests_->slope->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, slope));
  return out;
}

std::vector<float> ImageClassifier::ClassVariableImportance() const {
  if (!forests_) return {};
  cv::Mat m;
  try {
    m = forests_->cls->getVarImportance();
  } catch (const cv::Exception&) {
    return {};  // trained without importance
  }
  if (m.empty()) return {};
  cv::Mat f;
  m.convertTo(f, CV_32F);
  return std::vector<float>(f.begin<float>(), f.end<float>());
}

ImageClassifier ImageClassifier::Load(const std::string& dir) {
  const fs::path root(dir);
  const fs::path meta_path = root / "model.json";
  std::ifstream in(meta_path, std::ios::binary);
  if (!in)
    throw std::runtime_error(meta_path.string() + ": cannot be read (is " + dir +
                             " an image classifier model directory?)");
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(meta_path.string() + ": not valid JSON: " + e.what());
  }
  if (!meta.is_object() || !meta.contains("name") || !meta["name"].is_string() ||
      !meta.contains("feature_version") || !meta.contains("feature_count"))
    throw std::runtime_error(meta_path.string() +
                             ": needs \"name\", \"feature_version\" and \"feature_count\"");
  if (meta["feature_version"] != kImageFeatureVersion)
    throw std::runtime_error(meta_path.string() + ": feature_version " +
                             meta["feature_version"].dump() + ", this build computes " +
                             std::to_string(kImageFeatureVersion) + " (retrain the model)");
  if (meta["feature_count"] != ImageFeatureCount())
    throw std::runtime_error(meta_path.string() + ": feature_count " +
                             meta["feature_count"].dump() + ", this build computes " +
                             std::to_string(ImageFeatureCount()));
  ImageClassifier out;
  out.name_ = meta["name"].get<std::string>();
  out.forests_ = std::make_unique<Forests>();
  out.forests_->cls = LoadForest(root / "class.yml.gz", ImageFeatureCount());
  out.forests_->rock = LoadForest(root / "rock.yml.gz", ImageFeatureCount());
  out.forests_->slope = LoadForest(root / "slope.yml.gz", ImageFeatureCount());
  if (!out.forests_->cls->isClassifier())
    throw std::runtime_error((root / "class.yml.gz").string() + ": not a classification forest");
  return out;
}

void ImageClassifier::Save(const std::string& dir, const std::string& metadata_json) const {
  if (!forests_) throw std::runtime_error(dir + ": no trained model to save");
  const fs::path root(dir);
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec) throw std::runtime_error(dir + ": cannot be created (" + ec.message() + ")");
  SaveForest(forests_->cls, root / "class.yml.gz");
  SaveForest(forests_->rock, root / "rock.yml.gz");
  SaveForest(forests_->slope, root / "slope.yml.gz");
  nlohmann::json meta = {{"name", name_},
                         {"feature_version", kImageFeatureVersion},
                         {"feature_count", ImageFeatureCount()},
                         {"classes", {"flat", "rocky", "challenging"}}};
  try {
    meta["training"] = nlohmann::json::parse(metadata_json);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(std::string("model metadata: not valid JSON: ") + e.what());
  }
  AtomicWrite(root / "model.json", meta.dump(2) + "\n");
}

TerrainAssessment ImageClassifier::ClassifyFeatures(const std::vector<float>& features) const {
  if (!forests_) throw std::logic_error("ImageClassifier: no model loaded");
  if (static_cast<int>(features.size()) != forests_->cls->getVarCount())
    throw std::invalid_argument("image classifier: " + std::to_string(features.size()) +
                                " features, the model takes " +
                                std::to_string(forests_->cls->getVarCount()));
  const cv::Mat x(1, static_cast<int>(features.size()), CV_32F,
                  const_cast<float*>(features.data()));
  TerrainAssessment a;
  // the class by majority vote of the trees, and the share of trees that voted for it
  cv::Mat votes;
  forests_->cls->getVotes(x, votes, 0);
  int best = static_cast<int>(std::lround(forests_->cls->predict(x)));
  best = std::clamp(best, 0, 2);
  double total = 0.0, best_votes = 0.0;
  for (int j = 0; j < votes.cols; ++j) {
    total += votes.at<int>(1, j);
    if (votes.at<int>(0, j) == best) best_votes = votes.at<int>(1, j);
  }
  a.terrain = static_cast<nav::TerrainClass>(best);
  a.rock_complexity = std::clamp<double>(forests_->rock->predict(x), 0.0, 1.0);
  a.slope_complexity = std::clamp<double>(forests_->slope->predict(x), 0.0, 1.0);
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%.0f%% of %d trees voted %s",
                total > 0 ? 100.0 * best_votes / total : 0.0, static_cast<int>(total),
                nav::ToString(a.terrain));
  a.rationale = buf;
  a.source = source();
  return a;
}

ClassifierResult ImageClassifier::Classify(const RgbImage& image) const {
  if (!image.valid())
    return ClassifierError{ClassifierStatus::kNoData, "not a valid RGB image: " + image.Describe()};
  if (image.width < kMinImageSide || image.height < kMinImageSide)
    return ClassifierError{
        ClassifierStatus::kNoData,
        "image " + image.Describe() + " is smaller than " + std::to_string(kMinImageSide) + " px"};
  return ClassifyFeatures(ExtractImageFeatures(image));
}

}  // namespace rover::perception
