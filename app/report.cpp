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

template <class T>
struct IsDoubleArray : std::false_type {};
template <std::size_t N>
struct IsDoubleArray<std::array<double, N>> : std::true_type {};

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
  out += '\n';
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
    out += '\n';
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
