#pragma once
// A one-line progress bar on stderr for long commands: items done of total, rate, elapsed and ETA.
// Redraws at most a few times per second; silent when RAG6D_QUIET is set (rag6d --quiet sets it).
// Thread-safe: workers call advance() from any thread.
#include <chrono>
#include <mutex>
#include <string>

namespace rag6d {

class ProgressBar {
 public:
  // `unit` names the items in the rate ("images" -> "12.3 images/s"); `done` counts items
  // already finished before this run (a resumed job), which do not enter the rate.
  ProgressBar(std::string label, long total, std::string unit, long done = 0);
  ~ProgressBar();  // ends the line
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void advance(long count = 1);
  // A short text shown after the counts (e.g. the current loss); redrawn with the next advance.
  void set_status(std::string status);
  long done() const;
  // Items per second over this run so far.
  double rate() const;

 private:
  void draw(bool final);

  std::string label_, unit_, status_;
  long total_ = 0, done_ = 0, done_at_start_ = 0;
  bool quiet_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
  mutable std::mutex mutex_;
};

// "1h02m", "3m05s", "42s"
std::string format_duration(double seconds);

}  // namespace rag6d
