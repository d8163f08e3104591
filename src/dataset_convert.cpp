// convert_dataset: a dataset's frames re-encoded as other stills or one video.
#include <vlcloc/dataset.hpp>
#include <vlcloc/video.hpp>

#include <filesystem>
#include <optional>
#include <set>
#include <system_error>

namespace fs = std::filesystem;

namespace vlcloc {

void convert_dataset(const std::string& in_dir, const std::string& out_dir, const FrameEncoding& enc,
                     const std::function<void(std::size_t, std::size_t)>& progress) {
  const Dataset in = read_dataset(in_dir);
  std::error_code ec;
  const bool in_place = fs::exists(out_dir, ec) && fs::equivalent(in_dir, out_dir, ec);
  const fs::path frames_out = fs::path(out_dir) / "frames";
  fs::create_directories(frames_out, ec);
  if (ec) throw DatasetError(frames_out.string(), 0, "frames", "cannot create folder: " + ec.message());
  Dataset out = in;
  const std::size_t n = in.frames.size();
  std::set<std::string> written;  // new files, relative to frames/
  if (enc.kind == FrameEncoding::Kind::kStills) {
    for (std::size_t i = 0; i < n; ++i) {
      if (parse_video_frame_name(in.frames[i].filename))
        throw DatasetError(in_dir + "/frames.csv", in.frames[i].line, "filename",
                           "converting video rows to stills is not supported");
      fs::path name = fs::path(in.frames[i].filename).replace_extension(enc.still_extension);
      write_image((frames_out / name).string(), read_image(in.frame_path(i)), enc.jpeg_quality);
      out.frames[i].filename = name.generic_string();
      written.insert(name.generic_string());
      if (progress) progress(i + 1, n);
    }
  } else {
    const std::string name = !enc.video_name.empty() ? enc.video_name
                             : enc.codec == VideoCodec::kFfv1 ? "video.mkv" : "video.mp4";
    const fs::path path = frames_out / name;
    std::optional<VideoWriter> writer;
    for (std::size_t i = 0; i < n; ++i) {
      if (parse_video_frame_name(in.frames[i].filename))
        throw DatasetError(in_dir + "/frames.csv", in.frames[i].line, "filename",
                           "the frames are a video already");
      const Image img = read_image(in.frame_path(i));
      if (!writer)
        writer.emplace(path.string(), enc.codec, img.width, img.height, img.channels != 1, enc.fps, enc.h264_crf);
      writer->write(img.view());
      out.frames[i].filename = video_frame_name(name, static_cast<std::int64_t>(i));
      if (progress) progress(i + 1, n);
    }
    writer->close();
    written.insert(name);
  }
  write_dataset_index(out_dir, out);
  if (!in_place) {
    const fs::path truth = fs::path(in_dir) / "truth.csv";
    if (fs::exists(truth, ec)) fs::copy_file(truth, fs::path(out_dir) / "truth.csv", fs::copy_options::overwrite_existing, ec);
    if (ec) throw DatasetError(truth.string(), 0, "file", "cannot copy: " + ec.message());
    return;
  }
  // In place: the old frame files go, unless a new one has the same name.
  for (std::size_t i = 0; i < n; ++i)
    if (!written.count(fs::path(in.frames[i].filename).generic_string())) fs::remove(in.frame_path(i), ec);
}

}  // namespace vlcloc
