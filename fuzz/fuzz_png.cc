// PNG images (io/png_io.h, the detector images `process` reads): any file
// is read as a single-channel 16-bit image or refused with limbnav::Error.
#include <opencv2/core.hpp>

#include "fuzz/fuzz_util.h"
#include "limbnav/io/png_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace limbnav;
  const auto& path = fuzz::WriteScratch(data, size, ".png");
  fuzz::Accepts([&] {
    const cv::Mat image = ReadPng16(path);
    LIMBNAV_FUZZ_CHECK(image.type() == CV_16UC1);
    LIMBNAV_FUZZ_CHECK(!image.empty());
  });
  return 0;
}
