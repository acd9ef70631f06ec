// `roughscan`, the command line: a dispatcher (app/dispatch.hpp) that runs `analyze` itself
// and hands everything else to the full program, `roughscan-full` (app/full_main.cpp).
#include <cstring>

#include "app/dispatch.hpp"

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "analyze") == 0)
    return roughscan::app::RunAnalyzeAsRoughscan(argc, argv);
  return roughscan::app::ExecFullProgram(argv);
}
