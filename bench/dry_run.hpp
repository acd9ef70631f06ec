// Dry runs under ctest (bench/CMakeLists.txt sets ROUGHSCAN_BENCH_DRY_RUN=1 beside
// --benchmark_dry_run): cases with a fixed iteration count or a large scene read it at
// registration — static initialisation, before main() sees the flag — and shrink, so a dry
// run still runs every case's code once without spending the measurement's time.
#pragma once

#include <cstdlib>

namespace roughscan::bench {

inline bool DryRun() {
  static const bool dry = std::getenv("ROUGHSCAN_BENCH_DRY_RUN") != nullptr;
  return dry;
}

// `n` iterations when measuring, 2 in a dry run (one is the first-call path only).
inline int Iterations(int n) { return DryRun() ? 2 : n; }

// A scene extent (m): as given when measuring, at most `dry_m` in a dry run.
inline double Extent(double m, double dry_m) { return DryRun() && m > dry_m ? dry_m : m; }

}  // namespace roughscan::bench
