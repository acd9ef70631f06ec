// The dependency direction of docs/design.md §2 at test time (cmake/CheckLayering.cmake
// checks it at configure time): core/ includes nothing of sim/, hw/, app/, eval/, Embree or
// camera I/O; each core/ sub-library includes only the sub-libraries the table
// ROUGHSCAN_CORE_ALLOWED gives it; no public sim/ header includes Embree; and eval/
// includes only core/ and sim/ of the project (not hw/, app/ or Embree).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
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
  const std::regex bad(R"(^\s*#\s*include\s*[<"]((sim|hw|app|eval)/|embree|opencv2/videoio))");
  EXPECT_EQ(Offending(kRoot / "core", {".hpp", ".cpp", ".h"}, bad, true), "");
}

// "group:a,b group2:c" -> {group: {a, b}, group2: {c}}.
std::map<std::string, std::set<std::string>> AllowedTable(const std::string& text) {
  std::map<std::string, std::set<std::string>> table;
  std::istringstream in(text);
  std::string entry;
  while (in >> entry) {
    const auto colon = entry.find(':');
    std::istringstream deps(entry.substr(colon + 1));
    std::string dep;
    while (std::getline(deps, dep, ',')) table[entry.substr(0, colon)].insert(dep);
  }
  return table;
}

// "file:line: text" of each include of core/G/ in `root`'s sub-library folders that the
// table does not allow, and of each file outside a known sub-library.
std::string ForbiddenCoreIncludes(const fs::path& root,
                                  const std::map<std::string, std::set<std::string>>& allowed) {
  std::string found;
  const std::regex include(R"(^\s*#\s*include\s*[<"]core/([a-z_]+)/)");
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".hpp" && ext != ".cpp") continue;
    const fs::path rel = fs::relative(e.path(), root);
    const std::string group = rel.begin()->string();
    const auto it = allowed.find(group);
    if (it == allowed.end() || rel.begin() == std::prev(rel.end())) {
      found += e.path().string() + ": not in a known core/ sub-library\n";
      continue;
    }
    std::ifstream in(e.path());
    std::string line;
    std::smatch m;
    for (int n = 1; std::getline(in, line); ++n)
      if (std::regex_search(line, m, include) && !it->second.count(m[1].str()))
        found += e.path().string() + ":" + std::to_string(n) + ": " + line + "\n";
  }
  return found;
}

TEST(LayeringTest, CoreSubLibrariesIncludeOnlyTheirDependencies) {
  const auto allowed = AllowedTable(ROUGHSCAN_CORE_ALLOWED);
  ASSERT_EQ(allowed.size(), 5u) << ROUGHSCAN_CORE_ALLOWED;
  EXPECT_EQ(ForbiddenCoreIncludes(kRoot / "core", allowed), "");
}

TEST(LayeringTest, TheSubLibraryCheckCatchesAnUpwardInclude) {
  // survey/ may not include measure/; a file straight in core/ is refused.
  const fs::path dir = fs::temp_directory_path() / "roughscan_layering_dag_probe";
  fs::create_directories(dir / "survey");
  std::ofstream(dir / "survey" / "x.hpp") << "#pragma once\n#include \"core/base/frame.hpp\"\n"
                                          << "#include \"core/measure/pipeline.hpp\"\n";
  std::ofstream(dir / "loose.hpp") << "#pragma once\n";
  const std::string found = ForbiddenCoreIncludes(dir, AllowedTable(ROUGHSCAN_CORE_ALLOWED));
  EXPECT_NE(found.find("x.hpp:3:"), std::string::npos) << found;
  EXPECT_EQ(found.find("x.hpp:2:"), std::string::npos) << found;
  EXPECT_NE(found.find("loose.hpp: not in a known core/ sub-library"), std::string::npos) << found;
  fs::remove_all(dir);
}

// The hardware backend and its tests describe the head with core types
// (core/base/sensor_description.hpp) and render calibration images with a test helper:
// nothing of the simulator.
TEST(LayeringTest, HwAndItsTestsIncludeNothingOfSim) {
  const std::regex bad(R"(^\s*#\s*include\s*[<"]sim/)");
  EXPECT_EQ(Offending(kRoot / "hw", {".hpp", ".cpp", ".h"}, bad, true), "");
  EXPECT_EQ(Offending(kRoot / "tests" / "hw", {".hpp", ".cpp", ".h"}, bad, true), "");
}

TEST(LayeringTest, PublicSimHeadersHaveNoEmbree) {
  const std::regex bad(R"(^\s*#\s*include\s*[<"]embree)");
  EXPECT_EQ(Offending(kRoot / "sim", {".hpp", ".h"}, bad, false), "");
}

TEST(LayeringTest, EvalIncludesOnlyCoreAndSim) {
  const std::regex bad(R"(^\s*#\s*include\s*[<"]((hw|app)/|embree))");
  EXPECT_EQ(Offending(kRoot / "eval", {".hpp", ".cpp"}, bad, true), "");
}

TEST(LayeringTest, TheCheckCatchesAnOffendingInclude) {
  // The same patterns flag a planted include (so the two tests above can fail).
  const fs::path dir = fs::temp_directory_path() / "roughscan_layering_probe";
  fs::create_directories(dir);
  std::ofstream(dir / "bad.hpp") << "#pragma once\n  #include \"sim/world.hpp\"\n"
                                 << "#include <embree3/rtcore.h>\n";
  const std::regex bad(R"(^\s*#\s*include\s*[<"]((sim|hw|app|eval)/|embree|opencv2/videoio))");
  const std::string found = Offending(dir, {".hpp"}, bad, true);
  EXPECT_NE(found.find("bad.hpp:2:"), std::string::npos) << found;
  EXPECT_NE(found.find("bad.hpp:3:"), std::string::npos) << found;
  fs::remove_all(dir);
}

}  // namespace
