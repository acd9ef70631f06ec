// Runs the real `roughscan` (ROUGHSCAN_EXE) under conditions the fault and reproducibility
// suites need: a file-size limit (RLIMIT_FSIZE, as `ulimit -f` sets it), one CPU (affinity,
// which also bounds TBB's worker count), started in the background so that the test can
// signal it. stdout and stderr go to cwd/.NAME.stdout and cwd/.NAME.stderr.
#pragma once

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "tests/reliability/run_roughscan.hpp"

namespace roughscan::reliability {

struct ChildOptions {
  std::string name = "child";        // names the captured output files
  long long fsize_limit_bytes = -1;  // RLIMIT_FSIZE of the child; -1: unchanged
  int cpus = 0;                      // 1: pinned to the first allowed CPU; 0: unchanged
  std::vector<std::string> env = {};  // "NAME=value": set in the child's environment
};

// Starts `roughscan ARGS...` in `cwd`; returns its pid (-1 when fork failed).
inline pid_t StartRoughscan(const std::vector<std::string>& args, const std::filesystem::path& cwd,
                            const ChildOptions& options = {}) {
  std::vector<std::string> all{ROUGHSCAN_EXE};
  all.insert(all.end(), args.begin(), args.end());
  const std::string out_file = (cwd / ("." + options.name + ".stdout")).string();
  const std::string err_file = (cwd / ("." + options.name + ".stderr")).string();
  // The child's environment, made before fork: this one with options.env's entries in place.
  std::vector<std::string> env_text(options.env.begin(), options.env.end());
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('=') + 1);
    bool replaced = false;
    for (const std::string& o : options.env) replaced = replaced || o.rfind(name, 0) == 0;
    if (!replaced) env_text.push_back(entry);
  }
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  // The child: outputs, limits, then exec (only async-signal-safe calls from here).
  const int in = ::open("/dev/null", O_RDONLY);
  const int out = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (in < 0 || out < 0 || err < 0 || ::dup2(in, 0) < 0 || ::dup2(out, 1) < 0 ||
      ::dup2(err, 2) < 0 || ::chdir(cwd.c_str()) != 0)
    ::_exit(127);
  if (options.fsize_limit_bytes >= 0) {
    const rlimit limit{static_cast<rlim_t>(options.fsize_limit_bytes),
                       static_cast<rlim_t>(options.fsize_limit_bytes)};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(127);
  }
  if (options.cpus == 1) {
    cpu_set_t allowed, one;
    CPU_ZERO(&one);
    if (::sched_getaffinity(0, sizeof allowed, &allowed) != 0) ::_exit(127);
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &allowed)) {
        CPU_SET(c, &one);
        break;
      }
    if (::sched_setaffinity(0, sizeof one, &one) != 0) ::_exit(127);
  }
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execve(argv[0], argv.data(), envp.data());
  ::_exit(127);
}

// Waits for a child of StartRoughscan; code is its exit status, or 128 + the signal that
// killed it (as a shell reports it).
inline ProcessResult WaitRoughscan(pid_t pid, const std::filesystem::path& cwd,
                                   const ChildOptions& options = {}) {
  ProcessResult r;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = ReadText(cwd / ("." + options.name + ".stdout"));
  r.err = ReadText(cwd / ("." + options.name + ".stderr"));
  return r;
}

inline ProcessResult RunRoughscanWith(const std::vector<std::string>& args,
                                      const std::filesystem::path& cwd,
                                      const ChildOptions& options) {
  return WaitRoughscan(StartRoughscan(args, cwd, options), cwd, options);
}

// Polls `file` until it holds `text` (true) or `timeout_s` passed (false).
inline bool WaitForText(const std::filesystem::path& file, const std::string& text,
                        double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (ReadText(file).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace roughscan::reliability
