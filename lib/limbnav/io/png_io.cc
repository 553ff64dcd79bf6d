#include "limbnav/io/png_io.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {

void WritePng16(const std::filesystem::path& path,
                const cv::Mat& image_u16,
                int compression) {
  LIMBNAV_REQUIRE(image_u16.type() == CV_16UC1,
                  path.string() << ": expected a 16-bit single-channel image");
  std::vector<uchar> bytes;
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, compression};
  LIMBNAV_REQUIRE(cv::imencode(".png", image_u16, bytes, params),
                  path.string() << ": PNG encoding failed");
  WriteFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

namespace {

// A PNG's signature and IHDR chunk (bytes 0-7 and 12-15), and the size it
// declares (bytes 16-23, big-endian) against kMaxPngSidePx. Anything else
// is refused before decoding: cv::imdecode picks its decoder from the
// content, and some of Debian's (GDCM, for DICOM) abort the process on a
// malformed file instead of failing (fuzz/ found one: a file with a broken
// PNG signature and "DICM" inside, tests/fuzz_regressions/png/).
void CheckPngHeaderSize(const std::string& bytes,
                        const std::filesystem::path& path) {
  static const char kSignature[] = "\x89PNG\r\n\x1a\n";
  LIMBNAV_REQUIRE(bytes.size() >= 24 &&
                      bytes.compare(0, 8, kSignature, 8) == 0 &&
                      bytes.compare(12, 4, "IHDR") == 0,
                  path.string() << ": not a PNG file (no PNG signature and "
                                   "IHDR header); limbnav reads PNG images "
                                   "only");
  auto be32 = [&](std::size_t at) {
    uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    }
    return v;
  };
  const uint32_t width = be32(16), height = be32(20);
  LIMBNAV_REQUIRE(width <= kMaxPngSidePx && height <= kMaxPngSidePx,
                  path.string() << ": " << width << " x " << height
                                << " px, larger than the " << kMaxPngSidePx
                                << " x " << kMaxPngSidePx
                                << " px limbnav reads; refused before "
                                   "decoding");
}

}  // namespace

cv::Mat ReadPng16(const std::filesystem::path& path) {
  {
    // The header alone first: a huge file is refused without reading it.
    std::ifstream in(path, std::ios::binary);
    LIMBNAV_REQUIRE(in.good(), path.string() << ": cannot open the image");
    std::string header(24, '\0');
    in.read(header.data(), 24);
    header.resize(
        static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
    CheckPngHeaderSize(header, path);
  }
  const std::string bytes = ReadFileToString(path);
  CheckPngHeaderSize(bytes, path);  // the file may have changed since
  // The header check above refuses an empty file too, on which
  // cv::imdecode throws its own assertion (fuzz/ found it).
  const std::vector<uchar> buffer(bytes.begin(), bytes.end());
  cv::Mat image = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  LIMBNAV_REQUIRE(!image.empty(), path.string() << ": not a readable image");
  LIMBNAV_REQUIRE(image.channels() == 1,
                  path.string() << ": expected a single-channel image, got "
                                << image.channels() << " channels");
  if (image.depth() == CV_8U) image.convertTo(image, CV_16U);
  LIMBNAV_REQUIRE(image.type() == CV_16UC1,
                  path.string() << ": unsupported pixel type");
  return image;
}

}  // namespace limbnav
