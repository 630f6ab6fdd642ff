#include "perception/image/image_features.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "nav/demand.h"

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
// GroundStats: horizon row and roughness; per band rock fraction, blob density and size, shadow
// density, shading patch fraction, and the shading std and anisotropy per scale
constexpr int kGroundFeatures = 2 + kGroundBands * (5 + 2 * kShadingScales) + 3;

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

// the grey image of the feature size (8-bit) and in float, brightness in units of twice the
// median of the lower half (the near ground), so that exposure and a contrast stretch do not
// decide the class; and its Sobel gradient magnitude
struct Normalised {
  cv::Mat grey;      // CV_8U
  cv::Mat grey_f;    // CV_32F, lower-half median 0.5
  cv::Mat gx, gy;    // CV_32F Sobel derivatives of grey_f
  cv::Mat grad_mag;  // CV_32F
};

void CheckImage(const RgbImage& image) {
  if (!image.valid())
    throw std::invalid_argument("image: not a valid RGB image: " + image.Describe());
  if (image.width < kMinImageSide || image.height < kMinImageSide)
    throw std::invalid_argument("image: " + image.Describe() + " is smaller than " +
                                std::to_string(kMinImageSide) + " px on a side");
}

Normalised Normalise(const RgbImage& image) {
  const int W = kFeatureWidth, H = kFeatureHeight;
  Normalised n;
  n.grey = NormalisedGrey(image);
  n.grey.convertTo(n.grey_f, CV_32F, 1.0 / 255.0);
  std::vector<float> lower(n.grey_f.ptr<float>(H / 2),
                           n.grey_f.ptr<float>(H / 2) + (H - H / 2) * W);
  std::nth_element(lower.begin(), lower.begin() + lower.size() / 2, lower.end());
  const float median = std::max(lower[lower.size() / 2], 1.0f / 255.0f);
  n.grey_f *= 0.5f / median;
  cv::Sobel(n.grey_f, n.gx, CV_32F, 1, 0, 3);
  cv::Sobel(n.grey_f, n.gy, CV_32F, 0, 1, 3);
  cv::magnitude(n.gx, n.gy, n.grad_mag);
  return n;
}

// the horizon: per strip of columns, the first row from the top whose mean horizontal gradient
// (over four rows) exceeds a quarter of the lower quartile on the strip's near ground (the bare
// ground between the rocks). The sky and the hazy
// far ground are smooth along the rows (the sky's brightness changes only with elevation, and its
// 8-bit steps are whole rows), the ground's texture and rocks are not. 0 when the ground fills
// the frame.
constexpr int kHorizonStrips = 16;
std::array<int, kHorizonStrips> HorizonRows(const cv::Mat& gx) {
  const int H = gx.rows;
  cv::Mat strips;
  cv::resize(cv::abs(gx), strips, cv::Size(kHorizonStrips, H), 0, 0, cv::INTER_AREA);
  std::array<int, kHorizonStrips> rows{};
  std::vector<float> col(H), lower;
  for (int s = 0; s < kHorizonStrips; ++s) {
    for (int y = 0; y < H; ++y) col[y] = strips.at<float>(y, s);
    lower.assign(col.begin() + H / 2, col.end());
    std::nth_element(lower.begin(), lower.begin() + lower.size() / 4, lower.end());
    const float threshold = 0.25f * lower[lower.size() / 4];
    int row = 0;
    for (int y = 0; y + 4 <= H; ++y) {
      const float m = 0.25f * (col[y] + col[y + 1] + col[y + 2] + col[y + 3]);
      if (m > threshold) {
        row = y;
        break;
      }
    }
    rows[s] = std::min(row, static_cast<int>(0.6 * H));
  }
  return rows;
}

// ground band edges as fractions of the rows between the horizon and the bottom edge
constexpr std::array<double, kGroundBands + 1> kBandEdges{0.0, 0.12, 0.3, 0.6, 1.0};

// the band of row y below horizon row h0, or −1 above the horizon
int BandOf(int y, int h0, int H) {
  if (y < h0) return -1;
  const double t = static_cast<double>(y - h0) / std::max(1, H - h0);
  for (int b = 0; b < kGroundBands; ++b)
    if (t < kBandEdges[b + 1]) return b;
  return kGroundBands - 1;
}

