// `roughscan analyze ...` run by the lean `roughscan-analyze` (docs/roughness.md, "`roughscan
// analyze` on long profiles"): the main executable loads Embree, TBB, OpenCV and the other
// libraries of the simulator and the hardware verbs, whose initialisers cost more than a
// 1e6-sample profile's parsing. So, before any of them runs (app/analyze_handoff.cpp, from
// the executable's pre-initialisers), `roughscan analyze ARGS` replaces itself (execve) by
// the `roughscan-analyze` that sits beside it (same folder, as built and installed), with the
// same argv and the variable below set; that executable then behaves as `roughscan analyze`:
// the same root command, options, output, error lines (naming `roughscan`) and exit codes.
// Without it beside the executable, or with ROUGHSCAN_ANALYZE_IN_PROCESS set to anything
// non-empty, the verb runs in the main executable as before.
#pragma once

namespace roughscan::app {

// Set (to "1") in the environment of the handed-off process; roughscan-analyze removes it.
inline constexpr char kAnalyzeHandoffVariable[] = "ROUGHSCAN_ANALYZE_HANDOFF";
// Non-empty: `roughscan analyze` keeps the verb in its own process.
inline constexpr char kAnalyzeInProcessVariable[] = "ROUGHSCAN_ANALYZE_IN_PROCESS";
// The lean executable's file name, looked for beside the main one.
inline constexpr char kLeanAnalyzeExecutable[] = "roughscan-analyze";
// The root command's description (`roughscan --help`), the same in both executables.
inline constexpr char kRoughscanDescription[] =
    "roughscan: ground roughness from a camera and a laser stripe, simulated or real";

}  // namespace roughscan::app
