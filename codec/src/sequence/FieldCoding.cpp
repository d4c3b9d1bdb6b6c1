#include "awc/FieldCoding.h"

#include "awc/Error.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace awc {

bool isFloatingPoint(ValueType t) { return t == ValueType::Float32 || t == ValueType::Float64; }

FieldInfo fieldInfoOf(const DataArray& a) {
  FieldInfo f;
  f.name = a.name;
  f.association = a.association;
  f.type = a.type;
  f.components = a.components;
  return f;
}

std::string describeArray(const FieldInfo& f) {
  return std::string(f.association == Association::Point ? "point" : "cell") + " array " + quoteName(f.name);
}

namespace {

struct ModeName {
  FieldMode mode;
  const char* name;
};
const ModeName kModes[] = {{FieldMode::Lossless, "lossless"},
                           {FieldMode::AbsoluteMax, "abs-max"},
                           {FieldMode::RelativeMax, "rel-max"},
                           {FieldMode::RelativeRmse, "rel-rmse"},
                           {FieldMode::BitsPerValue, "bpv"}};

} // namespace

void validateFieldCoding(const FieldCoding& c, const std::string& where) {
  if (unsigned(c.mode) > unsigned(FieldMode::BitsPerValue)) throw Error(where + ": unknown array coding mode");
  // The header stores the target of every mode (a lossless one too), and a
  // reader refuses a non-finite one: refuse it here, not in the reader.
  if (!std::isfinite(c.target)) throw Error(where + ": the array error target must be finite, got " + formatNumber(c.target));
  if (c.mode == FieldMode::Lossless) return;
  if (!(c.target > 0))
    throw Error(where + ": the array error target must be a positive number, got " + formatNumber(c.target));
  if (c.mode == FieldMode::BitsPerValue && c.target > 64)
    throw Error(where + ": bits per value must be at most 64, got " + formatNumber(c.target));
  // Bounds are stored as float32 in the index; relative targets above 1
  // promise nothing a user wants.
  if (c.mode == FieldMode::AbsoluteMax && c.target > 1e37)
    throw Error(where + ": an absolute bound must be at most 1e37, got " + formatNumber(c.target));
  if ((c.mode == FieldMode::RelativeMax || c.mode == FieldMode::RelativeRmse) && c.target > 1)
    throw Error(where + ": a relative bound must be at most 1, got " + formatNumber(c.target));
}

FieldCoding parseFieldCoding(const std::string& text) {
  const size_t colon = text.find(':');
  const std::string mode = text.substr(0, colon);
  for (const ModeName& m : kModes) {
    if (mode != m.name) continue;
    FieldCoding c;
    c.mode = m.mode;
    c.target = 0;
    if (m.mode == FieldMode::Lossless) {
      if (colon != std::string::npos) throw Error("array coding '" + text + "': lossless takes no target");
      return c;
    }
    if (colon == std::string::npos) throw Error("array coding '" + text + "': needs a target, e.g. " + mode + ":1e-4");
    const std::string number = text.substr(colon + 1);
    char* end = nullptr;
    c.target = std::strtod(number.c_str(), &end);
    if (number.empty() || *end) throw Error("array coding '" + text + "': '" + number + "' is not a number");
    validateFieldCoding(c, "array coding '" + text + "'");
    return c;
  }
  throw Error("array coding '" + text + "': unknown mode '" + mode +
              "' (lossless, abs-max:E, rel-max:E, rel-rmse:E or bpv:B)");
}

std::string formatFieldCoding(const FieldCoding& c) {
  for (const ModeName& m : kModes) {
    if (m.mode != c.mode) continue;
    if (c.mode == FieldMode::Lossless) return m.name;
    std::ostringstream s;
    s << m.name << ':' << c.target;
    return s.str();
  }
  return "unknown";
}

} // namespace awc
