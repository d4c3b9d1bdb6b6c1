// What the encoder refuses before it builds or writes anything: options it
// cannot honour (with the value), and a first frame that cannot serve as a
// parametric frame.  Messages say why and what to do.
#pragma once

#include "awc/EncoderOptions.h"
#include "awc/FieldCoding.h"
#include "awc/TriangleMesh.h"

#include <string>
#include <vector>

namespace awc {

// where: "first frame", or the segment whose parametric frame it is.
void refuseDegenerateFirstFrame(const TriangleMesh& mesh, const double* X, double diagonal, const std::string& where);
void validateOptions(const EncoderOptions& o);
// A frame's V points: finite, and within the +-1e36 the index can store
// errors for; the message names where (the step) and the vertex, in the
// numbering of X (a blocked file checks the user's whole frame before it
// cuts it, so that the vertex is the user's point, not a block's).
void checkCoordinates(const double* X, int64_t V, const std::string& where);
// A frame's time: finite, and after the previous frame's (none before the
// first).
void checkFrameTime(double time, const double* previous, const std::string& where);
// A frame's arrays against the declared ones (table): each declared (name
// and association), at most once, with its declared type and component
// count, sized for V points or numCells cells; a segment's first frame
// carries every one (firstOfFile: the message says "first frame").
// found[k]: the array given for table[k], or nullptr.  The one-stream
// encoder and a blocked file's side both check a frame with these before
// anything changes, so a refused frame leaves the encoder as it was.
void checkFrameArrays(const std::vector<FieldInfo>& table, const std::vector<DataArray>& arrays, int64_t V,
                      int64_t numCells, bool segmentStart, bool firstOfFile, const std::string& where,
                      std::vector<const DataArray*>& found);

} // namespace awc
