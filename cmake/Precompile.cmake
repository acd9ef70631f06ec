# Precompiled headers (ROUGHSCAN_PCH, on by default): the heavy third-party headers (OpenCV,
# Eigen, GoogleTest, nlohmann/json, yaml-cpp) and the common standard headers are parsed
# once per library and once for all test binaries, instead of once per source file. Only
# headers from outside the project go in, so editing a project header never rebuilds a
# PCH. A source that forgets an include still compiles with a PCH; configure with
# -DROUGHSCAN_PCH=OFF to check a change without them (CI builds with them).
option(ROUGHSCAN_PCH "Precompile the heavy third-party and standard headers" ON)

# The standard headers most sources of every folder include.
set(ROUGHSCAN_PCH_STANDARD
  <algorithm> <array> <cmath> <cstdint> <cstdio> <filesystem> <fstream> <functional> <limits>
  <map> <memory> <optional> <set> <sstream> <stdexcept> <string> <string_view> <utility>
  <vector>)

# roughscan_precompile(TARGET HEADER...): TARGET's own PCH of the standard headers and HEADER...,
# for libraries with several sources, with clang only (the sanitizer build): clang spends a
# large share of each source in parsing these headers and instantiating their templates
# (CMake passes -fpch-instantiate-templates), GCC at -O3 spends it in optimisation, so there
# the PCH's own build cost what it saved (roughscan_core: the same CPU time). CLI11 stays
# out: its header defines validator objects that every source including it constructs.
function(roughscan_precompile target)
  if(ROUGHSCAN_PCH AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_precompile_headers(${target} PRIVATE ${ROUGHSCAN_PCH_STANDARD} ${ARGN})
  endif()
endfunction()
