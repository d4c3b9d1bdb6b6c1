// A one-line progress report on stderr for the long commands (encode and
// decode of large runs take minutes): "awc encode: 40 of 100 frames, 2.1
// frames/s, about 29 s left", redrawn in place.  Shown only where stderr is
// a terminal, unless forced (--progress) or silenced (-q), so scripts and
// logs see the same output as before.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace awc_cli {

class Progress {
public:
  enum class Mode { Auto, Always, Never };
  Progress(const std::string& what, size_t total, Mode mode);
  ~Progress();
  // `done` of `total` frames finished.
  void update(size_t done);
  // Shows what the current frame is waiting for (a segment's start-up
  // stage) after the frames done so far.
  void note(const std::string& text);
  // Ends the line (also done by the destructor).
  void finish();
  bool shown() const { return shown_; }
  size_t total() const { return total_; }

private:
  void show(const char* tail);  // "WHAT: D of N frames, TAIL"
  std::string what_;
  size_t total_ = 0, printed_ = 0;
  bool enabled_ = false, shown_ = false, ended_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

} // namespace awc_cli