// a Gaussian blur of standard deviation σ px, approximated above σ = 1 by two box filters of
// the same variance (a cost independent of σ)
void SmoothLike(const cv::Mat& src, double sigma, cv::Mat* out) {
  if (sigma <= 1.0) {
    cv::GaussianBlur(src, *out, cv::Size(0, 0), sigma);
    return;
  }
  // two passes of a box of odd width w have variance 2 (w² − 1) / 12
  const int w =
      std::max(3, static_cast<int>(std::lround(std::sqrt(6.0 * sigma * sigma + 1.0))) | 1);
  cv::Mat tmp;
  cv::blur(src, tmp, cv::Size(w, w));
  cv::blur(tmp, *out, cv::Size(w, w));
}

// the relief statistics of GroundStats on the normalised image
GroundStats GroundStatsOf(const Normalised& n) {
  const int W = kFeatureWidth, H = kFeatureHeight;
  GroundStats gs;
  // horizon row and its roughness about a straight line across the strips
  const std::array<int, kHorizonStrips> rows = HorizonRows(n.gx);
  std::array<int, kHorizonStrips> sorted = rows;
  std::nth_element(sorted.begin(), sorted.begin() + kHorizonStrips / 2, sorted.end());
  const int h0 = sorted[kHorizonStrips / 2];
  gs.horizon_fraction = static_cast<double>(h0) / H;
  // jaggedness: the median |second difference| of the strips' horizon rows (a tilted horizon has
  // none, and one strip misled by a rock moves only three of the differences)
  {
    std::array<double, kHorizonStrips - 2> d2{};
    for (int s = 1; s + 1 < kHorizonStrips; ++s)
      d2[s - 1] = std::abs(rows[s - 1] - 2.0 * rows[s] + rows[s + 1]);
    std::nth_element(d2.begin(), d2.begin() + d2.size() / 2, d2.end());
    gs.horizon_roughness = d2[d2.size() / 2] / H;
  }

  // rock mask: far from the local background (median over 31 px, which rocks smaller than the
  // window do not move) or on a strong edge, grown by a pixel, outlines filled (a near rock's
  // lit face is as bright as the ground); shadow cores: well below the background
  cv::Mat bg;
  cv::medianBlur(n.grey, bg, 31);
  cv::Mat rock(H, W, CV_8U, cv::Scalar(0)), shadow(H, W, CV_8U, cv::Scalar(0));
  for (int y = h0; y < H; ++y) {
    const std::uint8_t* g = n.grey.ptr<std::uint8_t>(y);
    const std::uint8_t* b = bg.ptr<std::uint8_t>(y);
    const float* gm = n.grad_mag.ptr<float>(y);
    std::uint8_t* r = rock.ptr<std::uint8_t>(y);
    std::uint8_t* sh = shadow.ptr<std::uint8_t>(y);
    for (int x = 0; x < W; ++x) {
      const int d = std::abs(static_cast<int>(g[x]) - static_cast<int>(b[x]));
      r[x] = (d > 0.12 * b[x] + 2 || gm[x] > 0.4f) ? 255 : 0;
      sh[x] = g[x] < 0.6 * b[x] ? 255 : 0;
    }
  }
  cv::dilate(rock, rock, cv::Mat::ones(3, 3, CV_8U));
  {
    std::vector<std::vector<cv::Point>> outlines;
    cv::findContours(rock, outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(rock, outlines, -1, cv::Scalar(255), cv::FILLED);
  }
  // the sky-ground boundary itself is no rock
  const int mask_top = h0 > 0 ? std::min(H, h0 + 6) : 0;
  rock.rowRange(0, mask_top).setTo(0);
  shadow.rowRange(0, mask_top).setTo(0);

  // band areas, rock fractions, rock and shadow blobs (assigned to the band of their centroid)
  std::array<double, kGroundBands> band_px{}, rock_px{}, blobs{}, blob_area{}, shadows{};
  for (int y = h0; y < H; ++y) {
    const int b = BandOf(y, h0, H);
    band_px[b] += W;
    rock_px[b] += cv::countNonZero(rock.row(y));
  }
  cv::Mat labels, stats, centroids;
  const int nr = cv::connectedComponentsWithStats(rock, labels, stats, centroids, 8, CV_32S);
  for (int i = 1; i < nr; ++i) {
    const int b = BandOf(static_cast<int>(centroids.at<double>(i, 1)), h0, H);
    if (b < 0) continue;
    blobs[b] += 1;
    blob_area[b] += stats.at<int>(i, cv::CC_STAT_AREA);
  }
  const int ns = cv::connectedComponentsWithStats(shadow, labels, stats, centroids, 8, CV_32S);
  for (int i = 1; i < ns; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) < 2) continue;  // single dark pixels are texture
    const int b = BandOf(static_cast<int>(centroids.at<double>(i, 1)), h0, H);
    if (b >= 0) shadows[b] += 1;
  }
  for (int b = 0; b < kGroundBands; ++b) {
    const double area = std::max(1.0, band_px[b]);
    gs.rock_fraction[b] = rock_px[b] / area;
    gs.blob_density[b] = 1000.0 * blobs[b] / area;
    gs.blob_mean_area_px[b] = blobs[b] > 0 ? blob_area[b] / blobs[b] : 0.0;
    gs.shadow_density[b] = 1000.0 * shadows[b] / area;
  }

  // bare-ground shading by normalised convolution on the half-size image (σ 0.75–12 px there,
  // 1.5–24 px at the feature size), each band-pass relative to the coarser of its two levels
  // the ground mask and the masked brightness, averaged 2 × 2 in one pass
  const int w2 = W / 2, h2 = H / 2;
  const int ground_top = std::min(H, mask_top + 2);
  cv::Mat m_half(h2, w2, CV_32F), im_half(h2, w2, CV_32F);
  for (int y = 0; y < h2; ++y) {
    float* mh = m_half.ptr<float>(y);
    float* ih = im_half.ptr<float>(y);
    for (int x = 0; x < w2; ++x) {
      float m = 0, im = 0;
      for (int dy = 0; dy < 2; ++dy) {
        const int yy = 2 * y + dy;
        if (yy < ground_top) continue;
        const std::uint8_t* r = rock.ptr<std::uint8_t>(yy);
        const float* g = n.grey_f.ptr<float>(yy);
        for (int dx = 0; dx < 2; ++dx)
          if (r[2 * x + dx] == 0) m += 0.25f, im += 0.25f * g[2 * x + dx];
      }
      mh[x] = m;
      ih[x] = im;
    }
  }
  constexpr std::array<double, kShadingScales + 1> kHalfSigma{0.75, 1.5, 3.0, 6.0, 12.0};
  std::array<cv::Mat, kShadingScales + 1> nc, wt;  // smoothed ground brightness, its weight
  cv::Mat a;
  for (int k = 0; k <= kShadingScales; ++k) {
    SmoothLike(im_half, kHalfSigma[k], &a);
    SmoothLike(m_half, kHalfSigma[k], &wt[k]);
    cv::divide(a, cv::max(wt[k], 1e-3), nc[k]);
  }
  for (int k = 0; k < kShadingScales; ++k) {
    const cv::Mat& fine = nc[k];
    const cv::Mat& coarse = nc[k + 1];
    std::array<double, kGroundBands> s1{}, s2{}, cnt{}, adx{}, ady{}, patch{};
    for (int y = 1; y < h2 - 1; ++y) {
      const int b = BandOf(2 * y, h0, H);
      if (b < 0) continue;
      const float* up = fine.ptr<float>(y - 1);
      const float* f = fine.ptr<float>(y);
      const float* dn = fine.ptr<float>(y + 1);
      const float* fw = wt[k].ptr<float>(y);
      const float* c = coarse.ptr<float>(y);
      const float* cw = wt[k + 1].ptr<float>(y);
      const float* m = m_half.ptr<float>(y);
      for (int x = 1; x < w2 - 1; ++x) {
        if (m[x] < 0.99f || fw[x] < 0.3f || cw[x] < 0.3f || c[x] <= 1e-3f) continue;
        const double v = (f[x] - c[x]) / c[x];
        s1[b] += v;
        s2[b] += v * v;
        cnt[b] += 1;
        // central differences of the smoothed ground brightness
        adx[b] += std::abs(f[x + 1] - f[x - 1]);
        ady[b] += std::abs(dn[x] - up[x]);
        patch[b] += std::abs(v) > 0.04;
      }
    }
    for (int b = 0; b < kGroundBands; ++b) {
      if (cnt[b] < 10) continue;
      const double mean = s1[b] / cnt[b];
      gs.shading_std[b][k] = std::sqrt(std::max(0.0, s2[b] / cnt[b] - mean * mean));
      gs.shading_anisotropy[b][k] = ady[b] / std::max(1e-9, adx[b]);
      if (k == 1) gs.shading_patch_fraction[b] = patch[b] / cnt[b];
    }
  }
  // the bare ground on a coarse grid, less its smooth trend
  {
    constexpr int kCx = 16, kCy = 12;
    cv::Mat a, w;
    cv::resize(im_half, a, cv::Size(kCx, kCy), 0, 0, cv::INTER_AREA);
    cv::resize(m_half, w, cv::Size(kCx, kCy), 0, 0, cv::INTER_AREA);
    for (int variant = 0; variant < 3; ++variant) {
      // the near half spans a few cell rows only: a line in the row there
      const std::array<int, 3> kTerms{5, 3, 6};
      const int terms = kTerms[variant];
      std::vector<double> rows_a, vals;
      for (int cy = 0; cy < kCy; ++cy)
        for (int cx = 0; cx < kCx; ++cx) {
          const double top = static_cast<double>(cy) * H / kCy;
          if (top < mask_top || w.at<float>(cy, cx) < 0.5f) continue;
          if (variant == 1 && top < 0.5 * (h0 + H)) continue;
          const double v = a.at<float>(cy, cx) / w.at<float>(cy, cx);
          const double yy = (cy + 0.5) / kCy * 2 - 1, xx = (cx + 0.5) / kCx * 2 - 1;
          const std::array<double, 6> cubic{1, yy, yy * yy, yy * yy * yy, xx, xx * xx};
          const std::array<double, 3> line{1, yy, xx};
          const double* basis = variant == 1 ? line.data() : cubic.data();
          rows_a.insert(rows_a.end(), basis, basis + terms);
          vals.push_back(v);
        }
      const int m = static_cast<int>(vals.size());
      if (m < terms + 4) continue;
      cv::Mat A(m, terms, CV_64F, rows_a.data()), bvec(m, 1, CV_64F, vals.data()), coef;
      cv::solve(A, bvec, coef, cv::DECOMP_SVD);
      const cv::Mat resid = bvec - A * coef;
      double mean = 0;
      for (double v : vals) mean += v;
      mean /= m;
      gs.relief_residual[variant] = cv::norm(resid) / std::sqrt(m) / std::max(1e-3, mean);
    }
  }
  return gs;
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

