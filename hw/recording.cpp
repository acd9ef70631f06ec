#include "hw/recording.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "hw/image_io.hpp"

namespace roughscan::hw {

namespace fs = std::filesystem;

namespace {

constexpr const char* kIndexName = "frames.jsonl";
constexpr const char* kCalibrationName = "calibration.yaml";

void SyncFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

std::string FrameFileName(std::int64_t index, const std::string& format) {
  char name[64];
  std::snprintf(name, sizeof name, "frame_%06lld.%s", static_cast<long long>(index),
                format.c_str());
  return name;
}

}  // namespace

std::string FormatFrameRecord(const FrameRecord& r) {
  nlohmann::ordered_json j;
  j["frame"] = r.frame;
  j["file"] = r.file;
  j["time_s"] = r.time_s;
  j["pan_rad"] = r.pan_rad;
  j["tilt_rad"] = r.tilt_rad;
  j["exposure_s"] = r.exposure_s;
  j["gain"] = r.gain;
  j["laser_on"] = r.laser_on;
  j["pixel_format"] = std::string(core::ChoiceName(r.pixel_format));
  if (r.motion) {
    const FrameMotion& m = *r.motion;
    j["odometry"] = {m.odometry.x_m, m.odometry.y_m, m.odometry.heading_rad};
    j["command"] = {m.forward_m_s, m.turn_rad_s};
  }
  return j.dump();
}

std::optional<FrameRecord> ParseFrameRecord(std::string_view line, std::string* error) {
  const auto fail = [&](const std::string& why) -> std::optional<FrameRecord> {
    if (error) *error = why;
    return std::nullopt;
  };
  nlohmann::json j = nlohmann::json::parse(line.begin(), line.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return fail("not a JSON object");
  FrameRecord r;
  const auto number = [&](const char* key, double& out, bool required) -> bool {
    const auto it = j.find(key);
    if (it == j.end()) {
      if (required && error) *error = std::string("missing key '") + key + "'";
      return !required;
    }
    if (!it->is_number() || !std::isfinite(it->get<double>())) {
      if (error) *error = std::string("key '") + key + "' must be a finite number";
      return false;
    }
    out = it->get<double>();
    return true;
  };
  const auto frame = j.find("frame");
  if (frame == j.end() || !frame->is_number_integer() || frame->get<std::int64_t>() < 0)
    return fail("key 'frame' must be a non-negative integer");
  r.frame = frame->get<std::int64_t>();
  const auto file = j.find("file");
  if (file == j.end() || !file->is_string() || file->get<std::string>().empty())
    return fail("key 'file' must be a non-empty string");
  r.file = file->get<std::string>();
  // The image must sit inside the recording: no absolute paths, no "..".
  const fs::path p(r.file);
  if (p.is_absolute())
    return fail("key 'file' must be relative to the recording, got '" + r.file + "'");
  for (const auto& part : p)
    if (part == "..") return fail("key 'file' must not leave the recording, got '" + r.file + "'");
  if (!number("time_s", r.time_s, true)) return std::nullopt;
  if (!number("pan_rad", r.pan_rad, false)) return std::nullopt;
  if (!number("tilt_rad", r.tilt_rad, false)) return std::nullopt;
  if (!number("exposure_s", r.exposure_s, false)) return std::nullopt;
  if (!number("gain", r.gain, false)) return std::nullopt;
  const auto laser = j.find("laser_on");
  if (laser != j.end()) {
    if (!laser->is_boolean()) return fail("key 'laser_on' must be true or false");
    r.laser_on = laser->get<bool>();
  }
  // Absent in recordings made before it was written: full colour.
  const auto format = j.find("pixel_format");
  if (format != j.end()) {
    const auto parsed = format->is_string()
                            ? core::ParseChoice<core::PixelFormat>(format->get<std::string>())
                            : std::nullopt;
    if (!parsed)
      return fail("key 'pixel_format' must be one of " + core::ChoiceList<core::PixelFormat>() +
                  ", got " + format->dump());
    r.pixel_format = *parsed;
  }
  // Navigation recordings: both or neither.
  const auto numbers = [&](const char* key, std::size_t n, double* out) -> bool {
    const auto it = j.find(key);
    if (!it->is_array() || it->size() != n) {
      if (error)
        *error = std::string("key '") + key + "' must be a list of " + std::to_string(n) +
                 " finite numbers";
      return false;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const auto& v = (*it)[i];
      if (!v.is_number() || !std::isfinite(v.get<double>())) {
        if (error)
          *error = std::string("key '") + key + "' must be a list of " + std::to_string(n) +
                   " finite numbers";
        return false;
      }
      out[i] = v.get<double>();
    }
    return true;
  };
  const bool has_odometry = j.contains("odometry"), has_command = j.contains("command");
  if (has_odometry != has_command)
    return fail(std::string("key '") + (has_odometry ? "command" : "odometry") +
                "' is missing (a navigation frame has both 'odometry' and 'command')");
  if (has_odometry) {
    double pose[3], command[2];
    if (!numbers("odometry", 3, pose) || !numbers("command", 2, command)) return std::nullopt;
    r.motion = FrameMotion{{pose[0], pose[1], pose[2]}, command[0], command[1]};
  }
  return r;
}

RecordingWriter::RecordingWriter(const std::string& dir, const core::Calibration& calibration,
                                 const std::string& format)
    : dir_(dir), format_(format) {
  if (format_ != "png" && format_ != "exr")
    throw std::runtime_error("recording format must be png or exr, got '" + format_ + "'");
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec)
    throw std::runtime_error(dir_ + ": cannot create recording directory (" + ec.message() + ")");
  if (fs::exists(fs::path(dir_) / kIndexName))
    throw std::runtime_error(
        dir_ + ": already holds a recording (frames.jsonl); choose an empty directory");
  core::SaveCalibration((fs::path(dir_) / kCalibrationName).string(), calibration);
  const std::string index_path = (fs::path(dir_) / kIndexName).string();
  index_ = std::fopen(index_path.c_str(), "a");
  if (!index_) throw std::runtime_error(index_path + ": cannot open for writing");
}

RecordingWriter::~RecordingWriter() {
  if (index_) std::fclose(index_);
}

void RecordingWriter::Write(const core::Frame& frame, const FrameMotion* motion) {
  FrameRecord r;
  if (motion) r.motion = *motion;
  r.frame = frame.index;
  r.file = FrameFileName(frame.index, format_);
  r.time_s = frame.time_s;
  r.pan_rad = frame.pan_rad;
  r.tilt_rad = frame.tilt_rad;
  r.exposure_s = frame.exposure_s;
  r.gain = frame.gain;
  r.laser_on = frame.laser_on;
  r.pixel_format = frame.pixel_format;
  // 1. The image under a temporary name (same extension, so the writer picks the format),
  //    synced, then renamed: a reader never sees half an image under the final name.
  const fs::path final_path = fs::path(dir_) / r.file;
  const fs::path temp_path = fs::path(dir_) / (".partial_" + r.file);
  WriteFrameImage(temp_path.string(), frame.bgr);
  SyncFile(temp_path.string());
  std::error_code ec;
  fs::rename(temp_path, final_path, ec);
  if (ec)
    throw std::runtime_error(final_path.string() + ": cannot move frame into place (" +
                             ec.message() + ")");
  // 2. Its line, appended and flushed to the disk.
  const std::string line = FormatFrameRecord(r) + "\n";
  if (std::fwrite(line.data(), 1, line.size(), index_) != line.size() || std::fflush(index_) != 0)
    throw std::runtime_error(dir_ + "/frames.jsonl: write failed");
  ::fsync(::fileno(index_));
  ++written_;
}

Recording ReadRecording(const std::string& dir) {
  Recording rec;
  rec.dir = dir;
  const fs::path index_path = fs::path(dir) / kIndexName;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": no such recording directory");
  std::ifstream in(index_path, std::ios::binary);
  if (!in) throw std::runtime_error(index_path.string() + ": cannot open (not a recording?)");
  const fs::path calibration_path = fs::path(dir) / kCalibrationName;
  if (fs::exists(calibration_path)) {
    rec.calibration = core::LoadCalibration(calibration_path.string());
    rec.has_calibration_file = true;
  } else {
    rec.calibration = core::DefaultCalibration();
    rec.warnings.push_back(calibration_path.string() + " missing: using the default head");
  }
  const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < content.size()) {
    const std::size_t eol = content.find('\n', pos);
    const bool last = eol == std::string::npos || eol + 1 >= content.size();
    const bool terminated = eol != std::string::npos;
    const std::string_view line(content.data() + pos, (terminated ? eol : content.size()) - pos);
    pos = terminated ? eol + 1 : content.size();
    ++line_no;
    if (line.empty()) continue;
    std::string error;
    std::optional<FrameRecord> r = ParseFrameRecord(line, &error);
    const std::string where = index_path.string() + ":" + std::to_string(line_no);
    if (!r) {
      // A killed writer leaves at most one cut line, at the end.
      if (last) {
        rec.warnings.push_back(where + ": skipped truncated last line (" + error + ")");
        break;
      }
      throw std::runtime_error(where + ": " + error);
    }
    if (!terminated) {
      rec.warnings.push_back(where + ": last line has no newline (recording was interrupted)");
    }
    if (!fs::exists(fs::path(dir) / r->file))
      throw std::runtime_error(where + ": frame image '" + r->file + "' is missing");
    rec.frames.push_back(std::move(*r));
  }
  if (rec.frames.empty())
    throw std::runtime_error(index_path.string() +
                             ": holds no frame (an empty recording: record one with roughscan "
                             "record)");
  return rec;
}

}  // namespace roughscan::hw
