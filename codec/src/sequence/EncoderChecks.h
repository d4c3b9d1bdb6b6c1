// What the encoder refuses before it builds or writes anything: options it
// cannot honour (with the value), and a first frame that cannot serve as a
// parametric frame.  Messages say why and what to do.
#pragma once

#include "awc/EncoderOptions.h"
#include "awc/TriangleMesh.h"

#include <string>

namespace awc {

// where: "first frame", or the segment whose parametric frame it is.
void refuseDegenerateFirstFrame(const TriangleMesh& mesh, const double* X, double diagonal, const std::string& where);
void validateOptions(const EncoderOptions& o);

} // namespace awc
