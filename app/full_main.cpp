// `roughscan-full`: every verb of the command line (app/verbs.cpp), with the simulator, the
// hardware verbs and their libraries. `roughscan` (app/main.cpp) execs it for every verb but
// `analyze`, with the same argv; a sweep runs its runs as it (/proc/self/exe).
#include "app/verbs.hpp"

int main(int argc, char** argv) { return roughscan::app::Main(argc, argv); }
