// `roughscan stripe` on images written to disk: known sub-pixel stripe columns, laser-off
// background subtraction, windows, any image size, and one-line errors for bad input.
#include "app/verb_stripe.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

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
  for (const char* kind : {"max", "parabola", "gaussian", "centroid", "flanks", "cog"}) {
    std::string out, err;
    ASSERT_EQ(Run({img, "--extraction", kind}, out, err), 0) << err;
    const auto rows = Parse(out);
    ASSERT_EQ(rows.size(), 60u);
    // Whole pixels for max; the parabola's bias on a Gaussian; cog's band (20-50 % of the
    // top) spans under 1 px of this narrow (sigma 1.5 px) line's flank and aliases by up to
    // 0.1 px; 8-bit rounding otherwise.
    const std::string k = kind;
    const double tol = k == "max"                      ? 0.51
                       : k == "parabola" || k == "cog" ? 0.12
                       : k == "flanks"                 ? 0.08
                                                       : 0.06;
    for (const auto& r : rows) {
      EXPECT_NEAR(r.col, Slanted(r.row), tol) << kind << " row " << r.row;
      EXPECT_GT(r.conf, 0.5);
    }
  }
  // The default extraction is cog.
  std::string with_default, with_cog, err;
  ASSERT_EQ(Run({img}, with_default, err), 0) << err;
  ASSERT_EQ(Run({img, "--extraction", "cog"}, with_cog, err), 0) << err;
  EXPECT_EQ(with_default, with_cog);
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
  EXPECT_EQ(out, "") << "no CSV header before the error";
  const std::string corrupt = (dir_ / "corrupt.png").string();
  std::ofstream(corrupt) << "\x89PNG\r\n\x1a\n this is not a png";
  EXPECT_EQ(Run({corrupt}, out, err), 2);
  // libpng's own message, and not its lines on stderr (tests/app/cli_test.cpp).
  EXPECT_EQ(err.rfind(corrupt + ": cannot decode image (a corrupt or truncated PNG: ", 0), 0u)
      << err;
  const std::string a = Save("a.png", StripeImage(40, 30, Slanted, true, false));
  const std::string b = Save("b.png", StripeImage(41, 30, Slanted, false, false));
  EXPECT_EQ(Run({a, "--background", b}, out, err), 2);
  EXPECT_EQ(err, b + ": background is 41x30 but " + a + " is 40x30");
  EXPECT_EQ(Run({a, "--window", "39,0,10,10"}, out, err), 2);
  EXPECT_EQ(err, a + ": --window: stripe window '39,0,10,10' leaves less than 3x1 pixels inside "
                     "the 40x30 image");
  EXPECT_EQ(out, "");
  EXPECT_EQ(Run({a, "--window", "1,2"}, out, err), 2);
  EXPECT_EQ(Run({a, "--extraction", "brightest"}, out, err), 2);
  EXPECT_EQ(err.find('\n'), std::string::npos);
}

