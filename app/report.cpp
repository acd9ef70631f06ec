#include "app/report.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <type_traits>

#include "app/sweep_store.hpp"
#include "core/base/choice.hpp"

namespace roughscan::app {

namespace {

using core::IsDoubleArray;  // core/base/config_schema.hpp

// Builds the JSON object of a struct through its VisitFields.
class JsonWriter {
 public:
  explicit JsonWriter(Json& out) : out_(out) {}

  template <class T>
  void Field(std::string_view key, T& value, const core::FieldSpec& /*spec*/) {
    if constexpr (std::is_same_v<T, double>) {
      out_[std::string(key)] = JsonNumber(value);
    } else if constexpr (std::is_same_v<T, std::vector<double>> || IsDoubleArray<T>::value) {
      Json list = Json::array();
      for (double v : value) list.push_back(JsonNumber(v));
      out_[std::string(key)] = list;
    } else if constexpr (core::Choice<T>) {
      out_[std::string(key)] = std::string(core::ChoiceName(value));
    } else {
      out_[std::string(key)] = value;
    }
  }

  template <class S>
  void Section(std::string_view key, S& sub, std::string_view /*doc*/) {
    Json obj = Json::object();
    JsonWriter w(obj);
    sub.VisitFields(w);
    out_[std::string(key)] = obj;
  }

  template <class S>
  void List(std::string_view key, std::vector<S>& items, std::string_view /*doc*/) {
    Json list = Json::array();
    for (auto& item : items) {
      Json obj = Json::object();
      JsonWriter w(obj);
      item.VisitFields(w);
      list.push_back(obj);
    }
    out_[std::string(key)] = list;
  }

