#include "perception/image/image_features.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace rover::perception {

namespace {

constexpr int kLbpBins = 10;  // riu2 with P = 8: 9 uniform codes + 1 non-uniform
constexpr int kOrientationBins = 4;
// difference-of-Gaussian bands σ 1–2 and 2–4 px on the feature image, and σ 1–2, 2–4, 4–8 px on
// its quarter-size copy (σ 4–32 px at full size: ground relief a few metres across, near by)
constexpr int kFineBands = 2;
constexpr int kCoarseBands = 3;
constexpr int kBandScales = kFineBands + kCoarseBands;
// per region: brightness mean, std; gradient mean, std, median; strong edge fractions ×2;
// laplacian mean; dark fractions ×2; orientation histogram; band interquartile ranges; LBP
// histograms at radius 1 (full size) and at radius 2 (half size)
constexpr int kPerRegion = 2 + 3 + 2 + 1 + 2 + kOrientationBins + kBandScales + 2 * kLbpBins;
constexpr int kProfileRows = 24;
constexpr int kColumnBands = 8;
constexpr int kColumnProfileRows = 12;
// global: row profiles of brightness and gradient, per column band profiles of brightness and
// gradient (horizon shape, hillside shading), four global statistics
constexpr int kGlobal = 2 * kProfileRows + 2 * kColumnBands * kColumnProfileRows + 4;

// riu2 label of an 8-bit LBP code: number of set bits when uniform (≤ 2 transitions), else 9
std::array<std::uint8_t, 256> MakeLbpTable() {
  std::array<std::uint8_t, 256> table{};
  for (int code = 0; code < 256; ++code) {
    int transitions = 0;
    for (int b = 0; b < 8; ++b) transitions += ((code >> b) & 1) != ((code >> ((b + 1) % 8)) & 1);
    int ones = 0;
    for (int b = 0; b < 8; ++b) ones += (code >> b) & 1;
    table[code] = static_cast<std::uint8_t>(transitions <= 2 ? ones : 9);
  }
  return table;
}

// centre crop to 4:3, shrink to the feature size (area averaging), luminance only: the renders
// are colour, a Navcam frame is grey, and the class must not hang on the hue of the regolith
cv::Mat NormalisedGrey(const RgbImage& image) {
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
  int w = image.width, h = image.height;
  if (w * 3 > h * 4) {
    w = h * 4 / 3;
  } else {
    h = w * 3 / 4;
  }
  const cv::Rect crop((image.width - w) / 2, (image.height - h) / 2, w, h);
  cv::Mat grey_full, out;
  cv::cvtColor(rgb(crop), grey_full, cv::COLOR_RGB2GRAY);
  cv::resize(grey_full, out, cv::Size(kFeatureWidth, kFeatureHeight), 0, 0,
             w >= kFeatureWidth ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

// the LBP riu2 histogram of a region of an 8-bit image, normalised; `step` is the neighbour
// distance in pixels
void LbpHistogram(const cv::Mat& grey, const cv::Rect& region, int step,
                  const std::array<std::uint8_t, 256>& table, std::vector<float>* f) {
  std::array<int, kLbpBins> lbp{};
  int n = 0;
  const int s = step;
  for (int y = std::max(s, region.y); y < std::min(grey.rows - s, region.y + region.height); ++y) {
    const std::uint8_t* up = grey.ptr<std::uint8_t>(y - s);
    const std::uint8_t* mid = grey.ptr<std::uint8_t>(y);
    const std::uint8_t* dn = grey.ptr<std::uint8_t>(y + s);
    for (int x = std::max(s, region.x); x < std::min(grey.cols - s, region.x + region.width); ++x) {
      const int ctr = mid[x];
      const int code = (up[x - s] >= ctr) | ((up[x] >= ctr) << 1) | ((up[x + s] >= ctr) << 2) |
                       ((mid[x + s] >= ctr) << 3) | ((dn[x + s] >= ctr) << 4) |
                       ((dn[x] >= ctr) << 5) | ((dn[x - s] >= ctr) << 6) |
                       ((mid[x - s] >= ctr) << 7);
      ++lbp[table[code]];
      ++n;
    }
  }
  for (int b : lbp) f->push_back(n > 0 ? static_cast<float>(b) / n : 0.0f);
}

// the interquartile range of a region of a float image: the spread of the typical pixel, which
// rocks (a minority of the ground) barely move
float InterquartileRange(const cv::Mat& m, const cv::Rect& region, std::vector<float>* scratch) {
  scratch->clear();
  for (int y = region.y; y < region.y + region.height; ++y) {
    const float* p = m.ptr<float>(y);
    scratch->insert(scratch->end(), p + region.x, p + region.x + region.width);
  }
  if (scratch->empty()) return 0.0f;
  const std::size_t q1 = scratch->size() / 4, q3 = 3 * scratch->size() / 4;
  std::nth_element(scratch->begin(), scratch->begin() + q1, scratch->end());
  const float a = (*scratch)[q1];
  std::nth_element(scratch->begin(), scratch->begin() + q3, scratch->end());
  return (*scratch)[q3] - a;
}

}  // namespace

int ImageFeatureCount() { return kFeatureRows * kFeatureCols * kPerRegion + kGlobal; }

std::vector<float> ExtractImageFeatures(const RgbImage& image) {
  if (!image.valid())
    throw std::invalid_argument("image: not a valid RGB image: " + image.Describe());
  if (image.width < kMinImageSide || image.height < kMinImageSide)
    throw std::invalid_argument("image: " + image.Describe() + " is smaller than " +
                                std::to_string(kMinImageSide) + " px on a side");
  static const std::array<std::uint8_t, 256> kLbp = MakeLbpTable();
  const int W = kFeatureWidth, H = kFeatureHeight;

  // the normalised grey image; brightness in units of the median of the lower half (the near
  // ground), so that exposure and a contrast stretch do not decide the class
  const cv::Mat grey = NormalisedGrey(image);
  cv::Mat grey_f;
  grey.convertTo(grey_f, CV_32F, 1.0 / 255.0);
  {
    std::vector<float> lower(grey_f.ptr<float>(H / 2), grey_f.ptr<float>(H / 2) + (H - H / 2) * W);
    std::nth_element(lower.begin(), lower.begin() + lower.size() / 2, lower.end());
    const float median = std::max(lower[lower.size() / 2], 1.0f / 255.0f);
    grey_f *= 0.5f / median;
  }
  cv::Mat gx, gy, lap, grad_mag;
  cv::Sobel(grey_f, gx, CV_32F, 1, 0, 3);
  cv::Sobel(grey_f, gy, CV_32F, 0, 1, 3);
  cv::Laplacian(grey_f, lap, CV_32F, 1);
  cv::magnitude(gx, gy, grad_mag);
  // difference-of-Gaussian bands: ground relief shading from fine to coarse scales
  std::array<cv::Mat, kFineBands + 1> blur;
  for (int k = 0; k <= kFineBands; ++k)
    cv::GaussianBlur(grey_f, blur[k], cv::Size(0, 0), static_cast<double>(1 << k));
  std::array<cv::Mat, kFineBands> band;
  for (int k = 0; k < kFineBands; ++k) band[k] = blur[k] - blur[k + 1];
  cv::Mat quarter;
  cv::resize(grey_f, quarter, cv::Size(W / 4, H / 4), 0, 0, cv::INTER_AREA);
  std::array<cv::Mat, kCoarseBands + 1> qblur;
  for (int k = 0; k <= kCoarseBands; ++k)
    cv::GaussianBlur(quarter, qblur[k], cv::Size(0, 0), static_cast<double>(1 << k));
  std::array<cv::Mat, kCoarseBands> qband;
  for (int k = 0; k < kCoarseBands; ++k) qband[k] = qblur[k] - qblur[k + 1];
  // the half-size image for the coarse LBP
  cv::Mat half;
  cv::resize(grey, half, cv::Size(W / 2, H / 2), 0, 0, cv::INTER_AREA);

  std::vector<float> f;
  f.reserve(ImageFeatureCount());
  std::vector<float> scratch;
  scratch.reserve(W * H / (kFeatureRows * kFeatureCols) + W);

  // per-region statistics
  for (int r = 0; r < kFeatureRows; ++r) {
    for (int c = 0; c < kFeatureCols; ++c) {
      const int x0 = c * W / kFeatureCols, x1 = (c + 1) * W / kFeatureCols;
      const int y0 = r * H / kFeatureRows, y1 = (r + 1) * H / kFeatureRows;
      const cv::Rect region(x0, y0, x1 - x0, y1 - y0);
      double sum = 0, sum2 = 0, gsum = 0, gsum2 = 0, lsum = 0;
      int strong1 = 0, strong2 = 0, n = 0;
      std::array<double, kOrientationBins> orient{};
      for (int y = y0; y < y1; ++y) {
        const auto* g = grey_f.ptr<float>(y);
        const auto* dx = gx.ptr<float>(y);
        const auto* dy = gy.ptr<float>(y);
        const auto* lp = lap.ptr<float>(y);
        const auto* gm = grad_mag.ptr<float>(y);
        for (int x = x0; x < x1; ++x) {
          const double v = g[x];
          sum += v;
          sum2 += v * v;
          const double m = gm[x];
          gsum += m;
          gsum2 += m * m;
          strong1 += m > 0.25;
          strong2 += m > 0.6;
          lsum += std::abs(lp[x]);
          // gradient orientation folded to [0, π) in four 45° bins, magnitude-weighted
          // (sign and magnitude comparisons instead of atan2: the same bins, far cheaper)
          float ox = dx[x], oy = dy[x];
          if (oy < 0 || (oy == 0 && ox < 0)) ox = -ox, oy = -oy;
          const int bin = ox > 0 ? (oy < ox ? 0 : 1) : (oy > -ox ? 2 : 3);
          orient[bin] += m;
          ++n;
        }
      }
      const double mean = sum / n;
      const double var = std::max(0.0, sum2 / n - mean * mean);
      // dark pixels relative to the region mean: shadows of rocks and relief
      int dark1 = 0, dark2 = 0;
      for (int y = y0; y < y1; ++y) {
        const auto* g = grey_f.ptr<float>(y);
        for (int x = x0; x < x1; ++x) {
          dark1 += g[x] < 0.75 * mean;
          dark2 += g[x] < 0.5 * mean;
        }
      }
      // the median gradient: the texture of the ground between the rocks
      scratch.clear();
      for (int y = y0; y < y1; ++y) {
        const float* p = grad_mag.ptr<float>(y);
        scratch.insert(scratch.end(), p + x0, p + x1);
      }
      std::nth_element(scratch.begin(), scratch.begin() + scratch.size() / 2, scratch.end());
      const float grad_median = scratch[scratch.size() / 2];
      const double gmean = gsum / n;
      f.push_back(static_cast<float>(mean));
      f.push_back(static_cast<float>(std::sqrt(var)));
      f.push_back(static_cast<float>(gmean));
      f.push_back(static_cast<float>(std::sqrt(std::max(0.0, gsum2 / n - gmean * gmean))));
      f.push_back(grad_median);
      f.push_back(static_cast<float>(strong1) / n);
      f.push_back(static_cast<float>(strong2) / n);
      f.push_back(static_cast<float>(lsum / n));
      f.push_back(static_cast<float>(dark1) / n);
      f.push_back(static_cast<float>(dark2) / n);
      const double osum = orient[0] + orient[1] + orient[2] + orient[3] + 1e-9;
      for (double o : orient) f.push_back(static_cast<float>(o / osum));
      for (int k = 0; k < kFineBands; ++k)
        f.push_back(InterquartileRange(band[k], region, &scratch));
      const cv::Rect qregion(x0 / 4, y0 / 4, x1 / 4 - x0 / 4, y1 / 4 - y0 / 4);
      for (int k = 0; k < kCoarseBands; ++k)
        f.push_back(InterquartileRange(qband[k], qregion, &scratch));
      LbpHistogram(grey, region, 1, kLbp, &f);
      LbpHistogram(half, cv::Rect(x0 / 2, y0 / 2, (x1 - x0) / 2, (y1 - y0) / 2), 1, kLbp, &f);
    }
  }

  // global: the brightness and gradient row profiles (relief shading, horizon shape)
  cv::Mat row_grey, row_grad;
  cv::reduce(grey_f, row_grey, 1, cv::REDUCE_AVG);
  cv::reduce(grad_mag, row_grad, 1, cv::REDUCE_AVG);
  for (int k = 0; k < kProfileRows; ++k) {
    double a = 0, b = 0;
    const int y0 = k * H / kProfileRows, y1 = (k + 1) * H / kProfileRows;
    for (int y = y0; y < y1; ++y) {
      a += row_grey.at<float>(y);
      b += row_grad.at<float>(y);
    }
    f.push_back(static_cast<float>(a / (y1 - y0)));
    f.push_back(static_cast<float>(b / (y1 - y0)));
  }
  // global: the same profiles per column band (a hill's horizon and its sunlit and shaded flanks
  // differ from band to band; level ground does not)
  cv::Mat cell_grey, cell_grad;
  cv::resize(grey_f, cell_grey, cv::Size(kColumnBands, kColumnProfileRows), 0, 0, cv::INTER_AREA);
  cv::resize(grad_mag, cell_grad, cv::Size(kColumnBands, kColumnProfileRows), 0, 0, cv::INTER_AREA);
  for (int b = 0; b < kColumnBands; ++b)
    for (int k = 0; k < kColumnProfileRows; ++k) {
      f.push_back(cell_grey.at<float>(k, b));
      f.push_back(cell_grad.at<float>(k, b));
    }
  // global: mean, contrast, column-to-column brightness spread (tilted horizons, hillsides)
  cv::Scalar m, s;
  cv::meanStdDev(grey_f, m, s);
  cv::Mat col_grey;
  cv::reduce(grey_f, col_grey, 0, cv::REDUCE_AVG);
  cv::Scalar cm, cs;
  cv::meanStdDev(col_grey, cm, cs);
  f.push_back(static_cast<float>(m[0]));
  f.push_back(static_cast<float>(s[0]));
  f.push_back(static_cast<float>(cs[0]));
  f.push_back(static_cast<float>(cv::mean(grad_mag)[0]));
  return f;
}

}  // namespace rover::perception
