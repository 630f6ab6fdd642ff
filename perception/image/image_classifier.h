#pragma once
/// The onboard image classifier (the embedded default when no VLM endpoint is configured): sees
/// only the RGB image and returns the same TerrainAssessment as the VLM (source "image:<name>").
/// A random forest (OpenCV cv::ml::RTrees) classifies ExtractImageFeatures(); two regression
/// forests give the rock and slope complexity. Trained by `rover classifier train` from rendered
/// images labelled by the oracle.
///
/// Model directory (small, committed under assets/models/<name>/):
///   model.json   name, feature version and count, training summary
///   class.yml.gz, rock.yml.gz, slope.yml.gz   the three forests (cv::ml format)
#include <memory>
#include <string>
#include <vector>

#include "perception/image/rgb_image.h"
#include "perception/terrain_assessment.h"

namespace rover::perception {

/// One labelled training example.
struct ImageSample {
  std::vector<float> features;  ///< ExtractImageFeatures()
  int label{0};                 ///< nav::TerrainClass value
  float rock_complexity{0};
  float slope_complexity{0};
};

struct ImageTrainParams {
  int trees{150};                      ///< forest size, 1..2000
  int max_depth{18};                   ///< 1..64
  int min_sample_count{2};             ///< smallest node split, 1..1000
  int active_var_count{0};             ///< features tried per split; 0 = √(feature count)
  int regression_trees{80};            ///< size of each regression forest, 1..2000
  int regression_max_depth{12};        ///< 1..64 (shallower than the class forest: smaller files)
  int regression_min_sample_count{5};  ///< 1..1000
  int regression_active_var_count{0};  ///< features tried per split; 0 = a third of them

  template <class A>
  void Serialize(A* a) {
    a->Visit("trees", &trees);
    a->Visit("max_depth", &max_depth);
    a->Visit("min_sample_count", &min_sample_count);
    a->Visit("active_var_count", &active_var_count);
    a->Visit("regression_trees", &regression_trees);
    a->Visit("regression_max_depth", &regression_max_depth);
    a->Visit("regression_min_sample_count", &regression_min_sample_count);
    a->Visit("regression_active_var_count", &regression_active_var_count);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

class ImageClassifier {
 public:
  ImageClassifier();
  ~ImageClassifier();
  ImageClassifier(ImageClassifier&&) noexcept;
  ImageClassifier& operator=(ImageClassifier&&) noexcept;

  /// Trains the three forests; `variable_importance` also computes the class forest's
  /// permutation importance (for ClassVariableImportance(); it multiplies the fitting time).
  /// @throws std::invalid_argument for an empty set, inconsistent feature lengths or fewer than
  /// two classes present.
  static ImageClassifier Train(const std::vector<ImageSample>& samples,
                               const ImageTrainParams& params, const std::string& name,
                               bool variable_importance = false);

  /// Loads a model directory. @throws std::runtime_error "dir/file: what is wrong" for a missing,
  /// corrupt or incompatible model.
  static ImageClassifier Load(const std::string& dir);
  /// Writes the model directory (files written to temporaries, then renamed). `metadata_json` is
  /// stored in model.json under "training". @throws std::runtime_error naming the file.
  void Save(const std::string& dir, const std::string& metadata_json = "{}") const;

  /// Classifies one image: kNoData for an invalid or too small image.
  ClassifierResult Classify(const RgbImage& image) const;
  /// The same on precomputed features. @pre features.size() == ImageFeatureCount().
  TerrainAssessment ClassifyFeatures(const std::vector<float>& features) const;

  /// The class forest's permutation importance of each feature (empty for a loaded model or one
  /// trained without `variable_importance`).
  std::vector<float> ClassVariableImportance() const;

  const std::string& name() const { return name_; }
  std::string source() const { return "image:" + name_; }

 private:
  struct Forests;
  std::unique_ptr<Forests> forests_;
  std::string name_;
};

}  // namespace rover::perception
