// The media a dataset's frames come in: still formats, video files (NAME#INDEX
// rows) and re-encoding a dataset. Heavy calls release the GIL.
#include "bind.hpp"

#include <pybind11/functional.h>

#include <vlcloc/dataset.hpp>
#include <vlcloc/video.hpp>

#include <cstring>

namespace vlcloc::python {

void bind_media(py::module_& m) {
  m.def(
      "write_image",
      [](const std::string& path, const py::object& image, int jpeg_quality) {
        const Image img = image_from_numpy(image);
        py::gil_scoped_release release;
        write_image(path, img, jpeg_quality);
      },
      py::arg("path"), py::arg("image"), py::arg("jpeg_quality") = 95,
      "Writes a still by the extension: .png, .jpg/.jpeg (8-bit, grey or BGR), .tif/.tiff. Raises DatasetError.");
  m.def(
      "parse_video_frame_name",
      [](const std::string& filename) -> std::optional<std::pair<std::string, std::int64_t>> {
        const auto v = parse_video_frame_name(filename);
        if (!v) return std::nullopt;
        return std::make_pair(v->video, v->index);
      },
      py::arg("filename"), "'NAME#INDEX' -> (NAME, INDEX); a still image's name -> None.");
  m.def("video_frame_name", &video_frame_name, py::arg("video"), py::arg("index"), "(NAME, INDEX) -> 'NAME#INDEX'.");

  py::enum_<VideoCodec>(m, "VideoCodec", "Video codec and container of VideoWriter / convert_dataset.")
      .value("FFV1", VideoCodec::kFfv1, "FFV1 in .mkv, lossless")
      .value("H264", VideoCodec::kH264, "H.264 (libx264, preset medium, at an x264 CRF) in .mp4, lossy");
  m.attr("DEFAULT_H264_CRF") = kDefaultH264Crf;
  m.def("video_codec_available", &video_codec_available, py::arg("codec"),
        "Whether VideoWriter can write `codec` in this build (H264 needs vlcloc built with libavcodec).");

  py::class_<VideoReader>(m, "VideoReader",
                          "Reads a video's frames in order (never seeks). read() -> numpy BGR uint8, or grey "
                          "(grey=True); None at the end.")
      .def(py::init<const std::string&, bool>(), py::arg("path"), py::arg("grey") = false)
      .def(
          "read",
          [](VideoReader& r) -> py::object {
            Image img;
            bool ok = false;
            {
              py::gil_scoped_release release;
              ok = r.read(img);
            }
            if (!ok) return py::none();
            return image_to_numpy(std::move(img));
          },
          "The next frame, or None at the end of the stream.")
      .def(
          "skip_to",
          [](VideoReader& r, std::int64_t index) {
            py::gil_scoped_release release;
            return r.skip_to(index);
          },
          py::arg("index"), "Decodes forward until next_index == index; False when the stream ends or index is behind.")
      .def_property_readonly("next_index", &VideoReader::next_index, "Index of the frame read() returns next.")
      .def_property_readonly("frame_count_estimate", &VideoReader::frame_count_estimate,
                             "The container's frame count as FFmpeg estimates it (0: unknown).")
      .def_property_readonly("path", &VideoReader::path);

  py::class_<VideoWriter>(m, "VideoWriter", "Writes 8-bit frames (grey or BGR) of one size into one video file.")
      .def(py::init<const std::string&, VideoCodec, int, int, bool, double, int>(), py::arg("path"), py::arg("codec"),
           py::arg("width"), py::arg("height"), py::arg("colour"), py::arg("fps") = 30.0,
           py::arg("h264_crf") = kDefaultH264Crf,
           "h264_crf: x264's constant rate factor for H264, 0-51, lower keeps more (DEFAULT_H264_CRF).")
      .def(
          "write",
          [](VideoWriter& w, const py::object& frame) {
            py::array holder;
            const ImageView v = numpy_to_view(frame, holder);
            py::gil_scoped_release release;
            w.write(v);
          },
          py::arg("frame"), "Appends a frame (uint8, HxW or HxWx3). Raises DatasetError for another size or layout.")
      .def("close", &VideoWriter::close, "Flushes and closes the file.")
      .def_property_readonly("frames_written", &VideoWriter::frames_written)
      .def(
          "__enter__", [](VideoWriter& w) -> VideoWriter& { return w; }, py::return_value_policy::reference)
      .def("__exit__", [](VideoWriter& w, const py::args&) { w.close(); });

  py::class_<FrameEncoding> enc(m, "FrameEncoding", "How convert_dataset writes the frames.");
  py::enum_<FrameEncoding::Kind>(enc, "Kind")
      .value("STILLS", FrameEncoding::Kind::kStills)
      .value("VIDEO", FrameEncoding::Kind::kVideo);
  def_kwargs_init<FrameEncoding>(enc);
  enc.def_readwrite("kind", &FrameEncoding::kind)
      .def_readwrite("still_extension", &FrameEncoding::still_extension, "STILLS: .png, .jpg/.jpeg or .tif/.tiff.")
      .def_readwrite("jpeg_quality", &FrameEncoding::jpeg_quality, "STILLS, JPEG: 1-100.")
      .def_readwrite("codec", &FrameEncoding::codec, "VIDEO: FFV1 (.mkv) or H264 (.mp4).")
      .def_readwrite("video_name", &FrameEncoding::video_name, "VIDEO: file in frames/; '' = video.mkv / video.mp4.")
      .def_readwrite("fps", &FrameEncoding::fps, "VIDEO: the container's nominal rate.")
      .def_readwrite("h264_crf", &FrameEncoding::h264_crf, "VIDEO, H264: x264's constant rate factor, 0-51.");
  m.def(
      "convert_dataset",
      [](const std::string& in_dir, const std::string& out_dir, const FrameEncoding& e) {
        py::gil_scoped_release release;
        convert_dataset(in_dir, out_dir, e);
      },
      py::arg("in_dir"), py::arg("out_dir"), py::arg("encoding"),
      "Rewrites a dataset's frames as other stills or one video (frames.csv rows NAME#k); out_dir may be in_dir. "
      "Raises DatasetError.");
}

}  // namespace vlcloc::python
