#include "Progress.h"

#include <cstdio>
#include <unistd.h>

namespace awc_cli {

Progress::Progress(const std::string& what, size_t total, Mode mode)
  : what_(what), total_(total), start_(std::chrono::steady_clock::now()), last_(start_) {
  enabled_ = mode == Mode::Always || (mode == Mode::Auto && ::isatty(STDERR_FILENO));
}

Progress::~Progress() { finish(); }

void Progress::update(size_t done) {
  if (!enabled_ || done == 0 || done == printed_) return;
  const auto now = std::chrono::steady_clock::now();
  // At most a few lines a second on a terminal; every frame when forced
  // (a log of a long run then shows where it is).
  if (::isatty(STDERR_FILENO) && done < total_ && now - last_ < std::chrono::milliseconds(250)) return;
  last_ = now;
  printed_ = done;
  const double seconds = std::chrono::duration<double>(now - start_).count();
  const double rate = seconds > 0 ? double(done) / seconds : 0;
  char tail[96];
  const int n = std::snprintf(tail, sizeof tail, "%.3g frames/s", rate);
  if (rate > 0 && done < total_)
    std::snprintf(tail + n, sizeof tail - size_t(n), ", about %.0f s left", double(total_ - done) / rate);
  show(tail);
}

void Progress::note(const std::string& text) {
  if (enabled_) show(text.c_str());
}

void Progress::show(const char* tail) {
  // On a terminal one line redrawn in place, else a line per report.
  const bool tty = ::isatty(STDERR_FILENO);
  std::fprintf(stderr, "%s%s: %zu of %zu frames, %s%s", tty ? "\r" : "", what_.c_str(), printed_, total_, tail,
               tty ? "\033[K" : "\n");
  std::fflush(stderr);
  shown_ = true;
}

void Progress::finish() {
  if (shown_ && !ended_ && ::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  ended_ = true;
}

} // namespace awc_cli
