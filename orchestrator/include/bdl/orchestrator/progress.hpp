// Progress of a long run: one updating line on a terminal, a plain log line
// every few seconds otherwise.
#pragma once

#include <chrono>
#include <string>

namespace bdl::orchestrator {

class Progress {
 public:
  // `terminal`: redraw one line on standard error; otherwise log through the
  // run log (standard output) at most once per `log_interval_s`.
  Progress(bool terminal, double log_interval_s = 10.0);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(const std::string& text);
  // Ends the updating line (a newline on a terminal).
  void done();

 private:
  bool terminal_;
  double log_interval_s_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_;
  bool first_ = true;
};

// "12.3 s", "4 min 05 s", "1 h 02 min".
std::string format_duration(double seconds);

// Whether standard error is a terminal (and TERM is not "dumb").
bool stderr_is_terminal();

}  // namespace bdl::orchestrator
