#include "app/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace roughscan::app {

namespace {
std::string Duration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%d min %02d s", static_cast<int>(s / 60),
                  static_cast<int>(s) % 60);
  else
    std::snprintf(buf, sizeof buf, "%d h %02d min", static_cast<int>(s / 3600),
                  static_cast<int>(s / 60) % 60);
  return buf;
}
}  // namespace

Progress::Progress(std::string label, std::int64_t total, std::string unit, bool enabled,
                   std::FILE* out)
    : label_(std::move(label)),
      total_(std::max<std::int64_t>(total, 1)),
      unit_(std::move(unit)),
      enabled_(enabled),
      out_(out),
      tty_(::isatty(::fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

std::string Progress::Line(const std::string& label, std::int64_t done, std::int64_t total,
                           const std::string& unit, double elapsed_s, bool bar) {
  const double fraction = std::clamp(static_cast<double>(done) / total, 0.0, 1.0);
  // ETA from the mean rate so far: remaining * elapsed / done.
  const double eta_s = done > 0 ? elapsed_s * (total - done) / done : NAN;
  const double rate = elapsed_s > 0 ? done / elapsed_s : NAN;
  char tail[160];
  std::snprintf(tail, sizeof tail, "%lld/%lld %s (%3.0f%%), %.1f %s/s, ETA %s",
                static_cast<long long>(done), static_cast<long long>(total), unit.c_str(),
                100.0 * fraction, std::isfinite(rate) ? rate : 0.0, unit.c_str(),
                done >= total ? "0 s" : Duration(eta_s).c_str());
  if (!bar) return label + ": " + tail;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(std::lround(fraction * kWidth));
  return label + " [" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "] " + tail;
}

void Progress::Update(std::int64_t done) {
  done_ = done;
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (tty_) {
    // Redraw in place, at most 10 times a second (and always at the end).
    if (done < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    std::fprintf(out_, "\r%s\033[K", Line(label_, done, total_, unit_, elapsed, true).c_str());
    std::fflush(out_);
  } else {
    const int decile = static_cast<int>(10 * std::min(done, total_) / total_);
    if (decile <= last_decile_ || decile == 0) return;
    last_decile_ = decile;
    std::fprintf(out_, "%s\n", Line(label_, done, total_, unit_, elapsed, false).c_str());
    std::fflush(out_);
  }
}

void Progress::Finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  if (tty_) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(out_, "\r%s\033[K\n", Line(label_, done_, total_, unit_, elapsed, true).c_str());
    std::fflush(out_);
  }
}

}  // namespace roughscan::app
