// io::EncodePng / WritePng (io/png_write.hpp) against OpenCV's PNG decoder: every pixel back
// for grey, BGR and BGRA; the same bytes for the same pixels. (Writing them to a file:
// app::WritePngFile, tests/app/figure_frame_test.cpp.)
#include "io/png_write.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

namespace roughscan::io {
namespace {

cv::Mat RandomImage(int type, std::uint32_t seed) {
  cv::Mat m(37, 53, type);  // odd sizes: no row padding assumption
  std::mt19937 rng(seed);
  for (int r = 0; r < m.rows; ++r)
    for (std::size_t c = 0; c < m.cols * m.elemSize(); ++c) m.ptr<unsigned char>(r)[c] = rng() & 0xff;
  return m;
}

TEST(PngWriteTest, EveryPixelDecodesBackForGreyBgrAndBgra) {
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4}) {
    SCOPED_TRACE(type);
    const cv::Mat image = RandomImage(type, 7u + static_cast<std::uint32_t>(type));
    const std::vector<unsigned char> png = EncodePng(image);
    const cv::Mat back = cv::imdecode(png, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), image.type());
    ASSERT_EQ(back.size(), image.size());
    EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);
  }
}

TEST(PngWriteTest, AViewIntoALargerImageIsEncodedAsItsOwnPixels) {
  const cv::Mat big = RandomImage(CV_8UC3, 3);
  const cv::Mat view = big(cv::Rect(5, 4, 20, 11));  // not continuous
  const cv::Mat back = cv::imdecode(EncodePng(view), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::norm(back, view, cv::NORM_INF), 0.0);
}

TEST(PngWriteTest, TheSamePixelsGiveTheSameBytes) {
  const cv::Mat image = RandomImage(CV_8UC3, 11);
  EXPECT_EQ(EncodePng(image), EncodePng(image.clone()));
}

TEST(PngWriteTest, OtherTypesAndEmptyImagesAreRefused) {
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_16UC1, cv::Scalar(1))), std::invalid_argument);
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_32FC3)), std::invalid_argument);
  EXPECT_THROW(EncodePng(cv::Mat()), std::invalid_argument);
}

}  // namespace
}  // namespace roughscan::io
