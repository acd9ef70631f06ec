# Fails the configure step when the dependency direction of docs/design.md §2 is broken:
# core/ may not include sim/, hw/, app/, eval/, Embree or camera I/O; each core/ sub-library
# includes only the sub-libraries it may depend on (the arrows in core/CMakeLists.txt);
# no public sim/ header includes Embree; eval/ includes only core/ and sim/ of the project
# (not hw/ or app/), and no Embree; hw/ and tests/hw/ include nothing of sim/.
# tests/app/layering_test also checks this at test
# time, from the same table (ROUGHSCAN_CORE_ALLOWED below, passed to the test).
set(ROUGHSCAN_CORE_ALLOWED
  "base:base"
  "measure:base,measure"
  "classify:base,classify"
  "survey:base,survey"
  "navigation:base,measure,survey,navigation"
  CACHE INTERNAL "core/ sub-library -> the core/ sub-libraries it may include")

# Fails the configure step when one of `files` has a line matching `regex`; `why` ends the
# message.
function(roughscan_forbid_includes files regex why)
  foreach(f IN LISTS files)
    file(STRINGS ${f} bad REGEX "${regex}")
    if(bad)
      message(FATAL_ERROR "layering: ${f} includes ${bad}; ${why}")
    endif()
  endforeach()
endfunction()

function(roughscan_check_layering)
  file(GLOB_RECURSE core_files ${PROJECT_SOURCE_DIR}/core/*.hpp ${PROJECT_SOURCE_DIR}/core/*.cpp)
  foreach(f IN LISTS core_files)
    file(STRINGS ${f} bad REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](sim|hw|app|eval)/|^[ \t]*#[ \t]*include[ \t]*[<\"](embree|opencv2/videoio)")
    if(bad)
      message(FATAL_ERROR "layering: ${f} includes ${bad}; core/ depends on Eigen and OpenCV only")
    endif()
    file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/core ${f})
    if(NOT rel MATCHES "/")
      message(FATAL_ERROR "layering: ${f} sits directly in core/; put it in one of its sub-libraries")
    endif()
    string(REGEX REPLACE "/.*" "" group "${rel}")
    set(allowed "")
    foreach(entry IN LISTS ROUGHSCAN_CORE_ALLOWED)
      if(entry MATCHES "^${group}:(.*)$")
        string(REPLACE "," ";" allowed "${CMAKE_MATCH_1}")
      endif()
    endforeach()
    if(NOT allowed)
      message(FATAL_ERROR "layering: core/${group}/ is not a known sub-library (cmake/CheckLayering.cmake)")
    endif()
    file(STRINGS ${f} includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]core/")
    foreach(line IN LISTS includes)
      string(REGEX MATCH "core/([a-z_]+)/" _ "${line}")
      if(NOT CMAKE_MATCH_1 OR NOT CMAKE_MATCH_1 IN_LIST allowed)
        message(FATAL_ERROR "layering: ${f} includes '${line}'; core/${group}/ may include only core/{${allowed}}/")
      endif()
    endforeach()
  endforeach()
  set(inc "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  file(GLOB_RECURSE eval_files ${PROJECT_SOURCE_DIR}/eval/*.hpp ${PROJECT_SOURCE_DIR}/eval/*.cpp)
  roughscan_forbid_includes("${eval_files}" "${inc}(hw|app)/|${inc}embree"
    "eval/ may depend on core/ and sim/ only")
  # hw/ and its tests depend on no sim/ source (the head is described by core types).
  file(GLOB_RECURSE hw_files ${PROJECT_SOURCE_DIR}/hw/*.hpp ${PROJECT_SOURCE_DIR}/hw/*.cpp
       ${PROJECT_SOURCE_DIR}/tests/hw/*.hpp ${PROJECT_SOURCE_DIR}/tests/hw/*.cpp)
  roughscan_forbid_includes("${hw_files}" "${inc}sim/" "hw/ and tests/hw/ depend on no sim/ source")
  file(GLOB sim_headers ${PROJECT_SOURCE_DIR}/sim/*.hpp)
  roughscan_forbid_includes("${sim_headers}" "${inc}embree"
    "a public sim/ header may not include Embree; keep it in sim/detail/")
endfunction()
