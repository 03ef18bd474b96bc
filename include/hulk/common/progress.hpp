// Progress of long phases (reading and building, cycles, writing) on standard error. On a
// terminal: one line rewritten in place with the phase, the fraction done when known and the
// elapsed time, refreshed a few times a second. Otherwise: one plain line as each phase ends,
// so logs stay readable. Quiet: nothing.
#pragma once
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <iosfwd>
#include <mutex>
#include <string>
#include <thread>

#include "hulk/common/progress_hook.hpp"

namespace hulk {

enum class ProgressMode { Quiet, Log, Terminal };

// Terminal when standard error is a terminal (and TERM is not "dumb"), Log otherwise.
ProgressMode progress_mode(bool quiet);

class Progress {
 public:
  explicit Progress(ProgressMode mode, std::ostream& out, double refresh_seconds = 0.2);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  ProgressMode mode() const { return mode_; }
  // Starts a phase (ends the previous one silently); total 0 when the amount is unknown.
  void begin(const std::string& phase, std::size_t total = 0);
  void update(std::size_t done, std::size_t total);
  // Ends the phase: "phase: result (1.23 s)" as a permanent line (Log and Terminal).
  void end(const std::string& result);
  // A permanent line of its own (clears the live line first); nothing when quiet.
  void line(const std::string& text);
  // A hook for library code: shows its step name, done and total within the current phase.
  ProgressHook hook();

 private:
  void draw_locked();
  void clear_locked();
  void tick();

  ProgressMode mode_;
  std::ostream& out_;
  std::chrono::duration<double> refresh_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false, active_ = false, drawn_ = false;
  std::string phase_, step_;
  std::size_t done_ = 0, total_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::thread ticker_;
};

// "phase 3/10 (30%), 1.2 s" or "phase, 1.2 s" when the total is unknown.
std::string progress_text(const std::string& phase, std::size_t done, std::size_t total, double seconds);

}  // namespace hulk
