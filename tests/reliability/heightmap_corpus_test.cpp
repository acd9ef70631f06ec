// Bad heightmap files (issue 19): the seed corpus of fuzz/heightmap_fuzzer.cpp, written by
// the project itself (hw::WriteImage: a 16-bit PNG, a float TIFF, a half EXR; a PFM by
// hand: OpenImageIO 2.4 reads PFM but cannot write it), whole and cut at several lengths, must
// equal fuzz/corpus/heightmap_fuzzer/ byte for byte (ROUGHSCAN_WRITE_CORPUS=1 rewrites
// it). Each cut file, as a scenario's heightmap, is refused by the real `roughscan` with
// exit 2 and exactly one line naming the file (no libpng/libtiff/OpenEXR line); each whole
// one builds a terrain.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <opencv2/core.hpp>

#include "hw/image_io.hpp"
#include "tests/reliability/run_roughscan.hpp"

namespace roughscan::reliability {
namespace {

namespace fs = std::filesystem;

// The fuzzer's first byte picks the extension: png, tif, exr, pfm.
const std::map<std::string, char> kSelector = {{"png", 0}, {"tif", 1}, {"exr", 2}, {"pfm", 3}};

// A 16 x 12 ramp with a bump, in the format's own units.
cv::Mat Heights(int type) {
  cv::Mat m(12, 16, type);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const double v = 0.02 * x + 0.01 * y + ((x - 8) * (x - 8) + (y - 6) * (y - 6) < 9 ? 0.1 : 0);
      if (type == CV_16U)
        m.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(v * 65535 / 0.6);
      else
        m.at<float>(y, x) = static_cast<float>(v);
    }
  return m;
}

// The whole files, keyed by file name: written through the project's image writer.
std::map<std::string, std::string> WholeFiles(const fs::path& dir) {
  std::map<std::string, std::string> files;
  hw::WriteImage((dir / "hm.png").string(), Heights(CV_16U));
  hw::WriteImage((dir / "hm.tif").string(), Heights(CV_32F));
  hw::WriteImage((dir / "hm.exr").string(), Heights(CV_32F));
  for (const char* f : {"hm.png", "hm.tif", "hm.exr"}) files[f] = ReadText(dir / f);
  // PFM: "Pf" (grey), width height, scale (negative: little endian), then the rows.
  const cv::Mat h = Heights(CV_32F);
  std::string pfm = "Pf\n16 12\n-1.0\n";
  pfm.append(reinterpret_cast<const char*>(h.data), h.total() * sizeof(float));
  files["hm.pfm"] = pfm;
  return files;
}

class HeightmapCorpusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("roughscan_heightmaps_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Corpus entries: NAME (whole), NAME.cutN (the first N bytes) for the three cut lengths.
std::map<std::string, std::string> Corpus(const std::map<std::string, std::string>& whole) {
  std::map<std::string, std::string> corpus;
  for (const auto& [name, bytes] : whole) {
    const std::string ext = name.substr(3);
    const char sel = kSelector.at(ext);
    corpus[name] = sel + bytes;
    for (const double f : {0.1, 0.5, 0.9}) {
      const std::size_t n = static_cast<std::size_t>(f * static_cast<double>(bytes.size()));
      corpus[name + ".cut" + std::to_string(n)] = sel + bytes.substr(0, n);
    }
  }
  return corpus;
}

TEST_F(HeightmapCorpusTest, SeedCorpusIsWhatTheProjectWrites) {
  const fs::path corpus_dir =
      fs::path(ROUGHSCAN_SOURCE_DIR) / "fuzz" / "corpus" / "heightmap_fuzzer";
  const auto corpus = Corpus(WholeFiles(dir_));
  if (std::getenv("ROUGHSCAN_WRITE_CORPUS") != nullptr) {
    fs::create_directories(corpus_dir);
    for (const auto& [name, bytes] : corpus)
      std::ofstream(corpus_dir / name, std::ios::binary) << bytes;
  }
  for (const auto& [name, bytes] : corpus) {
    SCOPED_TRACE(name);
    EXPECT_EQ(ReadText(corpus_dir / name), bytes) << "rewrite with ROUGHSCAN_WRITE_CORPUS=1";
  }
}

TEST_F(HeightmapCorpusTest, CutFilesAreRefusedWithOneLineNamingTheFile) {
  ASSERT_FALSE(std::string(ROUGHSCAN_EXE).empty()) << "no roughscan binary in this build";
  for (const auto& [name, bytes] : WholeFiles(dir_)) {
    for (const double f : {0.1, 0.5, 0.9, 1.0}) {
      const std::size_t n = static_cast<std::size_t>(f * static_cast<double>(bytes.size()));
      const std::string file = "cut_" + std::to_string(n) + "_" + name;
      SCOPED_TRACE(file);
      std::ofstream(dir_ / file, std::ios::binary) << bytes.substr(0, n);
      std::ofstream(dir_ / "s.yaml") << "name: hm\nframes: 2\nterrain:\n  base: {type: heightmap, "
                                     << "file: " << file << "}\n  size_m: [0.6, 0.4]\n";
      const ProcessResult r =
          RunRoughscan({"run", "s.yaml", "--quiet", "--no-figures", "--out", "out"}, dir_);
      if (f == 1.0) {
        EXPECT_EQ(r.code, 0) << r.err;
        continue;
      }
      EXPECT_EQ(r.code, 2) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_EQ(r.err.rfind("roughscan: error: s.yaml:4:", 0), 0u) << r.err;
      EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
      EXPECT_EQ(r.err.find("libpng"), std::string::npos) << r.err;
      fs::remove_all(dir_ / "out");
    }
  }
}

}  // namespace
}  // namespace roughscan::reliability
