#include "tools/image_io.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "tools/atomic_file.h"

namespace rover::tools {
namespace {

std::string Extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".jpeg" ? ".jpg" : ext;
}

cv::Mat ToBgr(const Image8& image) {
  if (image.channels != 1 && image.channels != 3)
    throw std::invalid_argument("image must have 1 or 3 channels");
  if (static_cast<std::size_t>(image.width) * image.height * image.channels != image.data.size())
    throw std::invalid_argument("image buffer size does not match width x height x channels");
  cv::Mat m(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1,
            const_cast<std::uint8_t*>(image.data.data()));
  if (image.channels == 1) return m.clone();
  cv::Mat bgr;
  cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace

std::vector<std::uint8_t> EncodeImage(const Image8& image, const std::string& ext,
                                      int jpeg_quality) {
  const std::string e = Extension("x" + ext);
  if (e != ".png" && e != ".jpg")
    throw std::invalid_argument("unsupported image extension '" + ext + "'");
  std::vector<int> params;
  if (e == ".jpg") params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  if (e == ".png") params = {cv::IMWRITE_PNG_COMPRESSION, 6};
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(e, ToBgr(image), bytes, params))
    throw std::runtime_error("cannot encode image as " + e);
  return bytes;
}

void WriteImage(const std::string& path, const Image8& image, int jpeg_quality) {
  const std::string ext = Extension(path);
  if (ext != ".png" && ext != ".jpg")
    throw std::runtime_error(path + ": unsupported image extension (use .png or .jpg)");
  const auto bytes = EncodeImage(image, ext, jpeg_quality);
  WriteFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

void WritePng16(const std::string& path, const Image16& image) {
  if (static_cast<std::size_t>(image.width) * image.height != image.data.size())
    throw std::invalid_argument(path + ": 16-bit image buffer size does not match its size");
  cv::Mat m(image.height, image.width, CV_16UC1, const_cast<std::uint16_t*>(image.data.data()));
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", m, bytes, {cv::IMWRITE_PNG_COMPRESSION, 6}))
    throw std::runtime_error(path + ": cannot encode 16-bit PNG");
  WriteFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

Image8 ReadImage(const std::string& path, bool grey) {
  // checked first: OpenCV logs a warning of its own for a missing file
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error(path + ": cannot be read (no such file)");
  const cv::Mat m = cv::imread(path, grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  if (m.empty()) throw std::runtime_error(path + ": cannot be read as an image");
  Image8 out;
  out.width = m.cols;
  out.height = m.rows;
  out.channels = grey ? 1 : 3;
  cv::Mat rgb;
  if (grey) {
    rgb = m;
  } else {
    cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
  }
  out.data.assign(rgb.data, rgb.data + rgb.total() * rgb.elemSize());
  return out;
}

Image16 ReadPng16(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error(path + ": cannot be read (no such file)");
  const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw std::runtime_error(path + ": cannot be read as an image");
  if (m.type() != CV_16UC1) throw std::runtime_error(path + ": expected a 16-bit grey PNG");
  Image16 out;
  out.width = m.cols;
  out.height = m.rows;
  const auto* p = reinterpret_cast<const std::uint16_t*>(m.data);
  out.data.assign(p, p + m.total());
  return out;
}

}  // namespace rover::tools
