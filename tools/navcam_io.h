#pragma once
/// Reading any picture the classifiers may be shown as an 8-bit RGB image: PNG and JPEG through
/// OpenCV (tools/image_io.h), and PDS3 IMG frames (the Curiosity Navcam EDRs in
/// ../shared/data/real) through GDAL's PDS driver. A grey frame is replicated to R, G and B.
///
/// Navcam EDR samples are 12-bit values in 16-bit words; they are stretched to 8 bits between
/// their 0.5th and 99.5th percentiles (a fixed, reproducible contrast stretch, as a ground
/// operator's viewer does), so the frames' exposure does not decide the class.
#include <string>

#include "perception/image/rgb_image.h"

namespace rover::tools {

/// Reads a .png, .jpg/.jpeg or .img/.IMG file.
/// @throws std::runtime_error "path: …" for a missing, unreadable or unsupported file.
perception::RgbImage ReadClassifierImage(const std::string& path);

/// Reads band 1 of a PDS3 IMG (or any GDAL raster) and stretches it to 8-bit RGB.
/// @throws std::runtime_error "path: GDAL cannot read this file (…)".
perception::RgbImage ReadGdalImage(const std::string& path);

}  // namespace rover::tools
