#pragma once
/// Features of a terrain image for the onboard classifier, on luminance only (a grey Navcam frame
/// and a colour render give the same layout and meaning): brightness, gradient, band-pass
/// (difference-of-Gaussian) texture, uniform LBP at two scales and shadow statistics per image
/// region, plus brightness and gradient profiles over rows and over column bands (horizon shape,
/// hillside shading), and GroundStats (rock-masked ground shading in horizon-relative bands, rock
/// and shadow blob counts and sizes). Brightness is in units of the median of the image's lower
/// half (the near ground), so exposure or a contrast stretch do not decide the class.
///
/// The image is centre-cropped to 4:3 and shrunk to 320 × 240 first, so that any camera (the
/// rover's 640 × 480 renders, a 1024 × 1024 Navcam frame) gives the same feature layout. Regions:
/// a grid of kFeatureRows × kFeatureCols cells; the rows follow the perspective (the bottom rows
/// are the near ground, the top rows the far ground and the sky).
///
/// LBP: Ojala, Pietikäinen & Mäenpää, "Multiresolution gray-scale and rotation invariant texture
/// classification with local binary patterns", IEEE TPAMI 24(7), 2002 (riu2, P = 8, R = 1).
#include <array>
#include <vector>

#include "perception/image/rgb_image.h"

namespace rover::perception {

inline constexpr int kFeatureRows = 6;
inline constexpr int kFeatureCols = 3;
inline constexpr int kFeatureWidth = 320;
inline constexpr int kFeatureHeight = 240;
/// Smallest image the features accept (each side).
inline constexpr int kMinImageSide = 64;

/// Bands of ground below the horizon for GroundStats, by the fraction of the image height between
/// the horizon and the bottom edge: [0, 0.12), [0.12, 0.3), [0.3, 0.6), [0.6, 1]. Perspective puts
/// ground at distance ∝ 1 / (row − horizon), so these are roughly geometric bands of distance,
/// far to near.
inline constexpr int kGroundBands = 4;
/// Difference-of-Gaussian scales of the rock-free ground shading: σ 1.5–3, 3–6, 6–12, 12–24 px on
/// the 320 × 240 feature image.
inline constexpr int kShadingScales = 4;

/// Statistics of the ground in view that separate relief from rocks: rocks (pixels far from the
/// local background brightness or on strong edges, grown by a pixel) are masked out, and the
/// shading of the bare ground between them is measured at several scales by normalised
/// convolution (Knutsson & Westin, "Normalized and differential convolution", CVPR 1993), so that
/// hummocky ground shows up whether or not rocks lie on it. Brightness is in units of twice the
/// median of the lower half of the image, as in ExtractImageFeatures.
struct GroundStats {
  double horizon_fraction{0};   ///< horizon row / image height (0 = no sky in view)
  double horizon_roughness{0};  ///< median |second difference| of the horizon row across
                                ///< column strips, in fractions of the image height
  /// per band, far to near: fraction of the band's pixels under the rock mask
  std::array<double, kGroundBands> rock_fraction{};
  /// per band: rock blobs (connected components of the mask) per 1000 px of the band
  std::array<double, kGroundBands> blob_density{};
  /// per band: mean area of a rock blob in px of the 320 × 240 image
  std::array<double, kGroundBands> blob_mean_area_px{};
  /// per band: dark blobs (shadow cores below 0.6 × the local background) per 1000 px
  std::array<double, kGroundBands> shadow_density{};
  /// per band and scale: standard deviation of the relative band-pass shading of the bare ground
  /// (the band-pass divided by the local ground brightness)
  std::array<std::array<double, kShadingScales>, kGroundBands> shading_std{};
  /// per band and scale: mean |vertical derivative| over mean |horizontal derivative| of the
  /// smoothed bare-ground brightness; ridges of relief seen in perspective run across the image
  std::array<std::array<double, kShadingScales>, kGroundBands> shading_anisotropy{};
  /// per band: fraction of the bare ground with |relative band-pass| > 0.04 at σ 3–6 px
  std::array<double, kGroundBands> shading_patch_fraction{};
  /// relative std of the bare ground's brightness on a grid of 16 × 12 cells about its best fit
  /// by a cubic in the row and a line in the column (haze and a single tilt of the ground):
  /// [0] over the whole ground, [1] over the near half, [2] the same as [0] with a fit quadratic
  /// in the column ([1] fits a line in the row and one in the column: the near half spans few
  /// cell rows). Ground undulating on the scale of the view leaves light and dark patches
  /// that the smooth fit cannot follow.
  std::array<double, 3> relief_residual{};
};

/// GroundStats of an image. @throws std::invalid_argument as ExtractImageFeatures.
GroundStats ComputeGroundStats(const RgbImage& image);

/// Number of features ExtractImageFeatures returns.
int ImageFeatureCount();
/// Feature version written into a model file; a model with another version is rejected.
inline constexpr int kImageFeatureVersion = 3;

/// The feature vector of one image.
/// @throws std::invalid_argument for an invalid image or one smaller than kMinImageSide.
std::vector<float> ExtractImageFeatures(const RgbImage& image);

}  // namespace rover::perception
