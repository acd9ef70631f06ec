# roughscan_eval: evaluation against the simulator's ground truth (eval/): the truth
# scorer every scoring verb adds to its frame loop, and the run scores it keeps. May depend
# on core and sim; core never includes eval/ (cmake/CheckLayering.cmake).
add_library(roughscan_eval STATIC
  scoring.cpp
  truth_scorer.cpp
)
target_include_directories(roughscan_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_eval
  PUBLIC roughscan_core roughscan_sim
  PRIVATE roughscan_warnings)
