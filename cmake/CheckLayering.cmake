# Fails the configure step when the dependency direction of DESIGN.md §2 is broken:
# core/ may not include sim/, hw/, app/, Embree or camera I/O, and no public sim/
# header may include Embree. tests/app/layering_test also checks this at test time.
function(roughscan_check_layering)
  file(GLOB_RECURSE core_files ${PROJECT_SOURCE_DIR}/core/*.hpp ${PROJECT_SOURCE_DIR}/core/*.cpp)
  foreach(f IN LISTS core_files)
    file(STRINGS ${f} bad REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](sim|hw|app)/|^[ \t]*#[ \t]*include[ \t]*[<\"](embree|opencv2/videoio)")
    if(bad)
      message(FATAL_ERROR "layering: ${f} includes ${bad}; core/ depends on Eigen and OpenCV only")
    endif()
  endforeach()
  file(GLOB sim_headers ${PROJECT_SOURCE_DIR}/sim/*.hpp)
  foreach(f IN LISTS sim_headers)
    file(STRINGS ${f} bad REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]embree")
    if(bad)
      message(FATAL_ERROR "layering: public header ${f} includes Embree; keep it in sim/detail/")
    endif()
  endforeach()
endfunction()
