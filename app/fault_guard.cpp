#include "app/fault_guard.hpp"

#include <csignal>
#include <cstring>
#include <exception>
#include <utility>

#include "hw/camera.hpp"

namespace roughscan::app {

namespace {

// A library's multi-line message as one line ("a\nb" -> "a; b").
std::string OneLineOf(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (std::size_t at; (at = text.find('\n')) != std::string::npos;) text.replace(at, 1, "; ");
  return text;
}

// The first stop signal; written only by the handler, read by the frame loop's thread.
volatile std::sig_atomic_t g_interrupt_signal = 0;

// First SIGINT/SIGTERM: remember it (the loop stops at the next frame); a second: restore
// the default action and raise it again, so an impatient user still ends the process.
extern "C" void OnStopSignal(int signal) {
  if (g_interrupt_signal != 0) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_interrupt_signal = signal;
}

}  // namespace

void IgnoreFileSizeSignal() { std::signal(SIGXFSZ, SIG_IGN); }

void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int InterruptSignal() { return g_interrupt_signal; }

bool EndlessStream(const std::string& backend, const std::string& device) {
  return backend == "hw" && hw::ClassifyCameraSource(device) == hw::CameraSourceKind::kDevice;
}

GuardedHead::GuardedHead(std::shared_ptr<core::SensorHead> inner, bool endless, std::string what)
    : inner_(std::move(inner)), endless_(endless), what_(std::move(what)) {
  InstallStopHandlers();
}

bool GuardedHead::Capture(core::Frame& frame) {
  if (ended_early()) return false;
  // A stop signal ends the stream before the next capture.
  if (const int s = InterruptSignal(); s != 0) {
    early_end_ = {std::string("interrupted by ") + (s == SIGINT ? "SIGINT" : "SIGTERM"), delivered_,
                  s};
    return false;
  }
  // A device error ends the stream where it happened; what came before is kept.
  try {
    if (inner_->Capture(frame)) {
      ++delivered_;
      return true;
    }
  } catch (const std::exception& e) {
    early_end_ = {
        what_ + " lost after " + std::to_string(delivered_) + " frames: " + OneLineOf(e.what()),
        delivered_, 0};
    return false;
  }
  if (endless_)
    early_end_ = {what_ + " stopped delivering frames after " + std::to_string(delivered_),
                  delivered_, 0};
  return false;
}

void MarkPartial(const EarlyEnd& end, nlohmann::ordered_json& report) {
  report["partial"] = {{"reason", end.reason}, {"frames", end.frames}};
}

int EarlyEndExitCode(const EarlyEnd& end) { return end.signal != 0 ? 128 + end.signal : 1; }

std::string EarlyEndLine(const std::string& verb, const EarlyEnd& end, const std::string& wrote) {
  return "roughscan " + verb + ": stopped early (" + end.reason + "); " +
         std::to_string(end.frames) + " frames kept, " + wrote + " (marked partial)";
}

}  // namespace roughscan::app
