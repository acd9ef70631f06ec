// The verb tests of tests/app/ run the real `roughscan` executable (ROUGHSCAN_EXE) through
// the shell: `args` is one string of shell words (the caller quotes paths), standard input
// is /dev/null, stdout and stderr go to files in a scratch folder and come back as text
// with the exit status. VerbTest gives each test its own scratch folder `dir_`
// (<temp>/<prefix><pid>_<test name>, so parallel ctest processes never share one), removed
// after the test.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

namespace roughscan::app::test {

// What one run of the executable gave.
struct VerbResult {
  int code = -1;  // exit status; -1 when it did not exit normally (a signal)
  std::string out;
  std::string err;
};

// The whole of a file as bytes ("" when it cannot be read).
inline std::string ReadAll(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `EXE ARGS` (default: `roughscan ARGS`), capturing into scratch/stdout.txt and
// scratch/stderr.txt.
inline VerbResult RunRoughscan(const std::string& args, const std::filesystem::path& scratch,
                               const std::string& exe = ROUGHSCAN_EXE) {
  const std::filesystem::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string cmd = "'" + exe + "' " + args + " > '" + out.string() + "' 2> '" +
                          err.string() + "' < /dev/null";
  const int status = std::system(cmd.c_str());
  VerbResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadAll(out);
  r.err = ReadAll(err);
  return r;
}

// A test with its own scratch folder and the executable run in it.
class VerbTest : public ::testing::Test {
 protected:
  explicit VerbTest(std::string prefix) : prefix_(std::move(prefix)) {}

  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }

  // Runs the executable with `args` (shell-quoted by the caller where needed).
  VerbResult Run(const std::string& args) const { return RunRoughscan(args, dir_); }

  // Writes `text` to dir_/name and returns that path.
  std::filesystem::path Write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace roughscan::app::test
