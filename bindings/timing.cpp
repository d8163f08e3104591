// vlcloc._core._timing: C++ timing loops over the same calls the bindings make,
// so benchmarks/python_overhead.py compares Python and C++ on the same data in
// one process (medians of batches, steady_clock).
#include "bind.hpp"

#include <vlcloc/decoder.hpp>
#include <vlcloc/solvers/exact.hpp>

#include <chrono>

namespace vlcloc::python {

namespace {

using Clock = std::chrono::steady_clock;

// Tells the compiler memory may have changed, so a loop-invariant call is redone.
inline void clobber() noexcept {
#if defined(__GNUC__) || defined(__clang__)
  asm volatile("" : : : "memory");
#endif
}

}  // namespace

void bind_timing(py::module_& m) {
  auto t = m.def_submodule("_timing", "C++ timing loops for benchmarks/python_overhead.py (not API).");
  t.def(
      "two_lamp_exact_ns",
      [](const Eigen::Matrix3d& K, const LampObservation& a, const LampObservation& b, const AttitudeMeasurement& att,
         const ExactOptions& opt, int batches, int calls_per_batch) {
        std::vector<double> per_call_ns;
        volatile double sink = 0.0;
        py::gil_scoped_release release;
        const std::array<LampObservation, 2> two{a, b};
        for (int k = 0; k < batches; ++k) {
          const auto t0 = Clock::now();
          for (int i = 0; i < calls_per_batch; ++i) {
            clobber();
            const ExactSolution s = solve_two_lamp_exact(K, two, att, opt);
            sink = sink + s.map_from_cam.t.x();
          }
          per_call_ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() /
                                calls_per_batch);
        }
        (void)sink;
        return per_call_ns;
      },
      py::arg("K"), py::arg("a"), py::arg("b"), py::arg("attitude"), py::arg("options"), py::arg("batches"),
      py::arg("calls_per_batch"), "Per-call ns of solve_two_lamp_exact, one value per batch.");
  t.def(
      "decode_ms",
      [](const StripeDecoder& d, const py::object& image, int repeats) {
        py::array holder;
        const ImageView v = numpy_to_view(image, holder);
        std::vector<double> ms;
        std::size_t lamps = 0;
        py::gil_scoped_release release;
        for (int k = 0; k < repeats; ++k) {
          const auto t0 = Clock::now();
          const DecodeResult r = d.decode(v);
          ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
          lamps += r.lamps.size();
        }
        (void)lamps;
        return ms;
      },
      py::arg("decoder"), py::arg("image"), py::arg("repeats"), "Wall ms of each StripeDecoder.decode call in C++.");
}

}  // namespace vlcloc::python
