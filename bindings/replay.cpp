// Python bindings of include/vlcloc/replay.hpp: dataset replay (releases the GIL).
#include "bind.hpp"

#include <pybind11/functional.h>

#include <vlcloc/dataset.hpp>
#include <vlcloc/decoder.hpp>
#include <vlcloc/localizer.hpp>
#include <vlcloc/replay.hpp>
#include <vlcloc/simulator.hpp>

#include <cstring>
#include <functional>
#include <memory>
#include <sstream>

namespace vlcloc::python {

namespace {

py::dict stats_dict(const ErrorStats& s) {
  py::dict d;
  d["count"] = s.count;
  d["median"] = s.median;
  d["p90"] = s.p90;
  d["max"] = s.max;
  d["rmse"] = s.rmse;
  return d;
}

py::dict summary_dict(const ReplaySummary& s) {
  py::dict d;
  d["frames"] = s.frames;
  d["localized"] = s.localized;
  d["coverage"] = s.coverage();
  d["frames_with_2plus_lamps"] = s.frames_with_2plus_lamps;
  d["localized_with_2plus_lamps"] = s.localized_with_2plus_lamps;
  d["coverage_2plus"] = s.coverage_2plus();
  d["unreadable_images"] = s.unreadable_images;
  d["has_groundtruth"] = s.has_groundtruth;
  d["position_error_m"] = stats_dict(s.position_error_m);
  d["yaw_error_deg"] = stats_dict(s.yaw_error_deg);
  d["wall_s"] = s.wall_s;
  d["frames_per_s"] = s.frames_per_s;
  d["read_s"] = s.read_s;
  d["decode_s"] = s.decode_s;
  d["solve_s"] = s.solve_s;
  d["threads"] = s.threads;
  d["solver"] = s.solver;
  return d;
}

}  // namespace

void bind_replay(py::module_& m) {
  // ---- Replay -------------------------------------------------------------------------------
  py::class_<ReplayOptions>(m, "ReplayOptions", "Options of replay_dataset.")
      .def(py::init([](const LocalizerOptions& lo, int threads, bool keep, const py::object& progress, int warm_up,
                       int block) {
             ReplayOptions o;
             o.localizer = lo;
             o.threads = threads;
             o.keep_decodes = keep;
             o.progress = threadsafe_callback<std::size_t, std::size_t>(progress);
             o.warm_up_frames = warm_up;
             o.block_frames = block;
             return o;
           }),
           py::arg("localizer") = LocalizerOptions{}, py::arg("threads") = 0, py::arg("keep_decodes") = false,
           py::arg("progress") = py::none(), py::arg("warm_up_frames") = ReplayOptions{}.warm_up_frames,
           py::arg("block_frames") = ReplayOptions{}.block_frames,
           "threads: 0 = all cores; progress(done, total) is called (serialised) from worker threads.")
      .def_readwrite("localizer", &ReplayOptions::localizer)
      .def_readwrite("threads", &ReplayOptions::threads)
      .def_readwrite("keep_decodes", &ReplayOptions::keep_decodes)
      .def_readwrite("block_frames", &ReplayOptions::block_frames,
                     "Frames one worker replays with one track (full searches every "
                     "localizer.full_search_every frames inside it); 0: the whole dataset, one thread.")
      .def_readwrite("warm_up_frames", &ReplayOptions::warm_up_frames,
                     "Each block's track first runs on the previous block's last N frames (results dropped).")
      .def_property(
          "progress", [](const ReplayOptions& o) { return static_cast<bool>(o.progress); },
          [](ReplayOptions& o, const py::object& f) { o.progress = threadsafe_callback<std::size_t, std::size_t>(f); },
          "Set a callable progress(done, total) or None; reads back whether one is set.");

  py::class_<FrameOutcome>(m, "FrameOutcome", "One replayed frame.")
      .def_readonly("index", &FrameOutcome::index)
      .def_readonly("timestamp_ns", &FrameOutcome::timestamp_ns)
      .def_readonly("filename", &FrameOutcome::filename)
      .def_readonly("result", &FrameOutcome::result)
      .def_readonly("image_read", &FrameOutcome::image_read)
      .def_readonly("attitude_used", &FrameOutcome::attitude_used)
      .def_readonly("warning", &FrameOutcome::warning)
      .def_readonly("read_ms", &FrameOutcome::read_ms)
      .def_readonly("position_error_m", &FrameOutcome::position_error_m, "Against groundtruth.csv, or None.")
      .def_readonly("yaw_error_rad", &FrameOutcome::yaw_error_rad, "Against groundtruth.csv, or None.")
      .def("__repr__", [](const FrameOutcome& f) {
        std::ostringstream os;
        os << "FrameOutcome(index=" << f.index << ", " << reason_name(f.result.reason);
        if (f.position_error_m) os << ", position_error_m=" << *f.position_error_m;
        if (!f.warning.empty()) os << ", warning='" << f.warning << "'";
        os << ")";
        return os.str();
      });

  py::class_<ErrorStats>(m, "ErrorStats", "count, median, p90, max, rmse of an error.")
      .def_readonly("count", &ErrorStats::count)
      .def_readonly("median", &ErrorStats::median)
      .def_readonly("p90", &ErrorStats::p90)
      .def_readonly("max", &ErrorStats::max)
      .def_readonly("rmse", &ErrorStats::rmse)
      .def("to_dict", &stats_dict)
      .def("__repr__", [](const ErrorStats& s) {
        std::ostringstream os;
        os << "ErrorStats(count=" << s.count << ", median=" << s.median << ", p90=" << s.p90 << ", max=" << s.max
           << ", rmse=" << s.rmse << ")";
        return os.str();
      });
  m.def("error_stats", &error_stats, py::arg("values"), "count/median/p90/max/rmse of a list of errors.");

  py::class_<ReplaySummary>(m, "ReplaySummary", "Coverage, accuracy against the truth, speed.")
      .def_readonly("frames", &ReplaySummary::frames)
      .def_readonly("localized", &ReplaySummary::localized)
      .def_readonly("frames_with_2plus_lamps", &ReplaySummary::frames_with_2plus_lamps)
      .def_readonly("localized_with_2plus_lamps", &ReplaySummary::localized_with_2plus_lamps)
      .def_readonly("unreadable_images", &ReplaySummary::unreadable_images)
      .def_readonly("has_groundtruth", &ReplaySummary::has_groundtruth)
      .def_readonly("position_error_m", &ReplaySummary::position_error_m)
      .def_readonly("yaw_error_deg", &ReplaySummary::yaw_error_deg)
      .def_readonly("wall_s", &ReplaySummary::wall_s)
      .def_readonly("frames_per_s", &ReplaySummary::frames_per_s)
      .def_readonly("read_s", &ReplaySummary::read_s)
      .def_readonly("decode_s", &ReplaySummary::decode_s)
      .def_readonly("solve_s", &ReplaySummary::solve_s)
      .def_readonly("threads", &ReplaySummary::threads)
      .def_readonly("solver", &ReplaySummary::solver)
      .def_property_readonly("coverage", &ReplaySummary::coverage)
      .def_property_readonly("coverage_2plus", &ReplaySummary::coverage_2plus)
      .def("to_dict", &summary_dict, "The summary as a dict (nested dicts for the error stats).")
      .def("__str__", &summary_text)
      .def("__repr__", [](const ReplaySummary& s) {
        std::ostringstream os;
        os << "ReplaySummary(frames=" << s.frames << ", localized=" << s.localized << ", coverage=" << s.coverage()
           << ", position_error_median_m=" << s.position_error_m.median << ", frames_per_s=" << s.frames_per_s << ")";
        return os.str();
      });

  py::class_<ReplayResult>(m, "ReplayResult",
                           "Per-frame outcomes (frames) plus numpy columns and the summary. Frames that were not "
                           "localized have ok False, position 0 and quaternion [1, 0, 0, 0]; errors that are not "
                           "available are 0 with has_error False.")
      .def_property_readonly(
          "frames", [](py::object self) { return ref_list(self.cast<const ReplayResult&>().frames, self); },
          "List of FrameOutcome, in frame order.")
      .def_readonly("summary", &ReplayResult::summary)
      .def_property_readonly(
          "timestamps_ns",
          [](const ReplayResult& r) {
            Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> t(static_cast<Eigen::Index>(r.frames.size()));
            for (std::size_t i = 0; i < r.frames.size(); ++i)
              t[static_cast<Eigen::Index>(i)] = r.frames[i].timestamp_ns;
            return t;
          },
          "int64 [N].")
      .def_property_readonly(
          "positions_m",
          [](const ReplayResult& r) {
            std::vector<Eigen::Vector3d> p;
            for (const auto& f : r.frames)
              p.push_back(f.result.ok() ? f.result.map_from_cam.t : Eigen::Vector3d::Zero());
            return rows3(p);
          },
          "N x 3 optical centres (0 where not ok).")
      .def_property_readonly(
          "quaternions",
          [](const ReplayResult& r) {
            Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> q(static_cast<Eigen::Index>(r.frames.size()), 4);
            for (std::size_t i = 0; i < r.frames.size(); ++i)
              q.row(static_cast<Eigen::Index>(i)) =
                  r.frames[i].result.ok() ? quat_to_wxyz(r.frames[i].result.map_from_cam.quaternion()).transpose()
                                          : Eigen::RowVector4d(1.0, 0.0, 0.0, 0.0);
            return q;
          },
          "N x 4 q_map_cam [w, x, y, z] ([1, 0, 0, 0] where not ok).")
      .def_property_readonly(
          "ok",
          [](const ReplayResult& r) {
            Eigen::Matrix<bool, Eigen::Dynamic, 1> ok(static_cast<Eigen::Index>(r.frames.size()));
            for (std::size_t i = 0; i < r.frames.size(); ++i)
              ok[static_cast<Eigen::Index>(i)] = r.frames[i].result.ok();
            return ok;
          },
          "bool [N]: the frame was localized.")
      .def_property_readonly(
          "reasons",
          [](const ReplayResult& r) {
            std::vector<Reason> v;
            for (const auto& f : r.frames) v.push_back(f.result.reason);
            return v;
          },
          "List of Reason, one per frame.")
      .def_property_readonly(
          "position_errors_m",
          [](const ReplayResult& r) {
            Eigen::VectorXd e(static_cast<Eigen::Index>(r.frames.size()));
            for (std::size_t i = 0; i < r.frames.size(); ++i)
              e[static_cast<Eigen::Index>(i)] = r.frames[i].position_error_m.value_or(0.0);
            return e;
          },
          "float [N] position error against the truth, metres (0 where has_error is False).")
      .def_property_readonly(
          "yaw_errors_rad",
          [](const ReplayResult& r) {
            Eigen::VectorXd e(static_cast<Eigen::Index>(r.frames.size()));
            for (std::size_t i = 0; i < r.frames.size(); ++i)
              e[static_cast<Eigen::Index>(i)] = r.frames[i].yaw_error_rad.value_or(0.0);
            return e;
          },
          "float [N] yaw error, radians (0 where has_error is False).")
      .def_property_readonly(
          "has_error",
          [](const ReplayResult& r) {
            Eigen::Matrix<bool, Eigen::Dynamic, 1> h(static_cast<Eigen::Index>(r.frames.size()));
            for (std::size_t i = 0; i < r.frames.size(); ++i)
              h[static_cast<Eigen::Index>(i)] = r.frames[i].position_error_m.has_value();
            return h;
          },
          "bool [N]: an error against the truth is available.")
      .def("__len__", [](const ReplayResult& r) { return r.frames.size(); })
      .def("__repr__", [](const ReplayResult& r) {
        std::ostringstream os;
        os << "ReplayResult(" << r.frames.size() << " frames, " << r.summary.localized << " localized)";
        return os.str();
      });

  m.def("replay_dataset", &replay_dataset, py::arg("dataset"), py::arg("options") = ReplayOptions{},
        py::call_guard<py::gil_scoped_release>(),
        "Replays every frame of a Dataset through the Localizer (in parallel, results in frame order). "
        "Releases the GIL.");
  m.def(
      "replay_dataset",
      [](const std::string& dir, const ReplayOptions& o) {
        py::gil_scoped_release release;
        return replay_dataset(read_dataset(dir), o);
      },
      py::arg("dataset"), py::arg("options") = ReplayOptions{},
      "Reads the dataset folder (DatasetError for broken configuration) and replays it.");
  m.def("write_tum_trajectory", &write_tum_trajectory, py::arg("path"), py::arg("result"),
        "TUM trajectory of the localized frames.");
  m.def("write_frame_table_csv", &write_frame_table_csv, py::arg("path"), py::arg("result"), "One row per frame.");
  m.def("write_report_json", &write_report_json, py::arg("path"), py::arg("result"), py::arg("dataset"),
        "The replay report as JSON.");
  m.def("summary_text", &summary_text, py::arg("summary"), "The summary as the text vlcloc_replay prints.");
  m.def("write_error_plot", &write_error_plot, py::arg("path"), py::arg("result"), py::arg("dataset"),
        "PNG with the position error over time and the trajectory from above.");
}

}  // namespace vlcloc::python
