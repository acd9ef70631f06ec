// The hand-off of `roughscan analyze` to the lean executable (app/analyze_handoff.hpp). Linked
// into the `roughscan` executable itself (not a library, so the linker keeps the entry).
#include "app/analyze_handoff.hpp"

#include <unistd.h>

#include <climits>
#include <cstddef>
#include <cstring>
#include <string.h>  // memrchr (GNU)

namespace roughscan::app {
namespace {

// The value of `name` in `envp` (nullptr when unset).
const char* EnvValue(char** envp, const char* name) {
  const std::size_t length = std::strlen(name);
  for (char** e = envp; e && *e; ++e)
    if (std::strncmp(*e, name, length) == 0 && (*e)[length] == '=') return *e + length + 1;
  return nullptr;
}

// Runs from the executable's DT_PREINIT_ARRAY (glibc passes argc, argv, envp): after the dynamic
// loader has mapped the shared libraries, before any of their initialisers. So it uses system
// calls and the string functions only (no allocation, no iostreams). For `roughscan analyze ...`
// with roughscan-analyze beside /proc/self/exe, execve's that with the same argv and the
// environment plus ROUGHSCAN_ANALYZE_HANDOFF=1; on any failure it returns and main() runs the
// verb in this process.
void HandAnalyzeToLeanExecutable(int argc, char** argv, char** envp) {
  if (argc < 2 || std::strcmp(argv[1], "analyze") != 0) return;
  const char* in_process = EnvValue(envp, kAnalyzeInProcessVariable);
  if (in_process && *in_process) return;
  // The lean executable's path: this executable's folder + its name.
  char path[PATH_MAX];
  const ssize_t length = ::readlink("/proc/self/exe", path, sizeof path);
  if (length <= 0 || length >= static_cast<ssize_t>(sizeof path)) return;
  char* slash = static_cast<char*>(::memrchr(path, '/', static_cast<std::size_t>(length)));
  if (!slash) return;
  const std::size_t folder = static_cast<std::size_t>(slash - path) + 1;
  if (folder + sizeof kLeanAnalyzeExecutable > sizeof path) return;
  std::memcpy(path + folder, kLeanAnalyzeExecutable, sizeof kLeanAnalyzeExecutable);
  if (::access(path, X_OK) != 0) return;
  // The environment plus the hand-off variable (an earlier value of it dropped).
  static char marker[] = "ROUGHSCAN_ANALYZE_HANDOFF=1";
  static_assert(sizeof marker == sizeof kAnalyzeHandoffVariable + 2);
  constexpr std::size_t kMaxVariables = 8192;
  static char* environment[kMaxVariables + 2];
  std::size_t count = 0;
  for (char** e = envp; e && *e; ++e) {
    if (std::strncmp(*e, marker, sizeof kAnalyzeHandoffVariable) == 0) continue;
    if (count == kMaxVariables) return;
    environment[count++] = *e;
  }
  environment[count++] = marker;
  environment[count] = nullptr;
  ::execve(path, argv, environment);  // returns only on failure: run in process
}

}  // namespace
}  // namespace roughscan::app

// The pre-initialiser entry (the executable's only one).
[[gnu::used, gnu::section(".preinit_array")]] static void (*analyze_handoff)(int, char**, char**) =
    &roughscan::app::HandAnalyzeToLeanExecutable;
