#include "limbnav/io/png_io.h"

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

cv::Mat ReadPng16(const std::filesystem::path& path) {
  const std::string bytes = ReadFileToString(path);
  // cv::imdecode throws its own assertion on an empty buffer (fuzz/ found it).
  LIMBNAV_REQUIRE(!bytes.empty(), path.string() << ": empty file, not an image");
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
