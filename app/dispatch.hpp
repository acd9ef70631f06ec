// `roughscan` is a small dispatcher (app/main.cpp): the command line's verbs but `analyze`
// need the simulator, the hardware verbs and about 28 shared libraries (Embree, TBB, OpenCV,
// OpenImageIO, yaml-cpp...), whose loading and relocation alone cost more CPU than reading a
// 1e6-sample profile (docs/roughness.md, "`roughscan analyze` on long profiles"). So
// `roughscan` links only what `analyze` needs (like the lean `roughscan-analyze`, statically
// where the toolchain can: app/CMakeLists.txt) and
//   - runs `roughscan analyze ARGS` (argv[1] is "analyze") in its own process, as the full
//     program would: the same root command, options, output, error lines naming `roughscan`
//     and exit codes (RunAnalyzeAsRoughscan);
//   - for anything else (every other verb, --help, --version, no verb, a misspelt verb)
//     replaces itself (execve) by the full program, `roughscan-full`, with the same argv
//     (argv[0] included) and the same environment (ExecFullProgram). The process, its working
//     directory, open files (stdin, stdout, stderr), signal dispositions and parent stay;
//     exit codes and signals are the full program's.
// The full program is looked for beside this executable (the build tree: build/app/) and then
// in the install layout's libexec folder (PREFIX/bin/roughscan -> PREFIX/libexec/roughscan-full).
// roughscan-full, started directly, is the whole command line, `analyze` included; sweeps run
// their runs as it (/proc/self/exe).
#pragma once

#include <string>
#include <vector>

#include "app/verbs.hpp"

namespace roughscan::app {

// The root command's description (`roughscan --help`), the same in every executable.
inline constexpr char kRoughscanDescription[] =
    "roughscan: ground roughness from a camera and a laser stripe, simulated or real";
// The full program's file name.
inline constexpr char kFullProgram[] = "roughscan-full";

// Runs `action` (a parsed verb) with its faults as one line after `program`: "PROGRAM: error:
// ..." and exit code 2 for bad input, "PROGRAM: failed: ..." and 1 for a runtime failure, as
// the full program's main() does. A write beyond the file-size limit fails instead of killing.
int RunVerbAction(const VerbAction& action, const char* program);

// `roughscan analyze ARGS` (argv[1] is "analyze") in this process: roughscan's root command
// (description, --version) with only this verb, parsed as app/verbs.cpp's Main parses it.
int RunAnalyzeAsRoughscan(int argc, char** argv);

// Where the full program is looked for, in order, for the executable at `self` (an absolute
// path): its folder, then the install layout's libexec folder relative to it (lexically
// normalised: /p/bin/roughscan gives /p/bin/roughscan-full, /p/libexec/roughscan-full).
std::vector<std::string> FullProgramCandidates(const std::string& self);

// Replaces this process by the first of FullProgramCandidates(/proc/self/exe) that exists,
// with `argv` and the environment unchanged; nothing is done to the process before. Returns
// only when that fails, after one line on stderr naming the path(s) tried and why: exit code 2.
int ExecFullProgram(char** argv);

}  // namespace roughscan::app
