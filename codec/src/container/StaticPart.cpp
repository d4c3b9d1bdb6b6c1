#include "container/StaticPart.h"

#include "container/ByteStream.h"
#include "entropy/StaticCodec.h"
#include "awc/Error.h"

namespace awc {

std::vector<uint8_t> encodeStaticPart(const StaticPart& s, StaticPartSizes& sizes) {
  ByteWriter w;
  writeCells(w, s.cells);
  writeBits(w, s.quadSplits);
  sizes.connectivity = w.bytes().size();
  w.varint(1);  // spatial blocks
  w.varint(0);  // block 0 holds every vertex (no vertex list)
  for (int k = 0; k < 3; ++k) w.f64(s.quantizer.origin[k]);
  w.f64(s.quantizer.step);
  w.u8(uint8_t(s.quantizer.bits));
  w.varint(s.geometry.size());
  w.raw(s.geometry.data(), s.geometry.size());
  w.varint(s.hierarchyRecord.size());
  w.raw(s.hierarchyRecord.data(), s.hierarchyRecord.size());
  sizes.geometry = s.geometry.size();
  sizes.hierarchy = s.hierarchyRecord.size();
  return std::move(w.bytes());
}

StaticPart decodeStaticPart(const uint8_t* data, size_t size, int64_t numPoints, int64_t numCells) {
  ByteReader r(data, size, "section STAT");
  StaticPart s;
  s.cells = readCells(r, numPoints, numCells);
  int64_t quads = 0;
  for (int64_t c = 0; c < s.cells.numCells(); ++c) quads += s.cells.offsets[size_t(c) + 1] - s.cells.offsets[size_t(c)] == 4;
  s.quadSplits = readBits(r, size_t(quads));
  if (int64_t(s.quadSplits.size()) != quads) throw Error("section STAT: quad diagonals do not match the cells");
  if (r.varint(1, "block count") != 1) throw Error("section STAT: expected one spatial block");
  if (r.varint(0, "block vertex list") != 0) throw Error("section STAT: unexpected block vertex list");
  for (int k = 0; k < 3; ++k) s.quantizer.origin[k] = r.finite("quantizer origin");
  s.quantizer.step = r.finite("quantizer step");
  if (!(s.quantizer.step > 0)) throw Error("section STAT: quantizer step is not positive");
  s.quantizer.bits = r.u8();
  if (s.quantizer.bits < 8 || s.quantizer.bits > 30) throw Error("section STAT: parametric bits out of range");
  const size_t g = size_t(r.varint(r.remaining(), "geometry size"));
  const uint8_t* gp = r.raw(g);
  s.geometry.assign(gp, gp + g);
  const size_t h = size_t(r.varint(r.remaining(), "hierarchy size"));
  const uint8_t* hp = r.raw(h);
  s.hierarchyRecord.assign(hp, hp + h);
  if (r.remaining() != 0) throw Error("section STAT: trailing bytes");
  return s;
}

} // namespace awc
