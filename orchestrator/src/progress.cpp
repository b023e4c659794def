#include "bdl/orchestrator/progress.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace bdl::orchestrator {

bool stderr_is_terminal() {
  if (!::isatty(STDERR_FILENO)) return false;
  const char* term = std::getenv("TERM");
  return !(term && std::strcmp(term, "dumb") == 0);
}

std::string format_duration(double s) {
  char buf[64];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  } else if (s < 3600) {
    const int m = static_cast<int>(s / 60);
    std::snprintf(buf, sizeof buf, "%d min %02d s", m, static_cast<int>(s - 60 * m));
  } else {
    // In doubles: an estimate of years (a rate near zero) must not overflow an int.
    const double h = std::floor(s / 3600);
    std::snprintf(buf, sizeof buf, "%.0f h %02d min", h, static_cast<int>((s - 3600 * h) / 60));
  }
  return buf;
}

Progress::Progress(bool terminal, double log_interval_s)
    : terminal_(terminal), log_interval_s_(log_interval_s), last_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { done(); }

void Progress::update(const std::string& text) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (terminal_) {
    if (!first_ && since < 0.2) return;
    std::fprintf(stderr, "\r\033[K%s", text.c_str());
    std::fflush(stderr);
    drawn_ = true;
  } else {
    if (!first_ && since < log_interval_s_) return;
    spdlog::info("{}", text);
  }
  first_ = false;
  last_ = now;
}

void Progress::done() {
  if (terminal_ && drawn_) {
    std::fputc('\n', stderr);
    std::fflush(stderr);
  }
  drawn_ = false;
}

}  // namespace bdl::orchestrator
