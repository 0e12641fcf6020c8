#include "core/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "core/log.hpp"

namespace boms::core {

namespace {
double g_log_interval = 0;  // 0: not set by set_log_interval

double env_log_interval() {
  if (const char* e = std::getenv("BOMS_PROGRESS_SECONDS")) {
    char* end = nullptr;
    const double v = std::strtod(e, &end);
    if (end != e && v > 0) return v;
  }
  return 60.0;
}

double log_interval() {
  static const double from_env = env_log_interval();  // read once: draw() runs on every advance
  return g_log_interval > 0 ? g_log_interval : from_env;
}
}  // namespace

void Progress::set_log_interval(double seconds) { g_log_interval = seconds > 0 ? seconds : 0; }

Progress::Progress(std::string label, std::int64_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      enabled_(!quiet() && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
  if (!finished_) finish();
}

void Progress::advance(std::int64_t n) {
  done_ += n;
  draw(false);
}
void Progress::set(std::int64_t done) {
  done_ = done;
  draw(false);
}
void Progress::note(const std::string& s) { note_ = s; }

std::string Progress::format_seconds(double s) {
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), int(s / 60) % 60);
  else if (s >= 60)
    std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(s) % 60);
  else
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  return buf;
}

std::string Progress::status() const {
  const double el = seconds_since(start_);
  const double rate = el > 0 ? done_ / el : 0.0;
  const std::string eta = (rate > 0 && total_ > 0) ? format_seconds((total_ - done_) / rate) : "?";
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s  %lld/%lld %s  %.3g %s/s  elapsed %s  ETA %s", label_.c_str(),
                (long long)done_, (long long)total_, unit_.c_str(), rate, unit_.c_str(),
                format_seconds(el).c_str(), eta.c_str());
  return note_.empty() ? std::string(buf) : std::string(buf) + "  " + note_;
}

void Progress::draw(bool force) {
  if (quiet()) return;
  auto now = std::chrono::steady_clock::now();
  if (!enabled_) {  // a log, not a terminal: an occasional line, none at the end
    if (force || now - last_draw_ < std::chrono::duration<double>(log_interval())) return;
    last_draw_ = now;
    spdlog::info("progress: {}", status());
    return;
  }
  if (!force && now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  std::fprintf(stderr, "\r\033[K%s", status().c_str());
  std::fflush(stderr);
}

void Progress::finish() {
  finished_ = true;
  if (!enabled_ || quiet()) return;
  draw(true);
  std::fprintf(stderr, "\n");
}

}  // namespace boms::core
