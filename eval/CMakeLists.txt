# eval/: evaluation against the simulator's ground truth. May depend on core and sim; core
# never includes eval/ (cmake/CheckLayering.cmake). Two targets:
#   roughscan_eval_scores  the run scores (Scorer, ScoreRows): uses sim/'s truth types from
#                          its headers only, not the simulator library, so the reports and
#                          their tests (and the sanitizer subset) build without the simulator;
#   roughscan_eval         the truth scorer every scoring verb adds to its frame loop (reads
#                          the running simulator).
add_library(roughscan_eval_scores STATIC scoring.cpp)
target_include_directories(roughscan_eval_scores PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_eval_scores
  PUBLIC roughscan_core Eigen3::Eigen opencv_core
  PRIVATE roughscan_warnings)

add_library(roughscan_eval STATIC truth_scorer.cpp)
target_include_directories(roughscan_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roughscan_eval
  PUBLIC roughscan_eval_scores roughscan_core roughscan_sim
  PRIVATE roughscan_warnings)
