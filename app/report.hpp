// The run's outputs (docs/design.md §7): report.json with the fixed keys and series.csv with one
// row per frame, both written atomically (temporary file in the same folder + rename), so
// a reader never sees half a file. JSON numbers are never NaN or inf: a missing value is
// null, and frames without a measurement are counted.
//
// report.json (keys in this order; sections other issues add come after `timing`):
//   roughscan_version, scenario, scenario_file, seed, backend, frames, frames_requested,
//   scales_m, roughness{estimated_std_m, ground_true_std_m, paired_true_std_m, true_std_m
//   (= paired_true_std_m), relative_error (against the ground truth),
//   paired_relative_error, paired_frames, running_average_frames, ... occlusion_gain,
//   occlusion_missing_fraction, occlusion_factor (estimated_std_m includes the factor)},
//   profile{height_rmse_m,
//   detected_fraction, visible_rows, detected_rows, ground_rows, hidden_fraction,
//   missing_fraction,
//   detection_tolerance_px}, measurement{measured_frames,
//   no_measurement_frames}, timing{core_ms_per_frame_median, render_ms_per_frame_median},
//   config (the scenario as run, every key)
// Everything but `timing` is a pure function of the scenario and seed.
//
// series.csv columns: frame,time_s,distance_m,true_class,est_class, then per scale S (in
// millimetres, e.g. 100mm) est_std_Smm (this frame), avg_std_Smm (the pipeline's running
// average), true_std_Smm (this frame's paired truth), true_avg_std_Smm (paired truth, same
// running average), then measured,detected_fraction,motion_px,true_shift_px,
// class_confidence (posterior of est_class, app/experiments.hpp), then per scale
// ground_true_std_Smm,ground_true_avg_std_Smm (the ground truth, eval/scoring.hpp).
// Empty cell: no value.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/scenario.hpp"
#include "eval/scoring.hpp"

namespace roughscan::app {

using Json = nlohmann::ordered_json;

// A number for JSON: null when not finite.
Json JsonNumber(double value);
Json JsonNumbers(const std::vector<double>& values);

// Every key of the scenario, as run.
Json ScenarioToJson(const Scenario& scenario);

// The report with the fixed keys.
Json BuildReport(const Scenario& scenario, const eval::RunScores& scores);

// "100mm", "12.5mm": the column suffix of a scale.
std::string ScaleLabel(double scale_m);

// The text of series.csv.
std::string SeriesCsv(const std::vector<double>& scales_m,
                      const std::vector<eval::FrameScore>& frames);

// Writes report.json and series.csv into `out_dir` (created when missing), each atomically
// (app/sweep_store.hpp WriteFileAtomic: temporary file in the folder, fsync, rename).
void WriteRunFiles(const std::filesystem::path& out_dir, const Json& report,
                   const std::string& series_csv);

}  // namespace roughscan::app
