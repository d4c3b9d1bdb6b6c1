// awc::Error: the one exception type the codec throws.  Messages name what is
// wrong and where (vertex, cell, section, time step) so a user can act on them.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace awc {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// How every message shows a number: the shortest text that reads back as
// the same double ("0.1", "1e-05", "inf", "nan").
std::string formatNumber(double value);
// A name from a file or a user, quoted for a message: control characters
// (a hostile file's terminal escapes) show as \xNN, the rest as given
// (UTF-8 included).  "'Velocity'".
std::string quoteName(const std::string& name);
// How every message names a time step: "time step 3 (t = 0.12)".
std::string describeStep(int64_t index, double time);

} // namespace awc
