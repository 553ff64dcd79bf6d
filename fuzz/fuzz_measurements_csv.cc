// measurements.csv: the contract reader (io/measurements_csv.h, text) and
// the process stage's reader of its own file (pipeline/measurements_io.h,
// a path: the input goes to a scratch file), which `filter`, `batch` and
// `montecarlo` read.
#include "fuzz/fuzz_util.h"
#include "limbnav/io/measurements_csv.h"
#include "limbnav/pipeline/measurements_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace limbnav;
  fuzz::Accepts([&] {
    ParseMeasurementsCsv(fuzz::AsText(data, size), "measurements.csv");
  });
  const auto& path = fuzz::WriteScratch(data, size, "_measurements.csv");
  fuzz::Accepts([&] { ReadLimbMeasurementsCsv(path); });
  return 0;
}