TEST_F(StripeVerbTest, MismatchedPairsBayerOnColourAndWideStripesAreOneLineErrors) {
  std::string out, err;
  const cv::Mat colour = StripeImage(60, 30, Slanted, true, false);
  const std::string a = Save("a.png", colour);
  // A grey background for a colour image, a 16-bit background for an 8-bit image.
  cv::Mat grey, deep;
  cv::cvtColor(StripeImage(60, 30, Slanted, false, false), grey, cv::COLOR_BGR2GRAY);
  const std::string g = Save("grey.png", grey);
  EXPECT_EQ(Run({a, "--background", g}, out, err), 2);
  EXPECT_EQ(err, g + ": background has 1 channel(s) but " + a + " has 3");
  StripeImage(60, 30, Slanted, false, false).convertTo(deep, CV_16UC3, 257.0);
  const std::string d = Save("deep.png", deep);
  EXPECT_EQ(Run({a, "--background", d}, out, err), 2);
  EXPECT_EQ(err, d + ": background is 16-bit but " + a + " is 8-bit");
  // A Bayer pattern on a colour image.
  EXPECT_EQ(Run({a, "--bayer", "RGGB"}, out, err), 2);
  EXPECT_EQ(err, a + ": --bayer RGGB needs a single-channel raw image, got 3 channels");
  // A stripe wider than the window: a 30 px flat bar seen through a 20 px window.
  cv::Mat bar(30, 80, CV_8UC3, cv::Scalar(40, 40, 40)), dark = bar.clone();
  bar(cv::Rect(25, 0, 30, 30)).setTo(cv::Scalar(40, 40, 250));
  const std::string on = Save("bar.png", bar), off = Save("dark.png", dark);
  EXPECT_EQ(Run({on, "--background", off, "--window", "30,0,20,30"}, out, err), 2);
  EXPECT_EQ(err, on + ": the stripe is wider than the 20 px window on 30 of 30 rows (its "
                      "half-maximum run spans it); give a wider --window");
  // The same bar in a window that holds it is fine.
  EXPECT_EQ(Run({on, "--background", off, "--window", "10,0,60,30"}, out, err), 0) << err;
  for (const auto& r : Parse(out)) EXPECT_NEAR(r.col, 39.5, 0.05);
  // --frames that match nothing, and IMAGE with --frames.
  const std::string none = (dir_ / "nothing_*.png").string();
  EXPECT_EQ(Run({"--frames", none}, out, err), 2);
  EXPECT_EQ(err, none + ": --frames matches no file");
  EXPECT_EQ(Run({a, "--frames", none}, out, err), 2);
  EXPECT_EQ(err, "stripe: give either IMAGE or --frames, not both or neither");
  const std::string video = (dir_ / "missing.avi").string();
  EXPECT_EQ(Run({"--frames", video}, out, err), 2);
  EXPECT_EQ(err, video + ": video file not found");
}

TEST_F(StripeVerbTest, SixteenBitPngAndTiffGiveTheColumnsOfEightBit) {
  const cv::Mat img8 = StripeImage(100, 40, Slanted, true, false);
  cv::Mat img16;
  img8.convertTo(img16, CV_16UC3, 257.0);
  std::string out8, out16, err;
  ASSERT_EQ(Run({Save("s8.png", img8)}, out8, err), 0) << err;
  for (const char* name : {"s16.png", "s16.tif"}) {
    ASSERT_EQ(Run({Save(name, img16)}, out16, err), 0) << err;
    const auto a = Parse(out8), b = Parse(out16);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_NEAR(b[i].col, a[i].col, 1e-3) << name;
      EXPECT_NEAR(b[i].col, Slanted(b[i].row), 0.12) << name;  // the default cog (above)
    }
  }
}

TEST_F(StripeVerbTest, BayerMosaicsOfEveryLayoutDemosaicToTheStripe) {
  // A colour image with a red stripe, sampled into a one-channel mosaic of each layout:
  // the colour of pixel (r, c) is that of the layout's letter at (r % 2, c % 2).
  const cv::Mat colour = StripeImage(120, 40, Slanted, true, false);
  for (const std::string layout : {"RGGB", "BGGR", "GRBG", "GBRG"}) {
    cv::Mat raw(colour.size(), CV_8UC1);
    for (int r = 0; r < raw.rows; ++r)
      for (int c = 0; c < raw.cols; ++c) {
        const char letter = layout[2 * (r % 2) + c % 2];
        const int channel = letter == 'B' ? 0 : letter == 'G' ? 1 : 2;
        raw.at<std::uint8_t>(r, c) = colour.at<cv::Vec3b>(r, c)[channel];
      }
    std::string out, err;
    ASSERT_EQ(Run({Save("raw_" + layout + ".png", raw), "--bayer", layout}, out, err), 0) << err;
    const auto rows = Parse(out);
    ASSERT_EQ(rows.size(), 40u);
    // Demosaicing interpolates red from every other pixel: within a quarter pixel, but on
    // the first and last rows, which OpenCV fills from their neighbours. A wrong layout
    // reads green or blue (flat 40) and finds no stripe.
    for (const auto& r : rows)
      if (r.row > 0 && r.row + 1 < 40) {
        EXPECT_NEAR(r.col, Slanted(r.row), 0.25) << layout << " " << r.row;
      }
  }
}

