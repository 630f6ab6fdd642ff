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
// per region: grey mean, std; chroma r, g; gradient mean, std; strong edge fractions ×2;
// laplacian mean; dark fraction ×2; orientation histogram; LBP histogram
constexpr int kPerRegion = 2 + 2 + 2 + 2 + 1 + 2 + kOrientationBins + kLbpBins;
constexpr int kProfileRows = 24;
// global: row profile of grey mean and of gradient mean, and four global statistics
constexpr int kGlobal = 2 * kProfileRows + 4;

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

// centre crop to 4:3, shrink to the feature size (area averaging)
cv::Mat Normalise(const RgbImage& image) {
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
  int w = image.width, h = image.height;
  if (w * 3 > h * 4) {
    w = h * 4 / 3;
  } else {
    h = w * 3 / 4;
  }
  const cv::Rect crop((image.width - w) / 2, (image.height - h) / 2, w, h);
  cv::Mat out;
  cv::resize(rgb(crop), out, cv::Size(kFeatureWidth, kFeatureHeight), 0, 0,
             w >= kFeatureWidth ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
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

  // the normalised image, its grey levels, gradients and laplacian
  const cv::Mat rgb = Normalise(image);
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  cv::Mat grey_f;
  grey.convertTo(grey_f, CV_32F, 1.0 / 255.0);
  cv::Mat gx, gy, lap;
  cv::Sobel(grey_f, gx, CV_32F, 1, 0, 3);
  cv::Sobel(grey_f, gy, CV_32F, 0, 1, 3);
  cv::Laplacian(grey_f, lap, CV_32F, 1);
  const int W = kFeatureWidth, H = kFeatureHeight;

  std::vector<float> f;
  f.reserve(ImageFeatureCount());
  const float global_mean = static_cast<float>(cv::mean(grey_f)[0]);

  // per-region statistics
  for (int r = 0; r < kFeatureRows; ++r) {
    for (int c = 0; c < kFeatureCols; ++c) {
      const int x0 = c * W / kFeatureCols, x1 = (c + 1) * W / kFeatureCols;
      const int y0 = r * H / kFeatureRows, y1 = (r + 1) * H / kFeatureRows;
      double sum = 0, sum2 = 0, cr = 0, cg = 0, gsum = 0, gsum2 = 0, lsum = 0;
      int strong1 = 0, strong2 = 0, n = 0;
      std::array<double, kOrientationBins> orient{};
      std::array<int, kLbpBins> lbp{};
      for (int y = y0; y < y1; ++y) {
        const auto* g = grey_f.ptr<float>(y);
        const auto* px = rgb.ptr<cv::Vec3b>(y);
        const auto* dx = gx.ptr<float>(y);
        const auto* dy = gy.ptr<float>(y);
        const auto* lp = lap.ptr<float>(y);
        for (int x = x0; x < x1; ++x) {
          const double v = g[x];
          sum += v;
          sum2 += v * v;
          const double total = px[x][0] + px[x][1] + px[x][2] + 1e-6;
          cr += px[x][0] / total;
          cg += px[x][1] / total;
          const double m = std::sqrt(double(dx[x]) * dx[x] + double(dy[x]) * dy[x]);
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
      // LBP (P = 8, R = 1) over the region's inner pixels
      int nl = 0;
      for (int y = std::max(1, y0); y < std::min(H - 1, y1); ++y) {
        const std::uint8_t* up = grey.ptr<std::uint8_t>(y - 1);
        const std::uint8_t* mid = grey.ptr<std::uint8_t>(y);
        const std::uint8_t* dn = grey.ptr<std::uint8_t>(y + 1);
        for (int x = std::max(1, x0); x < std::min(W - 1, x1); ++x) {
          const int ctr = mid[x];
          const int code = (up[x - 1] >= ctr) | ((up[x] >= ctr) << 1) | ((up[x + 1] >= ctr) << 2) |
                           ((mid[x + 1] >= ctr) << 3) | ((dn[x + 1] >= ctr) << 4) |
                           ((dn[x] >= ctr) << 5) | ((dn[x - 1] >= ctr) << 6) |
                           ((mid[x - 1] >= ctr) << 7);
          ++lbp[kLbp[code]];
          ++nl;
        }
      }
      const double gmean = gsum / n;
      f.push_back(static_cast<float>(mean));
      f.push_back(static_cast<float>(std::sqrt(var)));
      f.push_back(static_cast<float>(cr / n));
      f.push_back(static_cast<float>(cg / n));
      f.push_back(static_cast<float>(gmean));
      f.push_back(static_cast<float>(std::sqrt(std::max(0.0, gsum2 / n - gmean * gmean))));
      f.push_back(static_cast<float>(strong1) / n);
      f.push_back(static_cast<float>(strong2) / n);
      f.push_back(static_cast<float>(lsum / n));
      f.push_back(static_cast<float>(dark1) / n);
      f.push_back(static_cast<float>(dark2) / n);
      const double osum = orient[0] + orient[1] + orient[2] + orient[3] + 1e-9;
      for (double o : orient) f.push_back(static_cast<float>(o / osum));
      for (int b : lbp) f.push_back(nl > 0 ? static_cast<float>(b) / nl : 0.0f);
    }
  }

  // global: the brightness and gradient row profiles (relief shading, horizon shape)
  cv::Mat grad_mag;
  cv::magnitude(gx, gy, grad_mag);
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
  // global: mean, contrast, column-to-column brightness spread (tilted horizons, hillsides)
  cv::Scalar m, s;
  cv::meanStdDev(grey_f, m, s);
  cv::Mat col_grey;
  cv::reduce(grey_f, col_grey, 0, cv::REDUCE_AVG);
  cv::Scalar cm, cs;
  cv::meanStdDev(col_grey, cm, cs);
  f.push_back(global_mean);
  f.push_back(static_cast<float>(s[0]));
  f.push_back(static_cast<float>(cs[0]));
  f.push_back(static_cast<float>(cv::mean(grad_mag)[0]));
  return f;
}

}  // namespace rover::perception
