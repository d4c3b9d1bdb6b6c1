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
// A frame's V points: finite, and within the +-1e36 the index can store
// errors for; the message names where (the step) and the vertex, in the
// numbering of X (a blocked file checks the user's whole frame before it
// cuts it, so that the vertex is the user's point, not a block's).
void checkCoordinates(const double* X, int64_t V, const std::string& where);

} // namespace awc
