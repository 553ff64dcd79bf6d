// frames.csv (io/frames_csv.h): the knowledge columns every estimating
// stage reads, and the truth columns statistics read, through the readers'
// own entry points (they take a path, so the input goes to a scratch file).
#include <cmath>

#include "fuzz/fuzz_util.h"
#include "limbnav/io/frames_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace limbnav;
  const auto& path = fuzz::WriteScratch(data, size, "_frames.csv");
  fuzz::Accepts([&] {
    const auto frames = ReadFrameKnowledge(path);
    // The header's promise: strictly increasing frame numbers and times.
    for (size_t i = 1; i < frames.size(); ++i) {
      LIMBNAV_FUZZ_CHECK(frames[i].frame > frames[i - 1].frame);
      LIMBNAV_FUZZ_CHECK(frames[i].t_s > frames[i - 1].t_s);
    }
  });
  fuzz::Accepts([&] {
    if (FramesCsvHasTruth(path)) ReadFrameTruth(path);
  });
  return 0;
}
