// The dependency direction of DESIGN.md §2 at test time (cmake/CheckLayering.cmake checks
// it at configure time): core/ includes nothing of sim/, hw/, app/, Embree or camera I/O,
// and no public sim/ header includes Embree.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace {

namespace fs = std::filesystem;

// "file:line: text" of every line in `folder` (files with the extensions) matching `bad`.
std::string Offending(const fs::path& folder, const std::vector<std::string>& extensions,
                      const std::regex& bad, bool recursive) {
  std::string found;
  const auto check = [&](const fs::path& p) {
    if (std::find(extensions.begin(), extensions.end(), p.extension().string()) == extensions.end())
      return;
    std::ifstream in(p);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
      if (std::regex_search(line, bad))
        found += p.string() + ":" + std::to_string(n) + ": " + line + "\n";
  };
  if (recursive) {
    for (const auto& e : fs::recursive_directory_iterator(folder)) check(e.path());
  } else {
    for (const auto& e : fs::directory_iterator(folder)) check(e.path());
  }
  return found;
}

const fs::path kRoot = ROUGHSCAN_SOURCE_DIR;

TEST(LayeringTest, CoreIncludesOnlyCoreEigenAndOpenCv) {
  const std::regex bad(R"(^\s*#\s*include\s*[<"]((sim|hw|app)/|embree|opencv2/videoio))");
  EXPECT_EQ(Offending(kRoot / "core", {".hpp", ".cpp", ".h"}, bad, true), "");
}

TEST(LayeringTest, PublicSimHeadersHaveNoEmbree) {
  const std::regex bad(R"(^\s*#\s*include\s*[<"]embree)");
  EXPECT_EQ(Offending(kRoot / "sim", {".hpp", ".h"}, bad, false), "");
}

TEST(LayeringTest, TheCheckCatchesAnOffendingInclude) {
  // The same patterns flag a planted include (so the two tests above can fail).
  const fs::path dir = fs::temp_directory_path() / "roughscan_layering_probe";
  fs::create_directories(dir);
  std::ofstream(dir / "bad.hpp") << "#pragma once\n  #include \"sim/world.hpp\"\n"
                                 << "#include <embree3/rtcore.h>\n";
  const std::regex bad(R"(^\s*#\s*include\s*[<"]((sim|hw|app)/|embree|opencv2/videoio))");
  const std::string found = Offending(dir, {".hpp"}, bad, true);
  EXPECT_NE(found.find("bad.hpp:2:"), std::string::npos) << found;
  EXPECT_NE(found.find("bad.hpp:3:"), std::string::npos) << found;
  fs::remove_all(dir);
}

}  // namespace
