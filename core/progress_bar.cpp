#include "core/progress_bar.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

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

ProgressBar::ProgressBar(std::string label, long total, std::string unit, long done)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), done_(done), done_at_start_(done) {
  const char* quiet = std::getenv("RAG6D_QUIET");
  quiet_ = quiet && *quiet && std::string(quiet) != "0";
  start_ = last_draw_ = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  draw(false);
}

ProgressBar::~ProgressBar() {
  std::lock_guard<std::mutex> lock(mutex_);
  draw(true);
}

void ProgressBar::advance(long count) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += count;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_draw_).count() >= kRedrawSeconds || done_ >= total_) {
    last_draw_ = now;
    draw(false);
  }
}

void ProgressBar::set_status(std::string status) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = std::move(status);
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
  if (quiet_) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const long fresh = done_ - done_at_start_;
  const double rate = elapsed > 0 ? fresh / elapsed : 0;
  const double fraction = total_ > 0 ? static_cast<double>(done_) / total_ : 1;
  const int filled = static_cast<int>(std::lround(kBarWidth * std::min(1.0, fraction)));
  const std::string bar = std::string(filled, '#') + std::string(kBarWidth - filled, '.');
  const std::string eta = rate > 0 ? format_duration((total_ - done_) / rate) : "?";
  // \r redraws in place; the final draw ends the line so later output starts clean.
  std::fprintf(stderr, "\r%s [%s] %ld/%ld %s  %s%s%.2f %s/s  elapsed %s  ETA %s\033[K%s", label_.c_str(), bar.c_str(),
               done_, total_, unit_.c_str(), status_.c_str(), status_.empty() ? "" : "  ", rate, unit_.c_str(),
               format_duration(elapsed).c_str(), eta.c_str(), final ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace rag6d
