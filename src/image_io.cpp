// Still images: PNGs through the fast reader (png_read.hpp) where it can, the
// rest through OpenCV's codecs; OpenCV and libdeflate stay inside src/.
#include <vlcloc/dataset.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "png_read.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <system_error>
#include <vector>

namespace vlcloc {

namespace {

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// The decoder's own colour conversion (decoder.cpp to_grey), so a grey read
// localizes exactly as the colour image would.
Image grey_of(const cv::Mat& m, int code) {
  cv::Mat g;
  cv::cvtColor(m, g, code);
  Image img(g.cols, g.rows, 1, g.depth() == CV_16U ? PixelDepth::k16U : PixelDepth::k8U);
  const std::size_t row_bytes = static_cast<std::size_t>(img.stride_bytes());
  for (int y = 0; y < g.rows; ++y) std::memcpy(img.row(y), g.ptr(y), row_bytes);
  return img;
}

std::optional<std::vector<std::uint8_t>> read_png_bytes(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return std::nullopt;  // OpenCV words the error
  std::vector<std::uint8_t> buf;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) buf.resize(static_cast<std::size_t>(size));
  const std::size_t got = buf.empty() ? 0 : std::fread(buf.data(), 1, buf.size(), f);
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (ec || bad || got != buf.size()) return std::nullopt;
  return buf;
}

// PNGs through detail::decode_png_fast when it takes them (png_read.hpp).
std::optional<Image> read_png_fast(const std::string& path, ImageReadMode mode) {
  if (!detail::fast_png_available() || lower_extension(path) != ".png") return std::nullopt;
  const auto bytes = read_png_bytes(path);
  if (!bytes) return std::nullopt;
  std::optional<Image> img = detail::decode_png_fast(bytes->data(), bytes->size());
  if (!img || mode != ImageReadMode::kGrey || img->channels == 1) return img;
  const int type = CV_MAKETYPE(img->depth == PixelDepth::k8U ? CV_8U : CV_16U, img->channels);
  const cv::Mat m(img->height, img->width, type, img->bytes.data());
  return grey_of(m, img->channels == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
}

}  // namespace

Image read_image(const std::string& path, ImageReadMode mode) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw DatasetError(path, 0, "image", "file not found");
  if (auto img = read_png_fast(path, mode)) return std::move(*img);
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
  if (mode == ImageReadMode::kGrey && c != 1) return grey_of(m, c == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  Image img(m.cols, m.rows, c, depth);
  const std::size_t row_bytes = static_cast<std::size_t>(img.stride_bytes());
  for (int y = 0; y < m.rows; ++y) std::memcpy(img.row(y), m.ptr(y), row_bytes);
  return img;
}

namespace {

void check_image(const std::string& path, const Image& img) {
  if (img.width <= 0 || img.height <= 0) throw DatasetError(path, 0, "image", "image is empty");
  if (img.channels != 1 && img.channels != 3 && img.channels != 4)
    throw DatasetError(path, 0, "image", "needs 1, 3 or 4 channels, found " + std::to_string(img.channels));
  if (img.bytes.size() != static_cast<std::size_t>(img.stride_bytes()) * static_cast<std::size_t>(img.height))
    throw DatasetError(path, 0, "image", "pixel buffer size does not match width x height x channels");
}

// Encodes with the codec of `ext` (not the file name's, so a PNG is a PNG
// whatever the name says) and writes the bytes.
void encode_and_write(const std::string& path, const Image& img, const char* ext, const std::vector<int>& params) {
  const int type = CV_MAKETYPE(img.depth == PixelDepth::k8U ? CV_8U : CV_16U, img.channels);
  // imencode only reads the pixels; the header wraps them without a copy.
  const cv::Mat m(img.height, img.width, type, const_cast<std::uint8_t*>(img.bytes.data()),
                  static_cast<std::size_t>(img.stride_bytes()));
  std::vector<std::uint8_t> bytes;
  try {
    if (!cv::imencode(ext, m, bytes, params)) throw DatasetError(path, 0, "image", std::string("cannot encode ") + ext);
  } catch (const cv::Exception& e) {
    throw DatasetError(path, 0, "image", std::string("cannot encode ") + ext + ": " + e.what());
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw DatasetError(path, 0, "image", "cannot create file (folder missing or not writable?)");
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) throw DatasetError(path, 0, "image", "write error");
}

}  // namespace

void write_png(const std::string& path, const Image& img) {
  check_image(path, img);
  encode_and_write(path, img, ".png", {});
}

void write_image(const std::string& path, const Image& img, int jpeg_quality) {
  check_image(path, img);
  const std::string ext = lower_extension(path);
  if (ext == ".png") {
    encode_and_write(path, img, ".png", {});
  } else if (ext == ".jpg" || ext == ".jpeg") {
    if (img.depth != PixelDepth::k8U) throw DatasetError(path, 0, "image", "JPEG holds 8-bit images only");
    if (img.channels == 4) throw DatasetError(path, 0, "image", "JPEG holds no alpha channel");
    if (jpeg_quality < 1 || jpeg_quality > 100)
      throw DatasetError(path, 0, "image", "JPEG quality must be in [1, 100], found " + std::to_string(jpeg_quality));
    encode_and_write(path, img, ".jpg", {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
  } else if (ext == ".tif" || ext == ".tiff") {
    encode_and_write(path, img, ".tiff", {});
  } else {
    throw DatasetError(path, 0, "image", "unknown still format '" + ext + "' (.png, .jpg, .jpeg, .tif, .tiff)");
  }
}

}  // namespace vlcloc
