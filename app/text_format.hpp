// printf into a std::string, for the report's and the terminal's text (one definition: the
// run summary, the run health lines and the stripe-visibility diagnosis share it).
#pragma once

#include <string>

namespace roughscan::app {

// The formatted text, cut at 1023 characters.
std::string Printf(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace roughscan::app
