// `roughscan render` end to end through the real executable (docs/design.md §7, issue 3): per
// frame a 320 x 240 RGB PNG, an EXR depth map that agrees with the default head's
// geometry, a label map that names the terrain's class, a stripe-truth CSV, and poses.json
// whose times and distances follow the frame rate and speed; the same seed gives the same
// bytes; bad input exits 2 with one line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "tests/app/verb_process.hpp"

namespace {

namespace fs = std::filesystem;
using roughscan::app::test::ReadAll;
using Result = roughscan::app::test::VerbResult;

// An image's pixels as float (OpenImageIO converts; 8-bit values are scaled to [0, 1]).
struct Image {
  int width = 0, height = 0, channels = 0;
  bool integer8 = false;
  std::vector<float> px;
  float at(int u, int v, int c = 0) const {
    return px[(static_cast<std::size_t>(v) * width + u) * channels + c];
  }
};

Image ReadImage(const fs::path& path) {
  Image img;
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) return img;
  const OIIO::ImageSpec& spec = in->spec();
  img.width = spec.width, img.height = spec.height, img.channels = spec.nchannels;
  img.integer8 = spec.format == OIIO::TypeDesc::UINT8;
  img.px.resize(static_cast<std::size_t>(img.width) * img.height * img.channels);
  if (!in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.px.data())) img.px.clear();
  in->close();
  return img;
}

class RenderVerbTest : public roughscan::app::test::VerbTest {
 protected:
  RenderVerbTest() : VerbTest("roughscan_render_") {}

  void SetUp() override {
    VerbTest::SetUp();
    // Flat-ish dirt (3 mm RMS) in the shade, the default head, 0.1 m/s at 10 fps.
    scenario_ = dir_ / "render.yaml";
    std::ofstream(scenario_) << "name: render_test\n"
                                "seed: 3\n"
                                "frames: 2\n"
                                "terrain:\n"
                                "  base: {type: dirt}\n"
                                "  size_m: [1.0, 0.6]\n"
                                "  resolution_m: 0.001\n"
                                "platform:\n"
                                "  speed_m_s: 0.1\n";
  }

  std::string Render(const std::string& out, const std::string& extra = "") const {
    return "render '" + scenario_.string() + "' --out '" + (dir_ / out).string() + "' " + extra;
  }

  fs::path scenario_;
};

