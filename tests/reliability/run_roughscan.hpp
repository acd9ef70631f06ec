// Runs the real `roughscan` executable (ROUGHSCAN_EXE) for the reliability suites: no
// shell (arguments pass as they are, newlines included), stdout and stderr captured to
// files in the given folder, the working directory set to that folder.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern char** environ;

namespace roughscan::reliability {

struct ProcessResult {
  int code = -1;  // exit status, or -1 when it did not start or died of a signal
  std::string out;
  std::string err;
};

inline std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `roughscan ARGS...` in `cwd`; captures into cwd/.stdout and cwd/.stderr.
inline ProcessResult RunRoughscan(const std::vector<std::string>& args,
                                  const std::filesystem::path& cwd) {
  std::vector<std::string> all{ROUGHSCAN_EXE};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out_file = (cwd / ".stdout").string();
  const std::string err_file = (cwd / ".stderr").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  // The child starts in `cwd` (glibc >= 2.29; Debian 12 has 2.36).
  posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  pid_t pid = 0;
  ProcessResult r;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return r;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadText(out_file);
  r.err = ReadText(err_file);
  return r;
}

}  // namespace roughscan::reliability
