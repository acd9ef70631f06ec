// main() for every benchmark binary. Debian 12's Google Benchmark (1.7.1) predates
// --benchmark_dry_run, so it is handled here: each case runs for a token time only, which
// keeps benchmarks alive under ctest without measuring anything.
#include <cstring>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

int main(int argc, char** argv) {
  std::vector<char*> args;
  static std::string min_time = "--benchmark_min_time=0.000001";
  static std::string reps = "--benchmark_repetitions=1";
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--benchmark_dry_run") == 0 ||
        std::strcmp(argv[i], "--benchmark_dry_run=true") == 0) {
      args.push_back(min_time.data());
      args.push_back(reps.data());
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