TEST_F(StripeVerbTest, FramesGlobPatternVideoAndOutFolder) {
  // Three images whose stripes are 10 px apart.
  std::vector<std::string> files;
  for (int i = 0; i < 3; ++i) {
    cv::Mat img = StripeImage(80, 20, Slanted, false, false);
    for (int r = 0; r < 20; ++r)
      for (int c = 0; c < 80; ++c)
        img.at<cv::Vec3b>(r, c)[2] = cv::saturate_cast<uchar>(
            40 + 200 * std::exp(-0.5 * std::pow((c - Slanted(r) - 10 * i) / 1.5, 2)));
    char name[32];
    std::snprintf(name, sizeof name, "shot_%04d.png", i + 1);
    files.push_back(Save(name, img));
  }
  // A glob and a printf pattern: one CSV with a file column, rows in file order.
  for (const std::string& pattern :
       {(dir_ / "shot_*.png").string(), (dir_ / "shot_%04d.png").string()}) {
    std::string out, err;
    ASSERT_EQ(Run({"--frames", pattern, "--extraction", "gaussian"}, out, err), 0) << err;
    std::istringstream in(out);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "file,row,col_px,confidence");
    int n = 0;
    while (std::getline(in, line)) {
      const int i = n / 20, r = n % 20;
      ++n;
      ASSERT_EQ(line.substr(0, files[i].size() + 1), files[i] + ",") << pattern;
      const auto rows = Parse("row,col_px,confidence\n" + line.substr(files[i].size() + 1));
      EXPECT_EQ(rows[0].row, r);
      EXPECT_NEAR(rows[0].col, Slanted(r) + 10 * i, 0.08);
    }
    EXPECT_EQ(n, 60) << pattern;
  }
  // --out: one CSV per image, named after it.
  const std::string folder = (dir_ / "csv").string();
  std::string out, err;
  ASSERT_EQ(Run({"--frames", (dir_ / "shot_*.png").string(), "--out", folder}, out, err), 0) << err;
  EXPECT_TRUE(out.empty());
  for (int i = 0; i < 3; ++i) {
    std::ifstream f(fs::path(folder) / ("shot_000" + std::to_string(i + 1) + ".csv"));
    const std::string csv((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const auto rows = Parse(csv);
    ASSERT_EQ(rows.size(), 20u);
    for (const auto& r : rows) EXPECT_NEAR(r.col, Slanted(r.row) + 10 * i, 0.1);
  }
  // A video (OpenCV's own MJPEG in AVI): frames named VIDEO:INDEX.
  const std::string video = (dir_ / "clip.avi").string();
  {
    cv::VideoWriter writer(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, {80, 20});
    ASSERT_TRUE(writer.isOpened());
    for (const auto& f : files) writer.write(cv::imread(f));
  }
  ASSERT_EQ(Run({"--frames", video}, out, err), 0) << err;
  std::istringstream in(out);
  std::string line;
  std::getline(in, line);
  int n = 0;
  while (std::getline(in, line)) {
    const int i = n / 20, r = n % 20;
    ++n;
    const std::string name = video + ":" + std::to_string(i) + ",";
    ASSERT_EQ(line.substr(0, name.size()), name);
    const auto rows = Parse("row,col_px,confidence\n" + line.substr(name.size()));
    // JPEG: red at half resolution; the default cog reads this narrow line to 0.68 px
    // (flanks to 0.5 px): its lower level sees the JPEG ringing.
    EXPECT_NEAR(rows[0].col, Slanted(r) + 10 * i, 0.75);
  }
  EXPECT_EQ(n, 60);
}

}  // namespace
}  // namespace roughscan::app
