// Fuzz target: leds.yaml through load_led_map. Accepts only a validated map (unique
// ids, finite positions, radius > 0, ...) or a DatasetError.
#include "fuzz_support.hpp"

#include <vlcloc/dataset.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vlcloc::fuzz::scratch_dir() / "leds.yaml";
  vlcloc::fuzz::write_bytes(path, data, size);
  try {
    const vlcloc::LedMap map = vlcloc::load_led_map(path.string());
    vlcloc::fuzz::check_map(map);
  } catch (const vlcloc::DatasetError& e) {
    vlcloc::fuzz::require(e.file == path.string(), "DatasetError names another file");
  }
  return 0;
}
