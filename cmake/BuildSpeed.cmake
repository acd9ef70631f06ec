# Build time (docs/reliability.md, "CI time"): CI builds everything twice on 2 cores (the
# Release build, then the clang sanitizer build), so the cost of compiling and linking is
# most of `make test`'s wall time. Two switches, both on by default, neither changing what
# the libraries compute:
#
#   ROUGHSCAN_LLD    link with lld where the compiler accepts -fuse-ld=lld (GNU ld otherwise):
#                    the `roughscan` executable links in 0.24 s of CPU instead of 1.44 s.
#   ROUGHSCAN_UNITY  unity builds of the libraries and the executable (CMake's UNITY_BUILD,
#                    batches of ROUGHSCAN_UNITY_BATCH sources): the heavy headers (OpenCV,
#                    Eigen, nlohmann/json, yaml-cpp, CLI11) are parsed once per batch instead
#                    of once per source. Sources must therefore not define the same name in
#                    their anonymous namespaces (docs/CONTRIBUTING.md, "Unity builds");
#                    shared constants live in core/base/math.hpp. Tests and benchmarks are
#                    one source per binary and are not batched.
option(ROUGHSCAN_LLD "Link with lld when the compiler accepts -fuse-ld=lld" ON)
option(ROUGHSCAN_UNITY "Unity builds of the libraries and the executable" ON)
set(ROUGHSCAN_UNITY_BATCH 8 CACHE STRING "Sources per unity batch (ROUGHSCAN_UNITY)")

if(ROUGHSCAN_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" ROUGHSCAN_HAVE_LLD)
  if(ROUGHSCAN_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

# roughscan_unity(TARGET...): batch each TARGET's sources (ROUGHSCAN_UNITY).
function(roughscan_unity)
  if(ROUGHSCAN_UNITY)
    foreach(target IN LISTS ARGN)
      set_target_properties(${target} PROPERTIES UNITY_BUILD ON
        UNITY_BUILD_BATCH_SIZE ${ROUGHSCAN_UNITY_BATCH})
      # A source's Impl with a member of an anonymous-namespace type is fine in its own
      # translation unit; included into a unity source, GCC takes it for a header's class
      # and warns (-Wsubobject-linkage). Off for batched targets only.
      target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-subobject-linkage>)
    endforeach()
  endif()
endfunction()
