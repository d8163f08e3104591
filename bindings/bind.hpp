// Shared helpers of the vlcloc._core translation units: numpy <-> Eigen point
// lists, quaternions as numpy [w, x, y, z], numpy <-> ImageView without a copy,
// Image -> numpy without a copy, keyword constructors for option structs.
#pragma once

#include <vlcloc/common.hpp>
#include <vlcloc/image.hpp>
#include <vlcloc/observation.hpp>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstring>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace vlcloc::python {

namespace py = pybind11;

void bind_camera(py::module_& m);
void bind_pose(py::module_& m);
void bind_conic(py::module_& m);
void bind_attitude(py::module_& m);
void bind_led_map(py::module_& m);
void bind_observation(py::module_& m);
void bind_motion(py::module_& m);
void bind_solvers(py::module_& m);
void bind_refinement(py::module_& m);
void bind_crlb(py::module_& m);
void bind_decoder(py::module_& m);
void bind_simulator(py::module_& m);
void bind_dataset(py::module_& m);
void bind_localizer(py::module_& m);
void bind_replay(py::module_& m);
void bind_timing(py::module_& m);
void bind_media(py::module_& m);
void bind_survey(py::module_& m);

// "Reason.OK", "Reason.NO_LAMP", ... (the Python enum's spelling, for __repr__).
std::string reason_name(Reason r);

// A list of 2-D points as an N x 2 float64 array (a copy: the vector may move).
inline py::array_t<double> points_to_numpy(const std::vector<Eigen::Vector2d>& pts) {
  py::array_t<double> out({static_cast<py::ssize_t>(pts.size()), py::ssize_t{2}});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    a(static_cast<py::ssize_t>(i), 0) = pts[i].x();
    a(static_cast<py::ssize_t>(i), 1) = pts[i].y();
  }
  return out;
}

// Any N x 2 array-like -> points (ValueError for another shape).
inline std::vector<Eigen::Vector2d> numpy_to_points(const py::handle& obj) {
  const auto arr = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!arr) throw py::value_error("points must be an N x 2 array of numbers");
  if (arr.size() == 0) return {};
  if (arr.ndim() != 2 || arr.shape(1) != 2) throw py::value_error("points must be an N x 2 array");
  const auto a = arr.unchecked<2>();
  std::vector<Eigen::Vector2d> pts(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) pts[static_cast<std::size_t>(i)] = {a(i, 0), a(i, 1)};
  return pts;
}

inline std::vector<Eigen::Vector3d> numpy_to_points3(const py::handle& obj) {
  const auto arr = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!arr) throw py::value_error("points must be an N x 3 array of numbers");
  if (arr.size() == 0) return {};
  if (arr.ndim() == 1 && arr.shape(0) == 3) return {Eigen::Vector3d(arr.at(0), arr.at(1), arr.at(2))};
  if (arr.ndim() != 2 || arr.shape(1) != 3) throw py::value_error("points must be an N x 3 array");
  const auto a = arr.unchecked<2>();
  std::vector<Eigen::Vector3d> pts(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) pts[static_cast<std::size_t>(i)] = {a(i, 0), a(i, 1), a(i, 2)};
  return pts;
}

