// The `roughscan` dispatcher's two paths (app/dispatch.hpp): `analyze` in process, anything
// else the full program by execve. Linked into `roughscan` and `roughscan-analyze` only.
#include "app/dispatch.hpp"

#include <unistd.h>

#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>

#include <CLI/CLI.hpp>

#include "app/cli_usage.hpp"
#include "core/base/config_schema.hpp"

namespace roughscan::app {

int RunVerbAction(const VerbAction& action, const char* program) {
  std::signal(SIGXFSZ, SIG_IGN);  // as the full program's main() (app/fault_guard.hpp)
  try {
    return action ? action() : 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, OneLine(e.what()).c_str());
    return 2;
  } catch (const core::ConfigError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, OneLine(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: failed: %s\n", program, OneLine(e.what()).c_str());
    return 1;
  }
}

int RunAnalyzeAsRoughscan(int argc, char** argv) {
  CLI::App root{kRoughscanDescription};
  root.set_version_flag("--version", std::string(ROUGHSCAN_VERSION));
  root.require_subcommand(1);
  VerbAction action;
  AddAnalyzeVerb(root, action);
  if (const int code = ParseCommandLine(root, argc, argv); code >= 0) return code;
  return RunVerbAction(action, "roughscan");
}

std::vector<std::string> FullProgramCandidates(const std::string& self) {
  // ROUGHSCAN_FULL_FROM_BINDIR: the installed full program relative to the installed
  // `roughscan`'s folder (app/CMakeLists.txt, from GNUInstallDirs: "../libexec/roughscan-full").
  const std::filesystem::path folder = std::filesystem::path(self).parent_path();
  return {(folder / kFullProgram).string(),
          (folder / ROUGHSCAN_FULL_FROM_BINDIR).lexically_normal().string()};
}

int ExecFullProgram(char** argv) {
  // This executable's path, as the kernel resolved it (symbolic links followed).
  char self[PATH_MAX];
  const ssize_t length = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (length <= 0) {
    std::fprintf(stderr, "roughscan: error: cannot find the full program: /proc/self/exe: %s\n",
                 std::strerror(errno));
    return 2;
  }
  self[length] = '\0';
  // The first candidate that exists replaces this process; a missing one is skipped.
  const std::vector<std::string> candidates = FullProgramCandidates(self);
  for (const std::string& path : candidates) {
    ::execve(path.c_str(), argv, environ);
    if (errno != ENOENT && errno != ENOTDIR) {
      std::fprintf(stderr, "roughscan: error: cannot run the full program %s: %s\n", path.c_str(),
                   std::strerror(errno));
      return 2;
    }
  }
  std::fprintf(stderr,
               "roughscan: error: the full program is missing: tried %s and %s (build the "
               "roughscan-full target, or install with cmake --install)\n",
               candidates[0].c_str(), candidates[1].c_str());
  return 2;
}

}  // namespace roughscan::app
