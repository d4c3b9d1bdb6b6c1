// awc::Error: the one exception type the codec throws.  Messages name what is
// wrong and where (vertex, cell, section, time step) so a user can act on them.
#pragma once

#include <stdexcept>
#include <string>

namespace awc {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

} // namespace awc
