// Image files through OpenCV's codecs; OpenCV stays inside src/.
#include <vlcloc/dataset.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <vector>

namespace vlcloc {

Image read_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw DatasetError(path, 0, "image", "file not found");
  cv::Mat m;
  try {
    // IMREAD_UNCHANGED keeps 16-bit depth and the channel count as stored.
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw DatasetError(path, 0, "image", std::string("cannot decode: ") + e.what());
  }
  if (m.empty()) throw DatasetError(path, 0, "image", "cannot decode (unreadable, truncated or not an image)");
  PixelDepth depth;
  if (m.depth() == CV_8U) depth = PixelDepth::k8U;
  else if (m.depth() == CV_16U) depth = PixelDepth::k16U;
  else throw DatasetError(path, 0, "image", "unsupported pixel type (8- or 16-bit unsigned expected)");
  const int c = m.channels();
  if (c != 1 && c != 3 && c != 4)
    throw DatasetError(path, 0, "image", "unsupported channel count " + std::to_string(c) + " (1, 3 or 4 expected)");
  Image img(m.cols, m.rows, c, depth);
  const std::size_t row_bytes = static_cast<std::size_t>(img.stride_bytes());
  for (int y = 0; y < m.rows; ++y) std::memcpy(img.row(y), m.ptr(y), row_bytes);
  return img;
}

void write_png(const std::string& path, const Image& img) {
  if (img.width <= 0 || img.height <= 0) throw DatasetError(path, 0, "image", "image is empty");
  if (img.channels != 1 && img.channels != 3 && img.channels != 4)
    throw DatasetError(path, 0, "image", "PNG needs 1, 3 or 4 channels, found " + std::to_string(img.channels));
  if (img.bytes.size() != static_cast<std::size_t>(img.stride_bytes()) * static_cast<std::size_t>(img.height))
    throw DatasetError(path, 0, "image", "pixel buffer size does not match width x height x channels");
  const int type = CV_MAKETYPE(img.depth == PixelDepth::k8U ? CV_8U : CV_16U, img.channels);
  // imwrite only reads the pixels; the header wraps them without a copy.
  const cv::Mat m(img.height, img.width, type, const_cast<std::uint8_t*>(img.bytes.data()),
                  static_cast<std::size_t>(img.stride_bytes()));
  // imencode(".png") so the file is a PNG whatever its name ends with.
  std::vector<std::uint8_t> png;
  try {
    if (!cv::imencode(".png", m, png)) throw DatasetError(path, 0, "image", "cannot encode PNG");
  } catch (const cv::Exception& e) {
    throw DatasetError(path, 0, "image", std::string("cannot encode PNG: ") + e.what());
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw DatasetError(path, 0, "image", "cannot create file (folder missing or not writable?)");
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  out.flush();
  if (!out) throw DatasetError(path, 0, "image", "write error");
}

void write_jpeg(const std::string& path, const Image& img, int quality) {
  if (img.width <= 0 || img.height <= 0) throw DatasetError(path, 0, "image", "image is empty");
  if (img.depth != PixelDepth::k8U) throw DatasetError(path, 0, "image", "JPEG needs 8-bit samples");
  if (img.channels != 1 && img.channels != 3)
    throw DatasetError(path, 0, "image", "JPEG needs 1 or 3 channels, found " + std::to_string(img.channels));
  if (quality < 1 || quality > 100) throw DatasetError(path, 0, "image", "JPEG quality must be in [1, 100]");
  if (img.bytes.size() != static_cast<std::size_t>(img.stride_bytes()) * static_cast<std::size_t>(img.height))
    throw DatasetError(path, 0, "image", "pixel buffer size does not match width x height x channels");
  const cv::Mat m(img.height, img.width, CV_8UC(img.channels), const_cast<std::uint8_t*>(img.bytes.data()),
                  static_cast<std::size_t>(img.stride_bytes()));
  std::vector<std::uint8_t> jpg;
  try {
    if (!cv::imencode(".jpg", m, jpg, {cv::IMWRITE_JPEG_QUALITY, quality}))
      throw DatasetError(path, 0, "image", "cannot encode JPEG");
  } catch (const cv::Exception& e) {
    throw DatasetError(path, 0, "image", std::string("cannot encode JPEG: ") + e.what());
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw DatasetError(path, 0, "image", "cannot create file (folder missing or not writable?)");
  out.write(reinterpret_cast<const char*>(jpg.data()), static_cast<std::streamsize>(jpg.size()));
  out.flush();
  if (!out) throw DatasetError(path, 0, "image", "write error");
}

}  // namespace vlcloc
