#include "app/verbs.hpp"

int main(int argc, char** argv) { return roughscan::app::Main(argc, argv); }
