#include "limbnav/io/png_io.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "limbnav/util/error.h"
#include "limbnav/util/file.h"

namespace limbnav {
namespace {

TEST(Png, SixteenBitRoundTripIsLossless) {
  cv::Mat image(37, 53, CV_16UC1);
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c)
      image.at<uint16_t>(r, c) =
          static_cast<uint16_t>((r * 997 + c * 61) % 65536);
  const auto path = std::filesystem::temp_directory_path() /
                    ("limbnav_png_" + std::to_string(::getpid()) + ".png");
  WritePng16(path, image);
  const cv::Mat back = ReadPng16(path);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(image, back, cv::NORM_INF), 0.0);
  std::filesystem::remove(path);
}

TEST(Png, CorruptFileIsAnError) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("limbnav_png_bad_" + std::to_string(::getpid()) + ".png");
  WriteFileAtomic(path, "not a png at all");
  EXPECT_THROW(ReadPng16(path), Error);
  std::filesystem::remove(path);
  EXPECT_THROW(ReadPng16(path), Error);
}

// Only PNG files reach the decoder: a valid image in another format (BMP,
// which cv::imdecode would decode), and the fuzz input on which Debian's
// GDCM decoder aborted the process (a broken PNG signature, "DICM"
// inside), are refused with a message naming the file.
TEST(Png, OnlyPngFilesAreDecoded) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto bmp = dir / ("limbnav_png_bmp_" + std::to_string(::getpid()) + ".png");
  std::vector<uchar> bytes;
  ASSERT_TRUE(cv::imencode(".bmp", cv::Mat(8, 8, CV_8UC1, cv::Scalar(7)), bytes));
  WriteFileAtomic(bmp, std::string(bytes.begin(), bytes.end()));
  ASSERT_FALSE(cv::imdecode(bytes, cv::IMREAD_UNCHANGED).empty());
  try {
    ReadPng16(bmp);
    ADD_FAILURE() << "a BMP file was read as an image";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a PNG file"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(bmp.string()), std::string::npos);
  }
  std::filesystem::remove(bmp);
  // tests/fuzz_regressions/png/broken_signature_dicm_inside.png
  static const unsigned char kDicm[] = {
      0x89, 0x50, 0x4e, 0x47, 0xff, 0xff, 0xff, 0xfe, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x6a, 0x50, 0x20, 0x20, 0x0d, 0x0a,
      0x87, 0x0a, 0x00, 0x00, 0x00, 0x21, 0x00, 0x00, 0x00, 0x00, 0x5d, 0x00,
      0x20, 0x00, 0x00, 0x00, 0x43, 0x49, 0x95, 0x20, 0x0c, 0x81, 0xdb, 0x97,
      0x00, 0x12, 0xa9, 0xec, 0x81, 0x89, 0xa9, 0xf9, 0x14, 0x1b, 0x5b, 0xfb,
      0x19, 0x2e, 0xae, 0x6e, 0x1e, 0x44, 0x54, 0x45, 0x44, 0x6c, 0x03, 0x10,
      0xe1, 0x7b, 0xaa, 0x72, 0x5c, 0x49, 0x74, 0x61, 0x00, 0x00, 0x61, 0x00,
      0x00, 0x4e, 0x4d, 0x54, 0x46, 0x02, 0x84, 0x08, 0x02, 0x00, 0x00, 0x00,
      0x26, 0x93, 0x09, 0x29, 0x00, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
      0xff, 0xff, 0xff, 0xff, 0x00, 0x00, 0x29, 0x49, 0x44, 0x41, 0x54, 0x78,
      0xda, 0x0d, 0xc7, 0x31, 0x01, 0x00, 0x00, 0xa9, 0x44, 0x49, 0x43, 0x4d,
      0xfb, 0x19,
  };
  const auto dicm = dir / ("limbnav_png_dicm_" + std::to_string(::getpid()) + ".png");
  WriteFileAtomic(dicm, std::string(reinterpret_cast<const char*>(kDicm), sizeof(kDicm)));
  EXPECT_THROW(ReadPng16(dicm), Error);
  std::filesystem::remove(dicm);
}

}  // namespace
}  // namespace limbnav
