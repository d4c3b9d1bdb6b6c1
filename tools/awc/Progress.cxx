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
  char left[64] = "";
  if (rate > 0 && done < total_) std::snprintf(left, sizeof left, ", about %.0f s left", double(total_ - done) / rate);
  std::fprintf(stderr, "%s%s: %zu of %zu frames, %.3g frames/s%s%s", ::isatty(STDERR_FILENO) ? "\r" : "",
               what_.c_str(), done, total_, rate, left, ::isatty(STDERR_FILENO) ? "\033[K" : "\n");
  std::fflush(stderr);
  shown_ = true;
}

void Progress::note(const std::string& text) {
  if (!enabled_) return;
  std::fprintf(stderr, "%s%s: %zu of %zu frames, %s%s", ::isatty(STDERR_FILENO) ? "\r" : "", what_.c_str(), printed_,
               total_, text.c_str(), ::isatty(STDERR_FILENO) ? "\033[K" : "\n");
  std::fflush(stderr);
  shown_ = true;
}

void Progress::finish() {
  if (shown_ && !ended_ && ::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  ended_ = true;
}

} // namespace awc_cli
