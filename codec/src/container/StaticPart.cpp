#include "container/StaticPart.h"

#include "container/ByteStream.h"
#include "entropy/StaticCodec.h"
#include "awc/Error.h"

#include <algorithm>

namespace awc {
namespace {

bool sameCell(const PolygonCells& a, int64_t i, const PolygonCells& b, int64_t j) {
  const int64_t ab = a.offsets[size_t(i)], ae = a.offsets[size_t(i) + 1];
  const int64_t bb = b.offsets[size_t(j)], be = b.offsets[size_t(j) + 1];
  return ae - ab == be - bb && std::equal(a.connectivity.begin() + ab, a.connectivity.begin() + ae,
                                          b.connectivity.begin() + bb);
}

void appendCell(PolygonCells& out, const PolygonCells& from, int64_t c) {
  const int64_t b = from.offsets[size_t(c)], e = from.offsets[size_t(c) + 1];
  out.connectivity.insert(out.connectivity.end(), from.connectivity.begin() + b, from.connectivity.begin() + e);
  out.offsets.push_back(int64_t(out.connectivity.size()));
}

// Cells as an edit of the previous segment's: the indices (below both
// counts) whose cell differs, then those cells and the appended ones.
void writeEditedCells(ByteWriter& w, const PolygonCells& cells, const PolygonCells& previous) {
  const int64_t common = std::min(cells.numCells(), previous.numCells());
  std::vector<int64_t> changed;
  for (int64_t c = 0; c < common; ++c)
    if (!sameCell(cells, c, previous, c)) changed.push_back(c);
  PolygonCells edit;
  edit.offsets = {0};
  for (int64_t c : changed) appendCell(edit, cells, c);
  for (int64_t c = common; c < cells.numCells(); ++c) appendCell(edit, cells, c);
  w.varint(changed.size());
  int64_t at = -1;
  for (int64_t c : changed) {
    w.varint(uint64_t(c - at - 1));
    at = c;
  }
  writeCells(w, edit);
}

PolygonCells readEditedCells(ByteReader& r, int64_t numPoints, int64_t numCells, const PolygonCells& previous,
                             uint16_t major) {
  const int64_t common = std::min(numCells, previous.numCells());
  const size_t count = size_t(r.varint(uint64_t(common), "changed cells"));
  std::vector<int64_t> changed(count);
  int64_t at = -1;
  for (int64_t& c : changed) {
    c = at + 1 + int64_t(r.varint(uint64_t(std::max<int64_t>(0, common - at - 2)), "changed cell"));
    if (c >= common) throw Error("section STAT: changed cell " + std::to_string(c) + " beyond the previous cells");
    at = c;
  }
  const PolygonCells edit = readCells(r, numPoints, int64_t(count) + (numCells - common), major);
  PolygonCells out;
  out.offsets = {0};
  out.connectivity.reserve(previous.connectivity.size());
  size_t next = 0;
  for (int64_t c = 0; c < common; ++c) {
    if (next < changed.size() && changed[next] == c) appendCell(out, edit, int64_t(next++));
    else appendCell(out, previous, c);
  }
  for (int64_t k = int64_t(count); k < edit.numCells(); ++k) appendCell(out, edit, k);
  // The kept cells were valid for the previous point count.
  for (int64_t v : out.connectivity)
    if (v < 0 || v >= numPoints) throw Error("section STAT: a kept cell refers to point " + std::to_string(v) +
                                             " of " + std::to_string(numPoints));
  return out;
}

} // namespace

std::vector<uint8_t> encodeStaticPart(const StaticPart& s, StaticPartSizes& sizes, const PolygonCells* previous) {
  ByteWriter coded;
  writeCells(coded, s.cells);
  ByteWriter edited;
  if (previous) writeEditedCells(edited, s.cells, *previous);
  sizes.cellsEdited = previous && edited.bytes().size() < coded.bytes().size();
  ByteWriter w;
  w.u8(uint8_t(sizes.cellsEdited ? CellSource::Edited : CellSource::Coded));  // format 5
  w.u8(uint8_t(s.source));                                                      // format 5
  const std::vector<uint8_t>& cells = sizes.cellsEdited ? edited.bytes() : coded.bytes();
  w.raw(cells.data(), cells.size());
  writeBits(w, s.quadSplits);
  sizes.connectivity = w.bytes().size() - 2;
  w.varint(1);  // spatial blocks
  w.varint(0);  // block 0 holds every vertex (no vertex list)
  for (int k = 0; k < 3; ++k) w.f64(s.quantizer.origin[k]);
  w.f64(s.quantizer.step);
  w.u8(uint8_t(s.quantizer.bits));
  if (s.source == ParametricSource::Coded) {
    w.varint(s.geometry.size());
    w.raw(s.geometry.data(), s.geometry.size());
    sizes.geometry = s.geometry.size();
  } else {
    // The vertices that keep their index and place (a torn cloth keeps
    // every old vertex and appends the new ones), then the new ones'
    // quantized coordinates.
    ByteWriter g;
    g.varint(uint64_t(s.keptVertices));
    for (int64_t q : s.added) g.varint(uint64_t(q));
    w.varint(g.bytes().size());
    w.raw(g.bytes().data(), g.bytes().size());
    sizes.geometry = g.bytes().size();
  }
  w.varint(s.hierarchyRecord.size());
  w.raw(s.hierarchyRecord.data(), s.hierarchyRecord.size());
  sizes.hierarchy = s.hierarchyRecord.size();
  return std::move(w.bytes());
}

void peekSources(const uint8_t* data, size_t size, CellSource& cells, ParametricSource& frame) {
  if (size < 2 || data[0] > uint8_t(CellSource::Edited) || data[1] > uint8_t(ParametricSource::Inherited))
    throw Error("section STAT: unknown cell or parametric frame source");
  cells = CellSource(data[0]);
  frame = ParametricSource(data[1]);
}

StaticPartSizes peekStaticPartSizes(const uint8_t* data, size_t size, uint16_t major) {
  ByteReader r(data, size, "section STAT");
  StaticPartSizes sizes;
  CellSource cells = CellSource::Coded;
  ParametricSource frame = ParametricSource::Coded;
  if (major >= 5) {
    peekSources(data, size, cells, frame);
    r.u8(), r.u8();
  }
  const size_t start = r.remaining();
  sizes.cellsEdited = cells == CellSource::Edited;
  if (sizes.cellsEdited) {
    const uint64_t changed = r.varint(r.remaining(), "changed cells");
    for (uint64_t k = 0; k < changed; ++k) r.varint(UINT64_MAX, "changed cell");
  }
  r.raw(size_t(r.varint(r.remaining(), "cells size")));
  r.varint(UINT64_MAX, "bit count");
  r.raw(size_t(r.varint(r.remaining(), "bits size")));
  sizes.connectivity = start - r.remaining();
  r.varint(1, "block count");
  r.varint(0, "block vertex list");
  r.raw(3 * 8 + 8 + 1);  // quantizer origin, step and bits
  sizes.geometry = r.varint(r.remaining(), "geometry size");
  r.raw(size_t(sizes.geometry));
  sizes.hierarchy = r.varint(r.remaining(), "hierarchy size");
  r.raw(size_t(sizes.hierarchy));
  return sizes;
}

StaticPart decodeStaticPart(const uint8_t* data, size_t size, int64_t numPoints, int64_t numCells, uint16_t major,
                            const PreviousSegment& previous) {
  ByteReader r(data, size, "section STAT");
  StaticPart s;
  s.formatMajor = major;
  if (major >= 5) {
    peekSources(data, size, s.cellSource, s.source);
    r.u8(), r.u8();
    if (previous.numPoints == 0 && (s.cellSource != CellSource::Coded || s.source != ParametricSource::Coded))
      throw Error("section STAT: the first segment refers to a previous one");
  }
  if (s.cellSource == CellSource::Coded) {
    s.cells = readCells(r, numPoints, numCells, major);
  } else {
    if (!previous.cells) throw Error("section STAT: edited cells need the previous segment's cells");
    s.cells = readEditedCells(r, numPoints, numCells, *previous.cells, major);
  }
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
  if (s.source == ParametricSource::Coded) {
    s.geometry.assign(gp, gp + g);
  } else {
    ByteReader sr(gp, g, "section STAT: inherited parametric frame");
    s.keptVertices = int64_t(sr.varint(uint64_t(std::min(numPoints, previous.numPoints)), "kept vertices"));
    const uint64_t top = (uint64_t(1) << s.quantizer.bits) - 1;
    // A coordinate takes a byte at least: a forged point count is refused
    // here, before its coordinates are allocated (the check of the count
    // against the cells comes after the whole STAT).
    const uint64_t coordinates = 3 * uint64_t(numPoints - s.keptVertices);
    if (coordinates > sr.remaining())
      throw Error("section STAT: the inherited parametric frame has " + std::to_string(sr.remaining()) +
                  " bytes for " + std::to_string(numPoints - s.keptVertices) + " added points (file corrupted)");
    s.added.resize(size_t(coordinates));
    for (int64_t& q : s.added) q = int64_t(sr.varint(top, "added vertex coordinate"));
    if (sr.remaining() != 0) throw Error("section STAT: trailing bytes in the inherited parametric frame");
  }
  const size_t h = size_t(r.varint(r.remaining(), "hierarchy size"));
  const uint8_t* hp = r.raw(h);
  s.hierarchyRecord.assign(hp, hp + h);
  if (r.remaining() != 0) throw Error("section STAT: trailing bytes");
  return s;
}

std::vector<double> inheritPositions(const StaticPart& s, const std::vector<double>& previous) {
  std::vector<double> out(previous.begin(), previous.begin() + 3 * s.keptVertices);
  const std::vector<double> added = s.quantizer.dequantize(s.added);
  out.insert(out.end(), added.begin(), added.end());
  return out;
}

} // namespace awc
