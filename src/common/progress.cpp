#include "hulk/common/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ostream>

namespace hulk {

ProgressMode progress_mode(bool quiet) {
  if (quiet) return ProgressMode::Quiet;
  const char* term = std::getenv("TERM");
  if (::isatty(STDERR_FILENO) && !(term && std::strcmp(term, "dumb") == 0)) return ProgressMode::Terminal;
  return ProgressMode::Log;
}

std::string progress_text(const std::string& phase, std::size_t done, std::size_t total, double seconds) {
  char buf[96];
  std::string s = phase;
  if (total > 0) {
    std::snprintf(buf, sizeof buf, " %zu/%zu (%.0f%%)", done, total, 100.0 * static_cast<double>(done) / static_cast<double>(total));
    s += buf;
  }
  std::snprintf(buf, sizeof buf, ", %.1f s", seconds);
  return s + buf;
}

Progress::Progress(ProgressMode mode, std::ostream& out, double refresh_seconds)
    : mode_(mode), out_(out), refresh_(refresh_seconds) {
  if (mode_ == ProgressMode::Terminal) ticker_ = std::thread([this] { tick(); });
}

Progress::~Progress() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    clear_locked();
  }
  wake_.notify_all();
  if (ticker_.joinable()) ticker_.join();
}

void Progress::tick() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, refresh_);
    if (!stop_ && active_) draw_locked();
  }
}

void Progress::draw_locked() {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  out_ << "\r\033[K" << progress_text(step_.empty() ? phase_ : phase_ + ": " + step_, done_, total_, s) << std::flush;
  drawn_ = true;
}

void Progress::clear_locked() {
  if (drawn_) out_ << "\r\033[K" << std::flush;
  drawn_ = false;
}

void Progress::begin(const std::string& phase, std::size_t total) {
  if (mode_ == ProgressMode::Quiet) return;
  std::lock_guard lock(mutex_);
  phase_ = phase;
  step_.clear();
  done_ = 0;
  total_ = total;
  active_ = true;
  start_ = std::chrono::steady_clock::now();
  if (mode_ == ProgressMode::Terminal) draw_locked();
}

void Progress::update(std::size_t done, std::size_t total) {
  if (mode_ == ProgressMode::Quiet) return;
  std::lock_guard lock(mutex_);
  done_ = done;
  total_ = total;
}

void Progress::end(const std::string& result) {
  if (mode_ == ProgressMode::Quiet) return;
  std::lock_guard lock(mutex_);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  clear_locked();
  char buf[32];
  std::snprintf(buf, sizeof buf, " (%.2f s)", s);
  out_ << phase_ << (result.empty() ? "" : ": " + result) << buf << "\n" << std::flush;
  active_ = false;
}

void Progress::line(const std::string& text) {
  if (mode_ == ProgressMode::Quiet) return;
  std::lock_guard lock(mutex_);
  clear_locked();
  out_ << text << "\n";
  if (active_ && mode_ == ProgressMode::Terminal) draw_locked();
  else out_ << std::flush;
}

ProgressHook Progress::hook() {
  return [this](const std::string& step, std::size_t done, std::size_t total) {
    if (mode_ == ProgressMode::Quiet) return;
    std::lock_guard lock(mutex_);
    step_ = step;
    done_ = done;
    total_ = total;
  };
}

}  // namespace hulk
