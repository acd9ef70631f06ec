// A stand-in for `roughscan-full` in the dispatcher's tests (tests/app/cli_test.cpp): prints
// what it was started with, so a run through `roughscan` can be compared with a run of it
// directly: its pid, argv (argv[0] included), working directory, environment in order,
// whether SIGPIPE and SIGXFSZ are ignored, and standard input's bytes on stdout; one line
// on stderr. Then `exit N` exits N, `signal` dies of SIGTERM, anything else exits 0.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

// Whether `signal` is ignored (its disposition inherited across exec).
bool Ignored(int signal) {
  struct sigaction action {};
  ::sigaction(signal, nullptr, &action);
  return action.sa_handler == SIG_IGN;
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("pid %ld\nargc %d\n", static_cast<long>(::getpid()), argc);
  for (int i = 0; i < argc; ++i) std::printf("argv[%d] [%s]\n", i, argv[i]);
  char cwd[4096];
  std::printf("cwd [%s]\n", ::getcwd(cwd, sizeof cwd) ? cwd : "?");
  for (char** e = environ; *e; ++e) std::printf("env [%s]\n", *e);
  std::printf("SIGPIPE ignored %d, SIGXFSZ ignored %d\nstdin [", Ignored(SIGPIPE),
              Ignored(SIGXFSZ));
  char buffer[4096];
  for (ssize_t n; (n = ::read(0, buffer, sizeof buffer)) > 0;)
    std::fwrite(buffer, 1, static_cast<std::size_t>(n), stdout);
  std::printf("]\n");
  std::fflush(stdout);
  std::fprintf(stderr, "stand-in: error: the stand-in's one line\n");
  if (argc >= 3 && std::strcmp(argv[1], "exit") == 0) return std::atoi(argv[2]);
  if (argc >= 2 && std::strcmp(argv[1], "signal") == 0) {
    std::signal(SIGTERM, SIG_DFL);
    std::raise(SIGTERM);
  }
  return 0;
}
