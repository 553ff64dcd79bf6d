// 16-bit grayscale PNG images (the STR's DN values, one channel).
#ifndef LIMBNAV_IO_PNG_IO_H_
#define LIMBNAV_IO_PNG_IO_H_

#include <filesystem>
#include <opencv2/core.hpp>

namespace limbnav {

// Writes a CV_16UC1 image as a 16-bit PNG, atomically. compression 0-9
// (1 is fast and still lossless).
void WritePng16(const std::filesystem::path& path,
                const cv::Mat& image_u16,
                int compression = 1);
// The largest image side read [px]: a larger PNG (the STR's detector is
// 1024 x 1024 px) is refused from its header, before it is decoded into
// memory (8192 x 8192 x 16 bit is 128 MiB).
constexpr int kMaxPngSidePx = 8192;

// Reads a PNG as CV_16UC1 (8-bit files are widened). Throws Error naming
// the path if it is missing, not an image, not single-channel, or larger
// than kMaxPngSidePx on a side.
cv::Mat ReadPng16(const std::filesystem::path& path);

}  // namespace limbnav

#endif  // LIMBNAV_IO_PNG_IO_H_
