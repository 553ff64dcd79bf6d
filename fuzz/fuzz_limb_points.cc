// Limb-point files of `limbnav locate` (opnav/locate.h): parsed, then
// located with the default AASTR-like camera as the command does. Whatever
// the points, Locate returns a status; an "ok" result is finite.
#include "fuzz/fuzz_util.h"
#include "limbnav/opnav/locate.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace limbnav;
  static const LocateOptions options;
  LimbPointsFile points;
  if (!fuzz::Accepts([&] {
        points = ParseLimbPointsCsv(fuzz::AsText(data, size), "points.csv");
      })) {
    return 0;
  }
  fuzz::Accepts([&] {
    const LocateResult result = Locate(points, options);
    if (result.ok()) {
      LIMBNAV_FUZZ_CHECK(result.moon_in_cam_km.allFinite());
      LIMBNAV_FUZZ_CHECK(result.cov_moon_in_cam_km2.allFinite());
    }
    (void)result.ToJson();
  });
  return 0;
}