int ImageFeatureCount() {
  return kFeatureRows * kFeatureCols * kPerRegion + kGlobal + kGroundFeatures;
}

GroundStats ComputeGroundStats(const RgbImage& image) {
  CheckImage(image);
  return GroundStatsOf(Normalise(image));
}

std::vector<float> ExtractImageFeatures(const RgbImage& image) {
  CheckImage(image);
  static const std::array<std::uint8_t, 256> kLbp = MakeLbpTable();
  const int W = kFeatureWidth, H = kFeatureHeight;

  const Normalised norm = Normalise(image);
  const cv::Mat& grey = norm.grey;
  const cv::Mat& grey_f = norm.grey_f;
  const cv::Mat& gx = norm.gx;
  const cv::Mat& gy = norm.gy;
  const cv::Mat& grad_mag = norm.grad_mag;
  cv::Mat lap;
  cv::Laplacian(grey_f, lap, CV_32F, 1);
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
  // global: the rock-masked ground statistics
  const GroundStats gs = GroundStatsOf(norm);
  f.push_back(static_cast<float>(gs.horizon_fraction));
  f.push_back(static_cast<float>(gs.horizon_roughness));
  for (int b = 0; b < kGroundBands; ++b) {
    f.push_back(static_cast<float>(gs.rock_fraction[b]));
    f.push_back(static_cast<float>(gs.blob_density[b]));
    f.push_back(static_cast<float>(gs.blob_mean_area_px[b]));
    f.push_back(static_cast<float>(gs.shadow_density[b]));
    f.push_back(static_cast<float>(gs.shading_patch_fraction[b]));
    for (int k = 0; k < kShadingScales; ++k) {
      f.push_back(static_cast<float>(gs.shading_std[b][k]));
      f.push_back(static_cast<float>(gs.shading_anisotropy[b][k]));
    }
  }
  for (double v : gs.relief_residual) f.push_back(static_cast<float>(v));
  ROVER_DEMAND(static_cast<int>(f.size()) == ImageFeatureCount());
  return f;
}

}  // namespace rover::perception
