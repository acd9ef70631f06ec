// `roughscan hw list`, `roughscan hw ptu --port P info|goto PAN_DEG TILT_DEG|reset`,
// `roughscan hw camera --device D --frames N --out DIR`: talk to the real devices of the
// head. An absent or busy device is one line and exit 2 (InputError).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "app/verbs.hpp"
#include "core/base/calibration.hpp"
#include "core/base/math.hpp"
#include "hw/camera.hpp"
#include "hw/pan_tilt_unit.hpp"
#include "hw/recording.hpp"

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;

constexpr double kRadPerDeg = core::kDegToRad;

// Device nodes matching `prefix` in /dev, sorted.
std::vector<std::string> DeviceNodes(const std::string& prefix) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string FirstLine(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  return line;
}

int ListDevices() {
  // Cameras: V4L2 nodes with the driver's name from sysfs.
  const auto cameras = DeviceNodes("video");
  std::printf("cameras:%s\n", cameras.empty() ? " none found" : "");
  for (const auto& dev : cameras) {
    const std::string name =
        FirstLine(fs::path("/sys/class/video4linux") / fs::path(dev).filename() / "name");
    std::printf("  %s  %s\n", dev.c_str(), name.empty() ? "(unknown)" : name.c_str());
  }
  // Serial ports: USB adapters and CDC-ACM devices, with their stable by-id names.
  std::vector<std::string> ports = DeviceNodes("ttyUSB");
  for (const auto& p : DeviceNodes("ttyACM")) ports.push_back(p);
  std::printf("serial ports (pan/tilt unit, laser switch):%s\n",
              ports.empty() ? " none found" : "");
  for (const auto& p : ports) {
    std::string alias;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/dev/serial/by-id", ec)) {
      if (fs::equivalent(e.path(), p, ec)) alias = e.path().string();
    }
    std::printf("  %s%s%s\n", p.c_str(), alias.empty() ? "" : "  ", alias.c_str());
  }
  return 0;
}

struct PtuArgs {
  std::string port;
  int baud = 9600;
  double timeout_s = 0.5;
  std::vector<std::string> words;
};

int RunPtu(const PtuArgs& args) {
  if (args.words.empty())
    throw InputError("hw ptu: say what to do: info | goto PAN_DEG TILT_DEG | reset");
  const std::string& what = args.words[0];
  double pan_deg = 0, tilt_deg = 0;
  if (what == "goto") {
    if (args.words.size() != 3)
      throw InputError("hw ptu goto: needs PAN_DEG TILT_DEG, got " +
                       std::to_string(args.words.size() - 1) + " values");
    try {
      std::size_t used = 0;
      pan_deg = std::stod(args.words[1], &used);
      if (used != args.words[1].size()) throw std::invalid_argument("pan");
      tilt_deg = std::stod(args.words[2], &used);
      if (used != args.words[2].size()) throw std::invalid_argument("tilt");
    } catch (const std::exception&) {
      throw InputError("hw ptu goto: PAN_DEG and TILT_DEG must be numbers, got '" + args.words[1] +
                       "' '" + args.words[2] + "'");
    }
  } else if ((what == "info" || what == "reset") && args.words.size() != 1) {
    throw InputError("hw ptu " + what + ": takes no further arguments");
  } else if (what != "info" && what != "reset") {
    throw InputError("hw ptu: unknown action '" + what +
                     "' (info | goto PAN_DEG TILT_DEG | reset)");
  }
  hw::PtuOptions options;
  options.port = args.port;
  options.baud = args.baud;
  options.reply_timeout = std::chrono::milliseconds(std::lround(args.timeout_s * 1000));
  hw::PanTiltUnit ptu(options);
  // Connecting is where an absent, busy or silent unit shows: exit 2.
  if (core::Status s = ptu.Connect(); !s.ok) throw InputError("pan/tilt unit: " + s.message);
  if (what == "goto") {
    const core::Status s = ptu.MoveTo(pan_deg * kRadPerDeg, tilt_deg * kRadPerDeg);
    if (!s.ok) throw InputError("pan/tilt unit: " + s.message);
  } else if (what == "reset") {
    std::printf("resetting %s (the unit re-homes both axes)...\n", args.port.c_str());
    std::fflush(stdout);
    if (core::Status s = ptu.Reset(); !s.ok)
      throw std::runtime_error("pan/tilt unit: " + s.message);
  }
  const hw::PtuInfo& info = ptu.info();
  double pan = 0, tilt = 0;
  if (core::Status s = ptu.Position(pan, tilt); !s.ok)
    throw std::runtime_error("pan/tilt unit: " + s.message);
  if (what == "info") {
    std::printf("port: %s at %d baud\nversion: %s\n", args.port.c_str(), args.baud,
                info.version.c_str());
    const auto axis = [](const char* name, const hw::PtuAxis& a) {
      std::printf("%s: %.4f arc-seconds per count, limits %ld .. %ld counts = %.2f .. %.2f deg\n",
                  name, a.arcsec_per_count, a.min_counts, a.max_counts, a.min_rad() / kRadPerDeg,
                  a.max_rad() / kRadPerDeg);
    };
    axis("pan", info.pan);
    axis("tilt", info.tilt);
  }
  std::printf("position: pan %.3f deg, tilt %.3f deg\n", pan / kRadPerDeg, tilt / kRadPerDeg);
  return 0;
}

