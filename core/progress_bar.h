#pragma once
// Progress of a long command on stderr: items done of total, rate, elapsed and ETA. On a terminal
// (Verbosity::bar, core/log.h) a one-line bar redrawn a few times per second; in a log or pipe
// (Verbosity::lines) a plain line every kLineSeconds and at the end; nothing when quiet.
// Thread-safe: workers call advance() from any thread.
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

#include "core/log.h"

namespace rag6d {

class ProgressBar {
 public:
  static constexpr double kLineSeconds = 15;

  // `unit` names the items in the rate ("images" -> "12.3 images/s"); `done` counts items
  // already finished before this run (a resumed job), which do not enter the rate.
  ProgressBar(std::string label, long total, std::string unit, long done = 0, Verbosity style = verbosity(),
              std::FILE* out = stderr);
  ~ProgressBar();  // ends the line
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void advance(long count = 1);
  // A short text shown after the counts (e.g. the current loss); redrawn with the next advance.
  void set_status(std::string status);
  // A time-boxed job stops after `seconds` whatever its count: the bar and the ETA follow the
  // clock when it comes first.
  void set_time_limit(double seconds);
  long done() const;
  // Items per second over this run so far.
  double rate() const;

 private:
  void draw(bool final);

  std::string label_, unit_, status_;
  long total_ = 0, done_ = 0, done_at_start_ = 0;
  double time_limit_ = 0;  // seconds; 0 = none
  Verbosity style_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  mutable std::mutex mutex_;
};

// "1h02m", "3m05s", "42s"
std::string format_duration(double seconds);

}  // namespace rag6d