 private:
  Json& out_;
};

std::string CsvNumber(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string CsvStd(double variance_m2) {
  return std::isfinite(variance_m2) && variance_m2 >= 0 ? CsvNumber(std::sqrt(variance_m2)) : "";
}

// The ground truth's cells of one series.csv row (per scale: the frame's, the running
// average's), appended after the frame's other cells.
void AppendGroundCells(std::string& out, std::size_t scales, const eval::FrameScore& f) {
  for (std::size_t s = 0; s < scales; ++s)
    for (const std::vector<double>* v : {&f.ground_variance_m2, &f.ground_avg_variance_m2}) {
      out += ',';
      out += CsvStd(s < v->size() ? (*v)[s] : std::nan(""));
    }
}

// series.csv's noise columns (after the older ones, so their positions do not move): per
// scale the frame's noise floor, and the running average's corrected std with the 95 %
// intervals of the corrected and the uncorrected average (core::SummariseRoughness over the
// same K frames); then the frame's height noise s (mean square and MAD estimates).
std::string SeriesUncertaintyHeader(const std::vector<double>& scales_m) {
  std::string out;
  for (double s : scales_m) {
    const std::string l = ScaleLabel(s);
    for (const char* name : {",noise_floor_std_", ",avg_corrected_std_", ",avg_corrected_ci_low_",
                             ",avg_corrected_ci_high_", ",avg_std_ci_low_", ",avg_std_ci_high_"}) {
      out += name;
      out += l;
    }
  }
  return out + ",height_noise_std_m,height_noise_mad_std_m";
}

std::string SeriesUncertaintyCells(const eval::FrameScore& f, std::size_t scales) {
  std::string out;
  for (std::size_t s = 0; s < scales; ++s) {
    const double floor = s < f.noise_floor_variance_m2.size() ? f.noise_floor_variance_m2[s] : NAN;
    out += ',';
    out += CsvStd(floor);
    const core::ScaleRoughness r =
        s < f.avg_roughness.size() ? f.avg_roughness[s] : core::ScaleRoughness{};
    for (double v : {r.corrected_std_m, r.corrected_ci_low_m, r.corrected_ci_high_m, r.std_ci_low_m,
                     r.std_ci_high_m}) {
      out += ',';
      out += CsvNumber(v);
    }
  }
  out += ',';
  out += CsvStd(f.noise_variance_m2);
  out += ',';
  out += CsvStd(f.noise_mad_variance_m2);
  return out;
}

}  // namespace

Json JsonNumber(double value) { return std::isfinite(value) ? Json(value) : Json(nullptr); }

Json JsonNumbers(const std::vector<double>& values) {
  Json list = Json::array();
  for (double v : values) list.push_back(JsonNumber(v));
  return list;
}

Json ScenarioToJson(const Scenario& scenario) {
  Json out = Json::object();
  JsonWriter w(out);
  Scenario copy = scenario;  // VisitFields takes non-const references
  copy.VisitFields(w);
  return out;
}

namespace {
// The noise floor, corrected sigma and 95 % intervals per scale (core/measure/noise_floor.hpp),
// added to the report's roughness section.
void AddRoughnessUncertainty(const eval::RunScores& scores, Json& roughness) {
  std::vector<double> uncorrected, corrected, floor;
  Json ci = Json::array(), ci_uncorrected = Json::array(), ci_corrected = Json::array();
  Json upper = Json::array(), batches = Json::array(), rejected = Json::array();
  const auto pair = [](double lo, double hi) {
    return Json::array({JsonNumber(lo), JsonNumber(hi)});
  };
  for (const core::ScaleRoughness& r : scores.roughness) {
    uncorrected.push_back(r.std_m);
    corrected.push_back(r.corrected_std_m);
    floor.push_back(r.noise_floor_std_m);
    ci.push_back(pair(r.CiLow(scores.correction) * scores.occlusion_factor,
                      r.CiHigh(scores.correction) * scores.occlusion_factor));
    ci_uncorrected.push_back(pair(r.std_ci_low_m, r.std_ci_high_m));
    ci_corrected.push_back(pair(r.corrected_ci_low_m, r.corrected_ci_high_m));
    upper.push_back(r.upper_bound);
    batches.push_back(r.batches);
    rejected.push_back(r.rejected_frames);
  }
  roughness["noise_correction"] = std::string(core::ChoiceName(scores.correction));
  roughness["std_ci95_m"] = ci;  // of estimated_std_m, the headline
  roughness["uncorrected_std_m"] = JsonNumbers(uncorrected);
  roughness["uncorrected_std_ci95_m"] = ci_uncorrected;
  roughness["corrected_std_m"] = JsonNumbers(corrected);
  roughness["corrected_std_ci95_m"] = ci_corrected;
  roughness["corrected_upper_bound"] = upper;
  roughness["noise_floor_std_m"] = JsonNumbers(floor);
  roughness["height_noise_std_m"] = JsonNumber(scores.noise_std_m);
  roughness["ci_batches"] = batches;
  // Frames left out of the corrected value as gross outliers (kOutlierFrameRobustSigmas).
  roughness["corrected_rejected_frames"] = rejected;
  // The occlusion correction on the headline (core/measure/occlusion_correction.hpp).
  roughness["occlusion_gain"] = scores.occlusion_gain;
  roughness["occlusion_missing_fraction"] = JsonNumber(scores.profile_missing_fraction);
  roughness["occlusion_factor"] = scores.occlusion_factor;
}
}  // namespace

Json BuildReport(const Scenario& scenario, const eval::RunScores& scores) {
  Json r = Json::object();
  r["roughscan_version"] = ROUGHSCAN_VERSION;
  r["scenario"] = scenario.name;
  r["scenario_file"] = scenario.source.file.string();
  r["seed"] = scenario.seed;
  r["backend"] = scenario.backend;
  r["frames"] = scores.frames;
  r["frames_requested"] = scenario.frames;
  r["scales_m"] = JsonNumbers(scores.scales_m);
  r["roughness"] = {
      {"estimated_std_m", JsonNumbers(scores.estimated_std_m)},
      {"ground_true_std_m", JsonNumbers(scores.ground_true_std_m)},
      {"paired_true_std_m", JsonNumbers(scores.paired_true_std_m)},
      {"true_std_m", JsonNumbers(scores.true_std_m)},
      {"relative_error", JsonNumbers(scores.relative_error)},
      {"paired_relative_error", JsonNumbers(scores.paired_relative_error)},
      {"paired_frames", scores.paired_frames},
      {"running_average_frames", scenario.processing.running_average_frames},
  };
  AddRoughnessUncertainty(scores, r["roughness"]);
  r["profile"] = {
      {"height_rmse_m", JsonNumber(scores.height_rmse_m)},
      {"detected_fraction", JsonNumber(scores.detected_fraction)},
      {"visible_rows", scores.visible_rows},
      {"detected_rows", scores.detected_rows},
      {"ground_rows", scores.ground_rows},
      {"hidden_fraction", JsonNumber(scores.hidden_fraction)},
      {"missing_fraction", JsonNumber(scores.missing_fraction)},
      {"detection_tolerance_px", eval::kDetectionTolerancePx},
  };
  r["measurement"] = {
      {"measured_frames", scores.measured_frames},
      {"no_measurement_frames", scores.no_measurement_frames},
  };
  r["timing"] = {
      {"core_ms_per_frame_median", JsonNumber(scores.core_ms_median)},
      {"render_ms_per_frame_median", JsonNumber(scores.render_ms_median)},
  };
  r["config"] = ScenarioToJson(scenario);
  return r;
}

std::string ScaleLabel(double scale_m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6gmm", scale_m * 1000.0);
  return buf;
}

std::string SeriesCsv(const std::vector<double>& scales_m,
                      const std::vector<eval::FrameScore>& frames) {
  std::string out = "frame,time_s,distance_m,true_class,est_class";
  for (double s : scales_m) {
    const std::string l = ScaleLabel(s);
    out += ",est_std_" + l + ",avg_std_" + l + ",true_std_" + l + ",true_avg_std_" + l;
  }
  out += ",measured,detected_fraction,motion_px,true_shift_px,class_confidence";
  for (double s : scales_m) {
    const std::string l = ScaleLabel(s);
    out += ",ground_true_std_" + l + ",ground_true_avg_std_" + l;
  }
  out += SeriesUncertaintyHeader(scales_m) + "\n";
  for (const auto& f : frames) {
    out += std::to_string(f.frame) + "," + CsvNumber(f.time_s) + "," + CsvNumber(f.distance_m) +
           "," + f.true_class + "," + f.est_class;
    for (std::size_t s = 0; s < scales_m.size(); ++s) {
      const auto at = [s](const std::vector<double>& v) {
        return s < v.size() ? v[s] : std::nan("");
      };
      // One append per cell: GCC 12 warns (-Wrestrict, a known false positive of
      // `"," + std::string&&` inlined at -O3) on the chained form.
      for (const std::vector<double>* v :
           {&f.est_variance_m2, &f.avg_variance_m2, &f.true_variance_m2, &f.true_avg_variance_m2}) {
        out += ',';
        out += CsvStd(at(*v));
      }
    }
    const double detected =
        f.rows.visible > 0 ? static_cast<double>(f.rows.detected) / f.rows.visible : std::nan("");
    out += std::string(",") + (f.has_measurement ? "1" : "0") + "," + CsvNumber(detected) + "," +
           CsvNumber(f.motion_px) + "," + CsvNumber(f.true_shift_px) + "," +
           CsvNumber(f.class_confidence);
    AppendGroundCells(out, scales_m.size(), f);
    out += SeriesUncertaintyCells(f, scales_m.size()) + "\n";
  }
  return out;
}

void WriteRunFiles(const std::filesystem::path& out_dir, const Json& report,
                   const std::string& series_csv) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec)
    throw std::runtime_error(out_dir.string() +
                             ": cannot create the output folder: " + ec.message());
  WriteFileAtomic(out_dir / "series.csv", series_csv);
  WriteFileAtomic(out_dir / "report.json", report.dump(2) + "\n");
}

}  // namespace roughscan::app
