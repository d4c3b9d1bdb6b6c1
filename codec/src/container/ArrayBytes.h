// A data array in the codec's messages between processes (a rank's mesh
// piece, a block's share of a frame): name, association, type,
// components, tuples, then its bytes as a raw vector (ByteStream.h).  Not
// a file format.
#pragma once

#include "container/ByteStream.h"
#include "awc/DataArray.h"

#include <cstdint>

namespace awc {

// All of a's description but its bytes, for `tuples` tuples; the caller
// writes the bytes' count and the bytes (a share of a's tuples, say).
void encodeArrayShape(ByteWriter& w, const DataArray& a, int64_t tuples);
void encodeDataArray(ByteWriter& w, const DataArray& a);
// Checks the kind and that the bytes are the tuples', naming r's message.
DataArray decodeDataArray(ByteReader& r);

} // namespace awc
