// Calibration files (io/calibration.h, what every estimating stage reads):
// the text parses into a checked calibration or is refused with
// limbnav::Error; an accepted one survives CalibrationToYaml ->
// ParseCalibration with the same text written again.
#include <string>

#include "fuzz/fuzz_util.h"
#include "limbnav/io/calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace limbnav;
  SensorCalibration calibration;
  if (!fuzz::Accepts([&] {
        calibration =
            ParseCalibration(fuzz::AsText(data, size), "calibration.yaml");
      })) {
    return 0;
  }
  const std::string yaml = CalibrationToYaml(calibration);
  const SensorCalibration again = ParseCalibration(yaml, "round-trip.yaml");
  LIMBNAV_FUZZ_CHECK(CalibrationToYaml(again) == yaml);
  return 0;
}
