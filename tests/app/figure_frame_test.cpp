// app/figure_frame.hpp: the image is copied unchanged inside the frame, the canvas grows by
// the title band and the legend/axes band, and the 1 m scale bar is exactly 1 m of the
// view long (counted in black pixels on its row).
#include "app/figure_frame.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "io/png_write.hpp"

namespace roughscan::app {
namespace {

TEST(FigureFrameTest, KeepsTheImageAndDrawsAOneMetreBar) {
  cv::Mat image(100, 600, CV_8UC3, cv::Scalar(10, 200, 30));
  const TopViewScale scale{.x0_m = 0.0, .y0_m = -1.0, .metres_per_px = 0.02};  // 50 px per m
  const cv::Mat f = FramedFigure(image, "title", {{cv::Scalar(0, 0, 255), "trajectory"}}, scale);
  ASSERT_EQ(f.type(), CV_8UC3);
  EXPECT_EQ(f.rows, 44 + 100 + 64);  // title band (taller with a y label), image, axes+legend
  EXPECT_EQ(f.cols, 600 + 40 + 8);
  // The image, unchanged, at (40, 44).
  cv::Mat inner = f(cv::Rect(40, 44, 600, 100)), diff;
  cv::absdiff(inner, image, diff);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0);
  // The scale bar: a filled black run 50 px long ending at x = cols - 50 on row 13.
  int black = 0;
  for (int x = 0; x < f.cols; ++x) black += f.at<cv::Vec3b>(13, x) == cv::Vec3b(0, 0, 0);
  EXPECT_GE(black, 50);
  EXPECT_LE(black, 51 + 12);  // the bar, plus any glyph of the title on that row
  EXPECT_EQ(f.at<cv::Vec3b>(13, f.cols - 50 - 25), cv::Vec3b(0, 0, 0));
  // A view that is not metric has no axes band.
  const cv::Mat plain = FramedFigure(image, "title", {});
  EXPECT_EQ(plain.rows, 100 + 30 + 32);
}

// WritePngFile: the encoder's bytes under the final name through the run's atomic writer
// (no temporary left), and a failed write names the file.
TEST(FigureFrameTest, WritePngFileWritesTheEncodedBytesAndAFailedWriteNamesTheFile) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "roughscan_write_png_file_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  cv::Mat image(9, 13, CV_8UC3);
  cv::randu(image, 0, 255);
  const fs::path file = dir / "a.png";
  WritePngFile(file.string(), image);
  ASSERT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
  std::ifstream in(file, std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, io::EncodePng(image));
  const std::string missing = (dir / "no_such_dir" / "b.png").string();
  try {
    WritePngFile(missing, image);
    FAIL() << "no error for " << missing;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roughscan::app