// Quaternions cross the boundary as numpy [w, x, y, z] (the dataset files' order).
inline Eigen::Vector4d quat_to_wxyz(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
inline Eigen::Quaterniond wxyz_to_quat(const Eigen::Vector4d& v) {
  const double n = v.norm();
  if (!(n > 0.0) || !v.allFinite()) throw py::value_error("quaternion [w, x, y, z] must be finite and non-zero");
  return Eigen::Quaterniond(v[0] / n, v[1] / n, v[2] / n, v[3] / n);
}

// A numpy image (H x W or H x W x C, uint8 or uint16) as an ImageView over its
// buffer. Rows may be strided (a crop, a [::2] row step); pixels within a row must
// be packed. Otherwise, or for another dtype that converts losslessly, `holder`
// receives a C-contiguous copy and the view is over that. The caller keeps `holder`
// alive while the view is used.
inline ImageView numpy_to_view(const py::handle& obj, py::array& holder) {
  py::array arr = py::array::ensure(obj);
  if (!arr) throw py::type_error("image must be a numpy array (H x W or H x W x C, uint8 or uint16)");
  if (arr.ndim() != 2 && arr.ndim() != 3)
    throw py::value_error("image must have 2 (H x W) or 3 (H x W x C) dimensions, got " + std::to_string(arr.ndim()));
  const int channels = arr.ndim() == 3 ? static_cast<int>(arr.shape(2)) : 1;
  if (channels != 1 && channels != 3 && channels != 4)
    throw py::value_error("image must have 1, 3 (BGR) or 4 (BGRA) channels, got " + std::to_string(channels));
  PixelDepth depth;
  if (arr.dtype().is(py::dtype::of<std::uint8_t>())) {
    depth = PixelDepth::k8U;
  } else if (arr.dtype().is(py::dtype::of<std::uint16_t>())) {
    depth = PixelDepth::k16U;
  } else if (arr.dtype().kind() == 'b' || arr.dtype().kind() == 'u' || arr.dtype().kind() == 'i') {
    // Booleans and other integer images: not a camera format; refuse rather than guess a scale.
    throw py::type_error("image dtype must be uint8 or uint16, got " + std::string(py::str(arr.dtype())));
  } else {
    throw py::type_error("image dtype must be uint8 or uint16, got " + std::string(py::str(arr.dtype())));
  }
  const py::ssize_t item = arr.itemsize();
  const bool packed = (arr.ndim() == 2 || arr.strides(2) == item) && arr.strides(1) == item * channels &&
                      arr.strides(0) >= item * channels * arr.shape(1);
  if (!packed) {
    holder = py::array::ensure(arr, py::array::c_style);
    arr = holder;
  } else {
    holder = arr;
  }
  ImageView v;
  v.data = arr.data();
  v.height = static_cast<int>(arr.shape(0));
  v.width = static_cast<int>(arr.shape(1));
  v.channels = channels;
  v.depth = depth;
  v.stride_bytes = arr.ndim() >= 1 && arr.shape(0) > 0 ? arr.strides(0) : item * channels * arr.shape(1);
  if (v.width == 0 || v.height == 0) v.data = nullptr;
  return v;
}

inline py::dtype image_dtype(const Image& img) {
  return img.depth == PixelDepth::k8U ? py::dtype::of<std::uint8_t>() : py::dtype::of<std::uint16_t>();
}

inline std::vector<py::ssize_t> image_shape(const Image& img) {
  if (img.channels == 1) return {img.height, img.width};
  return {img.height, img.width, img.channels};
}

inline std::vector<py::ssize_t> image_strides(const Image& img) {
  const py::ssize_t bps = bytes_per_sample(img.depth);
  if (img.channels == 1) return {img.stride_bytes(), bps};
  return {img.stride_bytes(), bps * img.channels, bps};
}

// Moves an Image into a numpy array that owns it (no pixel copy).
inline py::array image_to_numpy(Image&& img) {
  auto* owned = new Image(std::move(img));
  py::capsule base(owned, [](void* p) { delete static_cast<Image*>(p); });
  return py::array(image_dtype(*owned), image_shape(*owned), image_strides(*owned), owned->bytes.data(), base);
}

// A numpy view of an Image that lives inside the Python object `parent`.
inline py::array image_view_numpy(const Image& img, py::handle parent) {
  return py::array(image_dtype(img), image_shape(img), image_strides(img), img.bytes.data(), parent);
}

// A list of references into a vector owned by `parent` (no copies; each element
// keeps `parent` alive).
template <typename T>
py::list ref_list(const std::vector<T>& v, py::handle parent) {
  py::list out;
  for (const T& x : v) out.append(py::cast(&x, py::return_value_policy::reference_internal, parent));
  return out;
}

// Keyword-argument constructor for a plain struct: T() then setattr per keyword,
// so every field is a keyword and an unknown one raises AttributeError.
template <typename T, typename Class>
void def_kwargs_init(Class& cls) {
  cls.def(py::init([](const py::kwargs& kw) {
            T value{};
            py::object ref = py::cast(&value, py::return_value_policy::reference);
            for (const auto& item : kw) py::setattr(ref, item.first, item.second);
            return value;
          }),
          "Every field may be given as a keyword argument; the others keep their defaults.");
}

inline std::string fmt_vec(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(6);
  os << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  os << "]";
  return os.str();
}

// A Python callable usable from any C++ thread: takes the GIL to call (and to be
// released); an exception it raises is reported as unraisable instead of
// unwinding through C++ worker threads.
template <typename... Args>
std::function<void(Args...)> threadsafe_callback(const py::object& f) {
  if (f.is_none()) return {};
  std::shared_ptr<py::object> held(new py::object(f), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
  return [held](Args... args) {
    py::gil_scoped_acquire gil;
    try {
      (*held)(args...);
    } catch (py::error_already_set& e) {
      e.discard_as_unraisable("vlcloc progress callback");
    }
  };
}

inline std::vector<LampObservation> observations_from(const py::sequence& seq) {
  std::vector<LampObservation> out;
  out.reserve(py::len(seq));
  for (const auto& o : seq) out.push_back(o.cast<const LampObservation&>());
  return out;
}

inline Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows3(
    const std::vector<Eigen::Vector3d>& v) {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> out(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return out;
}

// A numpy image copied into an Image (for calls that keep or write it).
inline Image image_from_numpy(const py::object& obj) {
  py::array holder;
  const ImageView v = numpy_to_view(obj, holder);
  Image img(v.width, v.height, v.channels, v.depth);
  const auto row_bytes = static_cast<std::size_t>(img.stride_bytes());
  for (int y = 0; y < v.height; ++y) std::memcpy(img.row(y), v.row(y), row_bytes);
  return img;
}

}  // namespace vlcloc::python