struct CameraArgs {
  std::string device = "0";
  std::int64_t frames = 10;
  std::string out;
  int width_px = 320, height_px = 240;
  double fps = 10.0, exposure_s = 0.005, gain = 1.0;
  bool no_auto = false;
  std::string format = "png";
};

int RunCamera(const CameraArgs& args) {
  hw::CameraOptions options;
  options.source = args.device;
  options.width_px = args.width_px;
  options.height_px = args.height_px;
  options.fps = args.fps;
  options.exposure_s = args.exposure_s;
  options.gain = args.gain;
  options.exposure_control.enabled = !args.no_auto;
  hw::Camera camera;
  try {
    camera.Open(options);
  } catch (const hw::CameraError& e) {
    throw InputError(e.what());
  }
  // What the driver did with each control, so unsupported ones are not a surprise.
  for (const auto& line : camera.control_report())
    std::fprintf(stderr, "camera: %s\n", line.c_str());
  core::Frame frame;
  std::unique_ptr<hw::RecordingWriter> writer;
  std::int64_t n = 0;
  for (; n < args.frames; ++n) {
    if (!camera.Read(frame)) break;
    if (!writer) {
      // A default head sized like the frames: the recording replays through the pipeline.
      writer = std::make_unique<hw::RecordingWriter>(
          args.out, core::DefaultCalibration(frame.bgr.cols, frame.bgr.rows), args.format);
    }
    writer->Write(frame);
  }
  std::printf("recorded %lld frames from %s to %s (exposure %.3f ms, gain %.2f at the end)\n",
              static_cast<long long>(n), args.device.c_str(), args.out.c_str(),
              camera.exposure_s() * 1e3, camera.gain());
  return 0;
}

}  // namespace

void AddHwVerb(CLI::App& root, VerbAction& action) {
  CLI::App* hw = root.add_subcommand("hw", "Talk to the real devices: list, pan/tilt unit, camera");
  hw->require_subcommand(1);

  CLI::App* list = hw->add_subcommand("list", "List connected cameras and serial ports");
  list->callback([&action] { action = [] { return ListDevices(); }; });

  auto ptu_args = std::make_shared<PtuArgs>();
  CLI::App* ptu = hw->add_subcommand("ptu", "Pan/tilt unit: info | goto PAN_DEG TILT_DEG | reset");
  ptu->add_option("--port", ptu_args->port, "serial port of the unit (e.g. /dev/ttyUSB0)")
      ->required();
  ptu->add_option("--baud", ptu_args->baud, "baud rate")
      ->check(CLI::IsMember({1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400}));
  ptu->add_option("--timeout-s", ptu_args->timeout_s, "reply timeout per command")
      ->check(CLI::Range(0.01, 30.0));
  ptu->add_option("action", ptu_args->words, "info | goto PAN_DEG TILT_DEG | reset")->required();
  ptu->allow_extras(false);
  // Negative angles ("goto -30 10") must not be taken for options.
  ptu->positionals_at_end(false);
  ptu->callback([ptu_args, &action] { action = [ptu_args] { return RunPtu(*ptu_args); }; });

  auto cam_args = std::make_shared<CameraArgs>();
  CLI::App* cam = hw->add_subcommand("camera", "Capture N frames from a camera into a recording");
  cam->add_option("--device", cam_args->device, "V4L2 index or /dev/videoN (or a video file)")
      ->required();
  cam->add_option("--frames", cam_args->frames, "frames to capture")
      ->check(CLI::Range(1, 10000000));
  cam->add_option("--out", cam_args->out, "recording folder (created; must not hold a recording)")
      ->required();
  cam->add_option("--width", cam_args->width_px, "capture width (px)")->check(CLI::Range(16, 8192));
  cam->add_option("--height", cam_args->height_px, "capture height (px)")
      ->check(CLI::Range(16, 8192));
  cam->add_option("--fps", cam_args->fps, "frame rate")->check(CLI::Range(0.1, 1000.0));
  cam->add_option("--exposure-s", cam_args->exposure_s,
                  "shutter time (start value of the auto loop)")
      ->check(CLI::Range(1e-6, 1.0));
  cam->add_option("--gain", cam_args->gain, "gain factor (start value of the auto loop)")
      ->check(CLI::Range(0.01, 1000.0));
  cam->add_flag("--no-auto-exposure", cam_args->no_auto, "keep exposure and gain fixed");
  cam->add_option("--format", cam_args->format, "png | exr")->check(CLI::IsMember({"png", "exr"}));
  cam->callback([cam_args, &action] { action = [cam_args] { return RunCamera(*cam_args); }; });
}

}  // namespace roughscan::app
