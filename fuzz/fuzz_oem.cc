// CCSDS OEM files (io/oem.h): read (a path: the input goes to a scratch
// file) or refused with limbnav::Error; accepted states are finite.
#include "fuzz/fuzz_util.h"
#include "limbnav/io/oem.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace limbnav;
  const auto& path = fuzz::WriteScratch(data, size, ".oem");
  fuzz::Accepts([&] {
    const OemMessage message = ReadOem(path);
    for (const OemState& s : message.states) {
      LIMBNAV_FUZZ_CHECK(s.r_km.allFinite() && s.v_kms.allFinite());
    }
  });
  return 0;
}
