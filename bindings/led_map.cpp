// Python bindings of include/vlcloc/led_map.hpp: Lamp and LedMap.
#include "bind.hpp"

#include <vlcloc/attitude.hpp>
#include <vlcloc/camera.hpp>
#include <vlcloc/conic.hpp>
#include <vlcloc/conic_fit.hpp>
#include <vlcloc/led_map.hpp>
#include <vlcloc/observation.hpp>
#include <vlcloc/pose.hpp>

#include <optional>

namespace vlcloc::python {

void bind_led_map(py::module_& m) {
  // ---- LED map ---------------------------------------------------------------------
  py::class_<Lamp>(m, "Lamp", "A ceiling lamp: a horizontal disk facing down, PWM-modulated.")
      .def(py::init([](std::string id, const Eigen::Vector3d& position_m, double radius_m, double f, double duty,
                       bool surveyed) { return Lamp{std::move(id), position_m, radius_m, f, duty, surveyed}; }),
           py::arg("id") = "", py::arg("position_m") = Eigen::Vector3d(Eigen::Vector3d::Zero()),
           py::arg("radius_m") = 0.0, py::arg("frequency_hz") = 0.0, py::arg("duty_cycle") = 0.5,
           py::arg("surveyed") = true)
      .def_readwrite("id", &Lamp::id)
      .def_readwrite("position_m", &Lamp::position_m, "Centre of the emitting disk, map frame, metres.")
      .def_readwrite("radius_m", &Lamp::radius_m, "Disk radius, metres.")
      .def_readwrite("frequency_hz", &Lamp::frequency_hz, "PWM frequency.")
      .def_readwrite("duty_cycle", &Lamp::duty_cycle, "Fraction of each period the lamp is on.")
      .def_readwrite("surveyed", &Lamp::surveyed,
                     "leds.yaml `surveyed` (default True): the position is measured; False: a rough prior a survey "
                     "may move. Localization ignores it.")
      .def(
          "validate", [](const Lamp& l) { return validate(l); }, "What is wrong with the lamp, or None.")
      .def("__repr__", [](const Lamp& l) {
        std::ostringstream os;
        os << "Lamp(id='" << l.id << "', position=" << fmt_vec(l.position_m) << ", radius=" << l.radius_m
           << ", frequency_hz=" << l.frequency_hz << ", duty_cycle=" << l.duty_cycle << ")";
        return os.str();
      });

  py::class_<LedMap>(m, "LedMap", "The LED map (leds.yaml). `lamps` returns a copy: assign a whole list to change it.")
      .def(py::init([](const std::vector<Lamp>& lamps, double map_north_rad) {
             return LedMap{map_north_rad, lamps};
           }),
           py::arg("lamps") = std::vector<Lamp>{}, py::arg("map_north_rad") = 0.0)
      .def_readwrite("map_north_rad", &LedMap::map_north_rad, "Bearing of the map's +Y axis from north, eastward +.")
      .def_readwrite("lamps", &LedMap::lamps, "The lamps (a copy; assign a list to replace).")
      .def("index_of", &LedMap::index_of, py::arg("id"), "Index of the lamp with this id, or None.")
      .def(
          "find",
          [](const LedMap& mp, const std::string& id) -> std::optional<Lamp> {
            const Lamp* l = mp.find(id);
            if (!l) return std::nullopt;
            return *l;
          },
          py::arg("id"), "The lamp with this id (a copy), or None.")
      .def(
          "validate", [](const LedMap& mp) { return validate(mp); }, "The first problem of the map, or None.")
      .def("__len__", [](const LedMap& mp) { return mp.lamps.size(); })
      .def("__repr__", [](const LedMap& mp) {
        std::ostringstream os;
        os << "LedMap(" << mp.lamps.size() << " lamps, map_north_rad=" << mp.map_north_rad << ")";
        return os.str();
      });
}

}  // namespace vlcloc::python
