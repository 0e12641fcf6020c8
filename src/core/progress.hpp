// A progress display for long loops: "label  k/n  rate/s  ETA" on one stderr
// line, redrawn at most a few times per second. When stderr is not a terminal
// (a background job writing a log) the same status is written as an info log
// line at most once per log interval (default 60 s, environment variable
// BOMS_PROGRESS_SECONDS), so a long job's log shows where it is without
// flooding CI output. Silent with --quiet.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace boms::core {

// Seconds elapsed since t0 (steady clock), for the timings runs report.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class Progress {
 public:
  Progress(std::string label, std::int64_t total, std::string unit = "it");
  ~Progress();
  void advance(std::int64_t n = 1);          // n more units done
  void set(std::int64_t done);               // absolute count
  void note(const std::string& s);           // short status text shown after the counters
  void finish();                             // final line (only when enabled)
  bool enabled() const { return enabled_; }  // drawing on a terminal
  // "label  k/n unit  rate unit/s  elapsed E  ETA R  note", as drawn or logged.
  std::string status() const;
  // Seconds between log lines when stderr is not a terminal; <= 0 restores
  // the default (BOMS_PROGRESS_SECONDS, else 60).
  static void set_log_interval(double seconds);
  // Formats seconds as "1h02m", "3m05s" or "12.3s".
  static std::string format_seconds(double s);

 private:
  void draw(bool force);
  std::string label_, unit_, note_;
  std::int64_t total_, done_ = 0;
  bool enabled_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace boms::core
