#include "core/progress_bar.h"

#include <algorithm>
#include <cmath>

namespace rag6d {

namespace {
constexpr int kBarWidth = 24;
constexpr double kRedrawSeconds = 0.25;
}  // namespace

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60)
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%lds", s);
  return text;
}

ProgressBar::ProgressBar(std::string label, long total, std::string unit, long done, Verbosity style,
                         std::FILE* out)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      done_(done),
      done_at_start_(done),
      style_(style),
      out_(out) {
  start_ = last_draw_ = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  if (style_ == Verbosity::bar) draw(false);
}

ProgressBar::~ProgressBar() {
  std::lock_guard<std::mutex> lock(mutex_);
  draw(true);
}

void ProgressBar::advance(long count) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += count;
  const auto now = std::chrono::steady_clock::now();
  const double interval = style_ == Verbosity::bar ? kRedrawSeconds : kLineSeconds;
  if (std::chrono::duration<double>(now - last_draw_).count() >= interval ||
      (style_ == Verbosity::bar && done_ >= total_)) {
    last_draw_ = now;
    draw(false);
  }
}

void ProgressBar::set_status(std::string status) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = std::move(status);
}

void ProgressBar::set_time_limit(double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  time_limit_ = seconds;
}

long ProgressBar::done() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_;
}

double ProgressBar::rate() const {
  std::lock_guard<std::mutex> lock(mutex_);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return elapsed > 0 ? (done_ - done_at_start_) / elapsed : 0;
}

void ProgressBar::draw(bool final) {
  if (style_ == Verbosity::quiet) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? (done_ - done_at_start_) / elapsed : 0;
  double fraction = total_ > 0 ? static_cast<double>(done_) / total_ : 1;
  double remaining = rate > 0 ? (total_ - done_) / rate : NAN;
  const bool clock_first = time_limit_ > 0 && !(remaining < time_limit_ - elapsed);
  if (clock_first) {
    fraction = elapsed / time_limit_;
    remaining = std::max(0.0, time_limit_ - elapsed);
  }
  const std::string counts = clock_first ? std::to_string(done_) + " " + unit_ + " (time limit " +
                                               format_duration(time_limit_) + ")"
                                         : std::to_string(done_) + "/" + std::to_string(total_) + " " + unit_;
  char line[512];
  std::snprintf(line, sizeof line, "%s %s  %s%s%.2f %s/s  elapsed %s  ETA %s", label_.c_str(), counts.c_str(),
                status_.c_str(), status_.empty() ? "" : "  ", rate, unit_.c_str(), format_duration(elapsed).c_str(),
                final ? "0s" : format_duration(remaining).c_str());
  if (style_ == Verbosity::lines) {
    std::fprintf(out_, "%s\n", line);
  } else {
    const int filled = static_cast<int>(std::lround(kBarWidth * std::clamp(fraction, 0.0, 1.0)));
    const std::string bar = std::string(filled, '#') + std::string(kBarWidth - filled, '.');
    // \r redraws in place, \033[K clears the rest of the old line; the final draw ends the line.
    std::fprintf(out_, "\r[%s] %s\033[K%s", bar.c_str(), line, final ? "\n" : "");
  }
  std::fflush(out_);
}

}  // namespace rag6d
