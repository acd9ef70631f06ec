// io::media() (io/media.hpp): nothing loads the module until a caller needs it; then
// OpenImageIO's files round-trip through it and its errors come back as values.
#include "io/media.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

namespace roughscan::io {
namespace {

namespace fs = std::filesystem;

TEST(MediaTest, TheModuleLoadsOnFirstUseAndFloatImagesRoundTrip) {
  EXPECT_FALSE(MediaLoaded());  // linking roughscan_io loads nothing
  const fs::path dir = fs::temp_directory_path() / "roughscan_media_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "h.exr").string();
  const int w = 5, h = 3;
  std::vector<float> pixels(w * h);
  for (int i = 0; i < w * h; ++i) pixels[i] = 0.25f * static_cast<float>(i) - 1.0f;
  ImageSpec spec;
  spec.width = w;
  spec.height = h;
  spec.channels = 1;
  spec.type = PixelType::kFloat;
  std::string error;
  auto out = media().CreateImage(file, spec, error);
  EXPECT_TRUE(MediaLoaded());
  ASSERT_TRUE(out) << error;
  ASSERT_TRUE(out->Write(PixelType::kFloat, pixels.data())) << out->error();
  ASSERT_TRUE(out->Close()) << out->error();
  auto in = media().OpenImage(file, error);
  ASSERT_TRUE(in) << error;
  EXPECT_EQ(in->width(), w);
  EXPECT_EQ(in->height(), h);
  EXPECT_EQ(in->channels(), 1);
  EXPECT_EQ(in->stored(), PixelType::kFloat);
  std::vector<float> back(w * h, -99.0f);
  ASSERT_TRUE(in->ReadFloat(1, back.data())) << in->error();
  EXPECT_EQ(back, pixels);
  fs::remove_all(dir);
}

TEST(MediaTest, AMissingFileIsAnErrorValueNotAnException) {
  std::string error;
  EXPECT_EQ(media().OpenImage("/nonexistent/roughscan/h.exr", error), nullptr);
  EXPECT_FALSE(error.empty());
  error.clear();
  ImageSpec spec;
  spec.width = 2;
  spec.height = 2;
  spec.channels = 1;
  EXPECT_EQ(media().CreateImage("/tmp/roughscan_media_test.unknownext", spec, error), nullptr);
  EXPECT_NE(error.find("no image writer"), std::string::npos) << error;
}

}  // namespace
}  // namespace roughscan::io