TEST_F(RenderVerbTest, WritesFramesDepthLabelsStripesAndPoses) {
  const Result r = Run(Render("out"));
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path out = dir_ / "out";
  for (const char* index : {"000000", "000001"}) {
    SCOPED_TRACE(index);
    // The frame: 8-bit RGB at the camera's size, not black.
    const Image frame = ReadImage(out / (std::string("frame_") + index + ".png"));
    ASSERT_EQ(frame.width, 320);
    ASSERT_EQ(frame.height, 240);
    ASSERT_EQ(frame.channels, 3);
    EXPECT_TRUE(frame.integer8);
    double sum = 0;
    for (float v : frame.px) sum += v;
    EXPECT_GT(sum / frame.px.size(), 0.1);
    // Depth along the optical axis: the default head's camera is 0.27 m above the ground
    // looking 45 degrees down, so the image centre sees the ground at 0.27 / sin 45 deg
    // = 0.382 m (dirt: a few mm of relief). Every pixel sees the terrain.
    const Image depth = ReadImage(out / (std::string("depth_") + index + ".exr"));
    ASSERT_EQ(depth.width, 320);
    ASSERT_EQ(depth.height, 240);
    ASSERT_EQ(depth.channels, 1);
    EXPECT_NEAR(depth.at(160, 120), 0.27 / std::sin(M_PI / 4), 0.01);
    // Rows further down the image look more steeply, at nearer ground.
    EXPECT_LT(depth.at(160, 230), depth.at(160, 10));
    int finite = 0;
    for (float d : depth.px) finite += std::isfinite(d) && d > 0;
    EXPECT_EQ(finite, 320 * 240);
    // Labels: every pixel is dirt (core::SurfaceClass::kDirt = 2).
    const Image labels = ReadImage(out / (std::string("labels_") + index + ".png"));
    ASSERT_EQ(labels.width, 320);
    ASSERT_EQ(labels.channels, 1);
    int dirt = 0;
    for (float l : labels.px) dirt += std::lround(l * 255.0f) == 2;
    EXPECT_EQ(dirt, 320 * 240);
    // Stripe truth: one line per image row; a row with a column is lit and visible.
    std::istringstream csv(ReadAll(out / (std::string("stripe_") + index + ".csv")));
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line, "stripe,row,col_px,lateral_m,height_m,lit,visible");
    int rows = 0, with_column = 0;
    while (std::getline(csv, line)) {
      ++rows;
      std::vector<std::string> cells;
      std::stringstream cs(line);
      for (std::string cell; std::getline(cs, cell, ',');) cells.push_back(cell);
      ASSERT_EQ(cells.size(), 7u) << line;
      if (cells[2].empty()) continue;
      ++with_column;
      const double col = std::stod(cells[2]);
      EXPECT_GE(col, -0.5);
      EXPECT_LE(col, 319.5);
      EXPECT_EQ(cells[5], "1") << line;
      EXPECT_EQ(cells[6], "1") << line;
    }
    EXPECT_EQ(rows, 240);
    EXPECT_GT(with_column, 200);  // dirt hardly hides the stripe
  }
  // poses.json: frame times at 1 / fps, distance at speed / fps, the class legend.
  const auto poses = nlohmann::json::parse(ReadAll(out / "poses.json"));
  EXPECT_EQ(poses["scenario"], "render_test");
  EXPECT_EQ(poses["seed"], 3);
  EXPECT_EQ(poses["classes"]["2"], "dirt");
  ASSERT_EQ(poses["frames"].size(), 2u);
  const auto& f0 = poses["frames"][0];
  const auto& f1 = poses["frames"][1];
  EXPECT_EQ(f0["index"], 0);
  EXPECT_EQ(f1["index"], 1);
  EXPECT_NEAR(f1["time_s"].get<double>() - f0["time_s"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(f1["distance_m"].get<double>() - f0["distance_m"].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(f1["pose"]["x_m"].get<double>() - f0["pose"]["x_m"].get<double>(), 0.01, 1e-12);
  EXPECT_EQ(f0["class_under_stripe"], "dirt");
  EXPECT_TRUE(f0["laser_on"].get<bool>());
  EXPECT_GT(f0["exposure_s"].get<double>(), 0.0);
  // The camera 0.27 m above the ground it stands on (bounce on dirt: millimetres).
  EXPECT_NEAR(f0["world_from_camera"][2][3].get<double>(), 0.27, 0.02);
}

TEST_F(RenderVerbTest, SameSeedGivesTheSameBytes) {
  ASSERT_EQ(Run(Render("a", "--frames 1")).code, 0);
  ASSERT_EQ(Run(Render("b", "--frames 1")).code, 0);
  ASSERT_EQ(Run(Render("c", "--frames 1 --seed 4")).code, 0);
  // Every file of the folder is byte-identical between two runs with the same seed: the
  // EXR header's DateTime is the epoch (SOURCE_DATE_EPOCH unset), not the wall clock.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "a")) {
    const std::string name = e.path().filename().string();
    const std::string bytes = ReadAll(e.path());
    ASSERT_FALSE(bytes.empty()) << name;
    EXPECT_TRUE(bytes == ReadAll(dir_ / "b" / name)) << name << " differs between two runs";
    ++files;
  }
  EXPECT_EQ(files, 5u);  // frame, depth, labels, stripe, poses.json
  const std::string a = ReadAll(dir_ / "a" / "frame_000000.png");
  EXPECT_TRUE(a != ReadAll(dir_ / "c" / "frame_000000.png"));
  const Image depth_a = ReadImage(dir_ / "a" / "depth_000000.exr");
  ASSERT_EQ(depth_a.px.size(), 320u * 240u);
  EXPECT_TRUE(depth_a.px == ReadImage(dir_ / "b" / "depth_000000.exr").px);
  EXPECT_FALSE(fs::exists(dir_ / "a" / "frame_000001.png"));  // --frames 1
}

TEST_F(RenderVerbTest, ExrDateIsSourceDateEpoch) {
  // 1765929600 s after the epoch is 2025-12-17 00:00:00 UTC.
  ::setenv("SOURCE_DATE_EPOCH", "1765929600", 1);
  const int code = Run(Render("d", "--frames 1")).code;
  ::unsetenv("SOURCE_DATE_EPOCH");
  ASSERT_EQ(code, 0);
  const std::string bytes = ReadAll(dir_ / "d" / "depth_000000.exr");
  EXPECT_NE(bytes.find("2025:12:17 00:00:00"), std::string::npos);
  ASSERT_EQ(Run(Render("e", "--frames 1")).code, 0);
  EXPECT_NE(ReadAll(dir_ / "e" / "depth_000000.exr").find("1970:01:01 00:00:00"),
            std::string::npos);
}

TEST_F(RenderVerbTest, BadInputExitsTwoWithOneLine) {
  const Result bad_key = Run(Render("x", "--set sensor.laser.powr_mw=2"));
  EXPECT_EQ(bad_key.code, 2);
  EXPECT_EQ(bad_key.err.rfind("roughscan: error: --set sensor.laser.powr_mw=2: unknown key "
                              "'sensor.laser.powr_mw'",
                              0),
            0u)
      << bad_key.err;
  EXPECT_EQ(bad_key.err.find('\n'), bad_key.err.size() - 1) << bad_key.err;
  EXPECT_FALSE(fs::exists(dir_ / "x" / "frame_000000.png"));

  const Result missing =
      Run("render '" + (dir_ / "nope.yaml").string() + "' --out '" + (dir_ / "y").string() + "'");
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(missing.err, "roughscan: error: " + (dir_ / "nope.yaml").string() +
                             ": cannot open the scenario file\n");

  const Result no_out = Run("render '" + scenario_.string() + "'");
  EXPECT_EQ(no_out.code, 2);
  EXPECT_NE(no_out.err.find("--out"), std::string::npos) << no_out.err;
}

}  // namespace
