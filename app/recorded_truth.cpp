#include "app/recorded_truth.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "app/verbs.hpp"
#include "core/base/math.hpp"
#include "core/base/surface_class.hpp"

namespace roughscan::app {

namespace {

using PlainJson = nlohmann::json;
using core::kNaN;  // core/base/math.hpp
constexpr int kMaxProfileSamples = 8192;

// Numbers with NaN as null, and back.
PlainJson PlainNumbers(const std::vector<double>& values) {
  PlainJson out = PlainJson::array();
  for (double v : values) out.push_back(std::isfinite(v) ? PlainJson(v) : PlainJson(nullptr));
  return out;
}
std::vector<double> NumbersOf(const PlainJson& array) {
  std::vector<double> out;
  out.reserve(array.size());
  for (const PlainJson& v : array) out.push_back(v.is_number() ? v.get<double>() : kNaN);
  return out;
}

// One stripe's truth as JSON, with its true profile sampled over the lateral span.
PlainJson StripeJson(const sim::Simulator& simulator, int s, const sim::StripeTruth& t) {
  PlainJson j;
  j["lateral_m"] = PlainNumbers(t.lateral_m);
  j["height_m"] = PlainNumbers(t.height_m);
  j["lit"] = t.lit;
  j["visible"] = t.visible;
  j["col_px"] = PlainNumbers(t.col_px);
  // The span of the lit points plus 5 % each side, every kTrueProfileStep_m.
  double lo = INFINITY, hi = -INFINITY;
  for (double y : t.lateral_m)
    if (std::isfinite(y)) lo = std::min(lo, y), hi = std::max(hi, y);
  std::vector<double> y, z;
  if (hi > lo) {
    const double margin = 0.05 * (hi - lo);
    lo -= margin, hi += margin;
    const double step = std::max(kTrueProfileStep_m, (hi - lo) / (kMaxProfileSamples - 1));
    for (double v = lo; v <= hi; v += step) y.push_back(v);
    simulator.TrueProfile(s, y, z);
    j["profile_y0_m"] = lo;
    j["profile_dy_m"] = step;
  } else {
    j["profile_y0_m"] = 0.0;
    j["profile_dy_m"] = 0.0;
  }
  j["profile_z_m"] = PlainNumbers(z);
  return j;
}

std::vector<std::uint8_t> BytesOf(const PlainJson& array) {
  std::vector<std::uint8_t> out;
  for (const PlainJson& v : array) out.push_back(v.get<std::uint8_t>());
  return out;
}

}  // namespace

void QueryLog::TrueProfile(int stripe, const std::vector<double>& lateral_m,
                           std::vector<double>& height_m) const {
  simulator_.TrueProfile(stripe, lateral_m, height_m);
  queries_.push_back({stripe, lateral_m, height_m});
}

TruthRecorder::TruthRecorder(const std::filesystem::path& dir, const sim::Simulator& simulator,
                             const QueryLog* log)
    : path_(dir / kTruthFileName), simulator_(simulator), log_(log) {
  std::filesystem::create_directories(dir);
  file_ = std::fopen(path_.c_str(), "a");
  if (!file_) throw std::runtime_error(path_.string() + ": cannot open for writing");
}

TruthRecorder::~TruthRecorder() {
  if (file_) std::fclose(file_);
}

void TruthRecorder::OnFrame(const core::Frame& frame, const core::FrameResult*,
                            const core::FrameTiming&) {
  // The frame's truth as one line, appended and flushed before the frame's own line.
  const sim::GroundTruth& truth = simulator_.truth();
  PlainJson line;
  line["frame"] = frame.index;
  line["distance_m"] = truth.distance_m;
  line["true_shift_px"] = truth.true_shift_px;
  line["class"] = std::string(core::SurfaceClassName(truth.class_under_stripe));
  line["pose"] = {truth.pose.x_m, truth.pose.y_m, truth.pose.heading_rad};
  line["stripes"] = PlainJson::array();
  for (std::size_t s = 0; s < truth.stripes.size(); ++s)
    line["stripes"].push_back(StripeJson(simulator_, static_cast<int>(s), truth.stripes[s]));
  // The exact answers the recorder's scoring got on this frame.
  line["queries"] = PlainJson::array();
  if (log_) {
    for (const QueryLog::Query& q : log_->queries())
      line["queries"].push_back({{"stripe", q.stripe},
                                 {"lateral_m", PlainNumbers(q.lateral_m)},
                                 {"height_m", PlainNumbers(q.height_m)}});
    log_->Clear();
  }
  const std::string text = line.dump() + "\n";
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() || std::fflush(file_) != 0)
    throw std::runtime_error(path_.string() + ": write failed");
}

