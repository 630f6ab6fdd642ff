#pragma once
/// Features of a terrain image for the onboard classifier, on luminance only (a grey Navcam frame
/// and a colour render give the same layout and meaning): brightness, gradient, band-pass
/// (difference-of-Gaussian) texture, uniform LBP at two scales and shadow statistics per image
/// region, plus brightness and gradient profiles over rows and over column bands (horizon shape,
/// hillside shading). Brightness is in units of the median of the image's lower half (the near
/// ground), so exposure or a contrast stretch do not decide the class.
///
/// The image is centre-cropped to 4:3 and shrunk to 320 × 240 first, so that any camera (the
/// rover's 640 × 480 renders, a 1024 × 1024 Navcam frame) gives the same feature layout. Regions:
/// a grid of kFeatureRows × kFeatureCols cells; the rows follow the perspective (the bottom rows
/// are the near ground, the top rows the far ground and the sky).
///
/// LBP: Ojala, Pietikäinen & Mäenpää, "Multiresolution gray-scale and rotation invariant texture
/// classification with local binary patterns", IEEE TPAMI 24(7), 2002 (riu2, P = 8, R = 1).
#include <vector>

#include "perception/image/rgb_image.h"

namespace rover::perception {

inline constexpr int kFeatureRows = 6;
inline constexpr int kFeatureCols = 3;
inline constexpr int kFeatureWidth = 320;
inline constexpr int kFeatureHeight = 240;
/// Smallest image the features accept (each side).
inline constexpr int kMinImageSide = 64;

/// Number of features ExtractImageFeatures returns.
int ImageFeatureCount();
/// Feature version written into a model file; a model with another version is rejected.
inline constexpr int kImageFeatureVersion = 2;

/// The feature vector of one image.
/// @throws std::invalid_argument for an invalid image or one smaller than kMinImageSide.
std::vector<float> ExtractImageFeatures(const RgbImage& image);

}  // namespace rover::perception
