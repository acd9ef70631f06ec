// io::ExrHeaderError (io/exr_check.hpp) against OpenEXR's own files (written through the
// media module) and against headers built byte by byte from the file layout of the OpenEXR
// specification ("OpenEXR File Layout": magic, version, attributes name\0 type\0 size value,
// a NUL after the last attribute; multi-part files end their list with an empty header).
#include "io/exr_check.hpp"

#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/media.hpp"

namespace roughscan::io {
namespace {

namespace fs = std::filesystem;

class ExrCheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           (std::string("roughscan_exr_check_test_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& bytes) const {
    const std::string file = (dir_ / name).string();
    std::ofstream(file, std::ios::binary) << bytes;
    return file;
  }
  // A one-channel float EXR written by OpenEXR (through the media module); "" on failure.
  std::string WriteExr(const std::string& name, int width, int height) const {
    const std::string file = (dir_ / name).string();
    const std::vector<float> pixels(static_cast<std::size_t>(width) * height, 0.5f);
    ImageSpec spec;
    spec.width = width;
    spec.height = height;
    spec.channels = 1;
    spec.type = PixelType::kFloat;
    std::string error;
    auto out = media().CreateImage(file, spec, error);
    if (!out || !out->Write(PixelType::kFloat, pixels.data()) || !out->Close()) {
      ADD_FAILURE() << file << ": " << (out ? out->error() : error);
      return "";
    }
    return file;
  }
  static std::string Read(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  fs::path dir_;
};

std::string Le32(std::uint32_t v) {
  return {static_cast<char>(v & 0xff), static_cast<char>(v >> 8 & 0xff),
          static_cast<char>(v >> 16 & 0xff), static_cast<char>(v >> 24 & 0xff)};
}

std::string Attribute(const std::string& name, const std::string& type, std::uint32_t size,
                      const std::string& value) {
  return name + '\0' + type + '\0' + Le32(size) + value;
}

const std::string kMagic("\x76\x2f\x31\x01", 4);

TEST_F(ExrCheckTest, AFileOpenExrWroteIsSoundAndNotExrFilesAreLeftToTheirReader) {
  const std::string file = WriteExr("h.exr", 4, 3);
  ASSERT_FALSE(file.empty());
  EXPECT_EQ(ExrHeaderError(file), "");
  EXPECT_EQ(ExrHeaderError(Write("t.txt", "not an image")), "");
  EXPECT_EQ(ExrHeaderError((dir_ / "missing.exr").string()), "");
}

TEST_F(ExrCheckTest, AnAttributeClaimingMoreBytesThanTheFileHoldsIsRefusedBeforeAllocation) {
  // The heightmap fuzzer's finding: a string attribute whose size field says 1.75 GB.
  const std::string bytes = kMagic + Le32(2) + Attribute("capDate", "string", 1751342612u, "x");
  const std::string error = ExrHeaderError(Write("big.exr", bytes));
  EXPECT_NE(error.find("'capDate' claims 1751342612 bytes, the file has 1 left"),
            std::string::npos)
      << error;
  // A negative size (a corrupt sign bit) is refused too.
  EXPECT_NE(ExrHeaderError(Write("neg.exr", kMagic + Le32(2) +
                                                Attribute("owner", "string", 0xfffffff0u, ""))),
            "");
  // A real file whose first attribute's size is corrupted in place.
  const std::string good = WriteExr("good.exr", 2, 2);
  ASSERT_FALSE(good.empty());
  std::string corrupt = Read(good);
  const std::size_t type_end = corrupt.find('\0', corrupt.find('\0', 8) + 1);
  ASSERT_NE(type_end, std::string::npos);
  corrupt.replace(type_end + 1, 4, Le32(0x7fffffffu));
  EXPECT_NE(ExrHeaderError(Write("corrupt.exr", corrupt)).find("claims 2147483647 bytes"),
            std::string::npos);
}

TEST_F(ExrCheckTest, TruncatedHeadersAndOverlongNamesAreRefused) {
  EXPECT_NE(ExrHeaderError(Write("v.exr", kMagic + "\x02")), "");
  EXPECT_NE(ExrHeaderError(Write("cut.exr", kMagic + Le32(2) + "chan")), "");
  EXPECT_NE(ExrHeaderError(Write("notype.exr", kMagic + Le32(2) + std::string("name\0ty", 7))),
            "");
  const std::string long_name(40, 'a');  // 31 bytes without the long-names flag
  EXPECT_NE(ExrHeaderError(Write("long.exr", kMagic + Le32(2) +
                                                 Attribute(long_name, "int", 4, "abcd") + '\0')),
            "");
  EXPECT_EQ(ExrHeaderError(Write("longok.exr", kMagic + Le32(2 | 0x400) +
                                                   Attribute(long_name, "int", 4, "abcd") + '\0')),
            "");
}

TEST_F(ExrCheckTest, EveryPartOfAMultiPartFileIsWalked) {
  const std::string part = Attribute("name", "string", 1, "a") + '\0';
  EXPECT_EQ(ExrHeaderError(Write("two.exr", kMagic + Le32(2 | 0x1000) + part + part + '\0')), "");
  const std::string bad = Attribute("name", "string", 999, "a") + '\0';
  EXPECT_NE(ExrHeaderError(Write("bad.exr", kMagic + Le32(2 | 0x1000) + part + bad + '\0'))
                .find("part 1: header attribute 'name' claims 999"),
            std::string::npos);
  EXPECT_NE(ExrHeaderError(Write("none.exr", kMagic + Le32(2 | 0x1000) + '\0')), "");
}

}  // namespace
}  // namespace roughscan::io