bool HasRecordedTruth(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(dir / kTruthFileName, ec);
}

RecordedTruth::RecordedTruth(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / kTruthFileName;
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::string text;
  std::vector<std::string> lines;
  while (std::getline(in, text)) lines.push_back(text);
  for (std::size_t n = 0; n < lines.size(); ++n) {
    // A cut last line (a killed recorder) is skipped; any other bad line is bad input.
    const PlainJson line = PlainJson::parse(lines[n], nullptr, false);
    if (line.is_discarded() || !line.is_object()) {
      if (n + 1 == lines.size()) break;
      throw InputError(path.string() + ":" + std::to_string(n + 1) + ": not a JSON object");
    }
    try {
      FrameTruth f;
      f.truth.distance_m = line.at("distance_m").get<double>();
      f.truth.true_shift_px = line.at("true_shift_px").get<double>();
      f.truth.class_under_stripe = core::ParseSurfaceClass(line.at("class").get<std::string>())
                                       .value_or(core::SurfaceClass::kUnknown);
      const PlainJson& pose = line.at("pose");
      f.truth.pose = {pose.at(0).get<double>(), pose.at(1).get<double>(), pose.at(2).get<double>()};
      for (const PlainJson& s : line.at("stripes")) {
        sim::StripeTruth t;
        t.lateral_m = NumbersOf(s.at("lateral_m"));
        t.height_m = NumbersOf(s.at("height_m"));
        t.lit = BytesOf(s.at("lit"));
        t.visible = BytesOf(s.at("visible"));
        t.col_px = NumbersOf(s.at("col_px"));
        f.truth.stripes.push_back(std::move(t));
        f.profiles.push_back({s.at("profile_y0_m").get<double>(),
                              s.at("profile_dy_m").get<double>(), NumbersOf(s.at("profile_z_m"))});
      }
      for (const PlainJson& q : line.value("queries", PlainJson::array()))
        f.queries.push_back(
            {q.at("stripe").get<int>(), NumbersOf(q.at("lateral_m")), NumbersOf(q.at("height_m"))});
      frames_[line.at("frame").get<std::int64_t>()] = std::move(f);
    } catch (const PlainJson::exception& e) {
      throw InputError(path.string() + ":" + std::to_string(n + 1) + ": " + e.what());
    }
  }
}

void RecordedTruth::OnFrame(const core::Frame& frame, const core::FrameResult*,
                            const core::FrameTiming&) {
  const auto it = frames_.find(frame.index);
  current_ = it == frames_.end() ? &empty_ : &it->second;
}

void RecordedTruth::TrueProfile(int stripe, const std::vector<double>& lateral_m,
                                std::vector<double>& height_m) const {
  // A recorded query at exactly these positions (NaN equal to NaN): its exact answer.
  const auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
    return true;
  };
  for (const QueryLog::Query& q : current_->queries)
    if (q.stripe == stripe && same(q.lateral_m, lateral_m)) {
      height_m = q.height_m;
      return;
    }
  // Otherwise linear interpolation between the two kept samples around each position.
  height_m.assign(lateral_m.size(), kNaN);
  if (stripe < 0 || static_cast<std::size_t>(stripe) >= current_->profiles.size()) return;
  const SampledProfile& p = current_->profiles[stripe];
  if (!(p.dy_m > 0.0) || p.z_m.size() < 2) return;
  for (std::size_t i = 0; i < lateral_m.size(); ++i) {
    const double u = (lateral_m[i] - p.y0_m) / p.dy_m;
    if (!(u >= 0.0) || u > static_cast<double>(p.z_m.size() - 1)) continue;
    const std::size_t k = std::min(static_cast<std::size_t>(u), p.z_m.size() - 2);
    const double t = u - static_cast<double>(k);
    height_m[i] = p.z_m[k] + t * (p.z_m[k + 1] - p.z_m[k]);  // NaN when either is NaN
  }
}

}  // namespace roughscan::app
