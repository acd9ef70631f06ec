// `roughscan stripe` on images written to disk: known sub-pixel stripe columns, laser-off
// background subtraction, windows, any image size, and one-line errors for bad input.
#include "app/verb_stripe.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "app/verbs.hpp"

namespace roughscan::app {
namespace {

namespace fs = std::filesystem;

// Row r holds a Gaussian red stripe (sigma 1.5 px, peak 200) at column centre(r); a grey
// background of 40 plus, when `distractor`, a bright red blob at columns 5..9.
cv::Mat StripeImage(int width, int height, double (*centre)(int), bool stripe, bool distractor) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(40, 40, 40));
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      double red = 40;
      if (stripe) red += 200 * std::exp(-0.5 * std::pow((c - centre(r)) / 1.5, 2));
      if (distractor && c >= 5 && c <= 9) red = 250;
      img.at<cv::Vec3b>(r, c)[2] = cv::saturate_cast<uchar>(red);
    }
  return img;
}

double Slanted(int r) { return 20.3 + 0.37 * r; }

class StripeVerbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("roughscan_stripe_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Save(const std::string& name, const cv::Mat& img) {
    const std::string p = (dir_ / name).string();
    EXPECT_TRUE(cv::imwrite(p, img));
    return p;
  }
  // Runs through CLI11; returns the exit code, fills the CSV rows (row -> col, conf).
  int Run(std::vector<std::string> args, std::string& out, std::string& err) {
    CLI::App root;
    VerbAction action;
    AddStripeVerb(root, action);
    std::vector<const char*> argv{"roughscan", "stripe"};
    for (const auto& a : args) argv.push_back(a.c_str());
    try {
      root.parse(static_cast<int>(argv.size()), argv.data());
    } catch (const CLI::ParseError& e) {
      err = e.what();
      return 2;
    }
    std::ostringstream captured;
    auto* old = std::cout.rdbuf(captured.rdbuf());
    int code = 1;
    try {
      code = action();
    } catch (const InputError& e) {
      err = e.what();
      code = 2;
    }
    std::cout.rdbuf(old);
    out = captured.str();
    return code;
  }
  struct Row {
    int row;
    double col;  // NaN when empty
    double conf;
  };
  static std::vector<Row> Parse(const std::string& csv) {
    std::istringstream in(csv);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "row,col_px,confidence");
    std::vector<Row> rows;
    while (std::getline(in, line)) {
      Row r{};
      const auto a = line.find(','), b = line.rfind(',');
      r.row = std::stoi(line.substr(0, a));
      const std::string col = line.substr(a + 1, b - a - 1);
      r.col = col.empty() ? std::nan("") : std::stod(col);
      r.conf = std::stod(line.substr(b + 1));
      rows.push_back(r);
    }
    return rows;
  }
  fs::path dir_;
};

TEST_F(StripeVerbTest, FindsSubPixelColumnsOnEveryRow) {
  const std::string img = Save("stripe.png", StripeImage(100, 60, Slanted, true, false));
  for (const char* kind : {"max", "parabola", "gaussian", "centroid"}) {
    std::string out, err;
    ASSERT_EQ(Run({img, "--extraction", kind}, out, err), 0) << err;
    const auto rows = Parse(out);
    ASSERT_EQ(rows.size(), 60u);
    // Whole pixels for max; the parabola's bias on a Gaussian, 8-bit rounding otherwise.
    const std::string k = kind;
    const double tol = k == "max" ? 0.51 : k == "parabola" ? 0.12 : 0.06;
    for (const auto& r : rows) {
      EXPECT_NEAR(r.col, Slanted(r.row), tol) << kind << " row " << r.row;
      EXPECT_GT(r.conf, 0.5);
    }
  }
}

TEST_F(StripeVerbTest, BackgroundRemovesDistractorsAndBlankRowsAreEmpty) {
  // Without the background the bright blob wins; with it only the stripe remains.
  const std::string on = Save("on.png", StripeImage(80, 20, Slanted, true, true));
  const std::string off = Save("off.png", StripeImage(80, 20, Slanted, false, true));
  std::string out, err;
  ASSERT_EQ(Run({on}, out, err), 0);
  for (const auto& r : Parse(out)) EXPECT_LE(r.col, 9.0);
  ASSERT_EQ(Run({on, "--background", off, "--extraction", "gaussian"}, out, err), 0) << err;
  for (const auto& r : Parse(out)) EXPECT_NEAR(r.col, Slanted(r.row), 0.08);
  // The laser-off image against itself: no stripe anywhere.
  ASSERT_EQ(Run({off, "--background", off}, out, err), 0);
  for (const auto& r : Parse(out)) {
    EXPECT_TRUE(std::isnan(r.col));
    EXPECT_EQ(r.conf, 0.0);
  }
}

TEST_F(StripeVerbTest, WindowAndLargeImages) {
  const std::string img =
      Save("big.jpg", StripeImage(
                          2000, 1500, [](int r) { return 900.0 + 0.1 * r; }, true, false));
  std::string out, err;
  ASSERT_EQ(Run({img, "--window", "800,100,400,50", "--extraction", "parabola"}, out, err), 0)
      << err;
  const auto rows = Parse(out);
  ASSERT_EQ(rows.size(), 50u);
  EXPECT_EQ(rows.front().row, 100);
  for (const auto& r : rows) EXPECT_NEAR(r.col, 900.0 + 0.1 * r.row, 0.15);  // JPEG noise
}

TEST_F(StripeVerbTest, BadInputIsOneLineAndExitTwo) {
  std::string out, err;
  const std::string missing = (dir_ / "none.png").string();
  EXPECT_EQ(Run({missing}, out, err), 2);
  EXPECT_EQ(err, missing + ": image file not found");
  const std::string corrupt = (dir_ / "corrupt.png").string();
  std::ofstream(corrupt) << "\x89PNG\r\n\x1a\n this is not a png";
  EXPECT_EQ(Run({corrupt}, out, err), 2);
  EXPECT_EQ(err, corrupt + ": cannot decode image (corrupt or unsupported format)");
  const std::string a = Save("a.png", StripeImage(40, 30, Slanted, true, false));
  const std::string b = Save("b.png", StripeImage(41, 30, Slanted, false, false));
  EXPECT_EQ(Run({a, "--background", b}, out, err), 2);
  EXPECT_EQ(err, b + ": background is 41x30 but " + a + " is 40x30");
  EXPECT_EQ(Run({a, "--window", "39,0,10,10"}, out, err), 2);
  EXPECT_EQ(
      err,
      "--window: stripe window '39,0,10,10' leaves less than 3x1 pixels inside the 40x30 image");
  EXPECT_EQ(Run({a, "--window", "1,2"}, out, err), 2);
  EXPECT_EQ(Run({a, "--extraction", "brightest"}, out, err), 2);
  EXPECT_EQ(err.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace roughscan::app
