// Replays a fuzz target's seed corpus (fuzz/corpus/NAME/) and its regressions (inputs that
// once crashed it, fuzz/regressions/NAME/) through the same harness, in the normal and the
// sanitizer builds, so a fixed crash stays fixed without clang or libFuzzer. The harness
// aborts on a broken invariant, which fails this test. FUZZ_TARGET names the target.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> InputsIn(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string Slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int Replay(const std::vector<fs::path>& files) {
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    const std::string bytes = Slurp(file);
    EXPECT_EQ(
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()),
        0);
  }
  return static_cast<int>(files.size());
}

const fs::path kFuzzDir = fs::path(ROUGHSCAN_SOURCE_DIR) / "fuzz";

TEST(FuzzReplayTest, SeedCorpusPassesTheHarness) {
  const auto files = InputsIn(kFuzzDir / "corpus" / FUZZ_TARGET);
  ASSERT_GE(files.size(), 3u) << "seed corpus of " << FUZZ_TARGET << " is missing";
  EXPECT_EQ(Replay(files), static_cast<int>(files.size()));
}

TEST(FuzzReplayTest, RegressionsPassTheHarness) {
  // Empty until the fuzzer finds something; each file is an input that crashed once.
  Replay(InputsIn(kFuzzDir / "regressions" / FUZZ_TARGET));
}

TEST(FuzzReplayTest, EmptyAndOneByteInputsPassTheHarness) {
  EXPECT_EQ(LLVMFuzzerTestOneInput(nullptr, 0), 0);
  for (int c = 0; c < 256; ++c) {
    const auto byte = static_cast<std::uint8_t>(c);
    EXPECT_EQ(LLVMFuzzerTestOneInput(&byte, 1), 0) << "byte " << c;
  }
}

}  // namespace
