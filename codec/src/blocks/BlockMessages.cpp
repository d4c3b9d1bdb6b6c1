#include "blocks/BlockMessages.h"

#include "container/ArrayBytes.h"
#include "container/AwcFile.h"
#include "container/ByteStream.h"
#include "awc/Error.h"

#include <cstring>
#include <limits>

namespace awc {

namespace {

enum Tag : uint8_t { kOpening = 1, kFrame = 2, kStats = 3 };
constexpr uint32_t kMessageMagic = 0x4d435741;  // "AWCM"
constexpr const char* kWhat = "spatial block message";
// What one frame's figures take in a stats message (encodeBlockStats), and
// the least an array's take: the bounds a count is checked against.
constexpr size_t kFrameStatsBytes = 8 + 1 + 4 + 3 * 8 + 4 + 4;
constexpr size_t kFieldStatsMinBytes = 1 + 1 + 1 + 1 + 1 + 8 + 8 + 8 + 8 + 3;

void start(ByteWriter& w, Tag tag, int block) {
  w.u32(kMessageMagic);
  w.u16(kFormatMajor);
  w.u8(tag);
  w.varint(uint64_t(block));
}

int expect(ByteReader& r, Tag tag) {
  if (r.u32() != kMessageMagic || r.u16() != kFormatMajor || r.u8() != tag)
    throw Error(std::string(kWhat) + ": not the message expected here (another build of AWC on another process?)");
  return int(r.varint(255, "block"));
}

// n values of `size` bytes each, within what is left of the message.
size_t countOf(ByteReader& r, size_t size, const char* field) {
  return size_t(r.varint(r.remaining() / size, field));
}

void done(const ByteReader& r) {
  if (r.remaining() != 0) throw Error(std::string(kWhat) + ": " + std::to_string(r.remaining()) + " bytes too many");
}

} // namespace

void copyTuples(const DataArray& a, const std::vector<int64_t>& ids, uint8_t* out) {
  const size_t tuple = size_t(a.components) * size_t(valueTypeSize(a.type));
  for (size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] < 0 || ids[k] >= a.tuples)
      throw Error("arrays: " + quoteName(a.name) + " has " + std::to_string(a.tuples) + " tuples");
    std::memcpy(out + k * tuple, a.bytes.data() + size_t(ids[k]) * tuple, tuple);
  }
}

void copyPoints(const double* X, const std::vector<int64_t>& ids, double* out) {
  for (size_t k = 0; k < ids.size(); ++k) std::memcpy(out + 3 * k, X + 3 * ids[k], 3 * sizeof(double));
}

std::vector<uint8_t> encodeBlockOpening(const BlockOpening& o) {
  ByteWriter w;
  start(w, kOpening, o.block);
  // The options and the arrays (with their codings) as HEAD stores them:
  // every option, in the file's own checked encoding.
  SequenceHeader h;
  h.options = o.options;
  h.fields = o.fields;
  h.numPoints = uint64_t(o.positions.size() / 3);
  h.numCells = uint64_t(o.cells.numCells());
  h.diagonal = 1;  // not an option: HEAD's own field, which must be positive
  const std::vector<uint8_t> head = encodeHeader(h);
  w.varint(head.size());
  w.raw(head.data(), head.size());
  w.f64(o.pointRmseFactor);
  w.f64(o.cellRmseFactor);
  writeRawVector(w, o.positions);
  writeRawVector(w, o.cells.offsets);
  writeRawVector(w, o.cells.connectivity);
  return std::move(w.bytes());
}

BlockOpening decodeBlockOpening(const std::vector<uint8_t>& bytes) {
  ByteReader r(bytes.data(), bytes.size(), kWhat);
  BlockOpening o;
  o.block = expect(r, kOpening);
  const size_t headSize = size_t(r.varint(r.remaining(), "options"));
  const SequenceHeader h = decodeHeader(r.raw(headSize), headSize, kFormatMajor);
  o.options = h.options;
  o.options.blocks = 1;
  o.fields = h.fields;
  // Each array's coding by name: what codingFor() gave it on the first process.
  for (const FieldInfo& f : o.fields) o.options.arrayCodings.push_back({f.name, f.association, false, f.coding});
  o.pointRmseFactor = r.f64();
  o.cellRmseFactor = r.f64();
  o.positions = readRawVector<double>(r, "positions");
  o.cells.offsets = readRawVector<int64_t>(r, "cell offsets");
  o.cells.connectivity = readRawVector<int64_t>(r, "cells");
  done(r);
  if (o.positions.size() != 3 * h.numPoints || uint64_t(o.cells.numCells()) != h.numCells)
    throw Error(std::string(kWhat) + ": the block's counts do not match its mesh");
  return o;
}

std::vector<uint8_t> encodeBlockFrame(int block, double time, const double* positions,
                                      const std::vector<int64_t>& pointIds, const std::vector<DataArray>& arrays,
                                      const std::vector<int64_t>& cellIds) {
  size_t size = 64 + pointIds.size() * 3 * sizeof(double);
  for (const DataArray& a : arrays) {
    const std::vector<int64_t>& ids = a.association == Association::Point ? pointIds : cellIds;
    size += 64 + a.name.size() + ids.size() * size_t(a.components) * size_t(valueTypeSize(a.type));
  }
  ByteWriter w;
  w.bytes().reserve(size);
  start(w, kFrame, block);
  w.f64(time);
  w.varint(3 * pointIds.size());
  for (int64_t p : pointIds) w.raw(reinterpret_cast<const uint8_t*>(positions + 3 * p), 3 * sizeof(double));
  w.varint(arrays.size());
  for (const DataArray& a : arrays) {
    const std::vector<int64_t>& ids = a.association == Association::Point ? pointIds : cellIds;
    encodeArrayShape(w, a, int64_t(ids.size()));
    const size_t n = ids.size() * size_t(a.components) * size_t(valueTypeSize(a.type));
    w.varint(n);
    std::vector<uint8_t>& out = w.bytes();
    out.resize(out.size() + n);
    copyTuples(a, ids, out.data() + out.size() - n);
  }
  return std::move(w.bytes());
}

BlockFrame decodeBlockFrame(const std::vector<uint8_t>& bytes) {
  ByteReader r(bytes.data(), bytes.size(), kWhat);
  BlockFrame f;
  f.block = expect(r, kFrame);
  f.time = r.f64();
  f.positions = readRawVector<double>(r, "positions");
  const size_t numArrays = size_t(r.varint(4096, "array count"));
  for (size_t k = 0; k < numArrays; ++k) f.arrays.push_back(decodeDataArray(r));
  done(r);
  return f;
}

std::vector<uint8_t> encodeBlockStats(int block, const EncoderStats& s) {
  ByteWriter w;
  start(w, kStats, block);
  for (uint64_t v : {s.fileBytes, s.staticBytes, s.connectivityBytes, s.parametricGeometryBytes, s.hierarchyBytes})
    w.u64(v);
  for (int64_t v : {s.numPoints, s.baseVertices, s.levels}) w.svarint(v);
  w.f64(s.diagonal);
  // A block stream holds one segment; its figures are the stream's above.
  w.varint(s.frames.size());
  for (const EncodedFrameStats& f : s.frames) {
    w.f64(f.time);
    w.u8(uint8_t(f.type));
    w.u32(f.geometryBytes);
    w.f64(f.rmse);
    w.f64(f.maxError);
    w.f64(f.kg);
    w.u32(f.predictorMask);
    w.u32(f.parametricMask);
  }
  w.varint(s.fields.size());
  for (const EncodedFieldStats& f : s.fields) {
    encodeFieldInfo(w, f.info);
    w.u64(f.bytes);
    w.f64(f.maxError);
    w.f64(f.maxBound);
    for (int64_t v : {f.lossyFrames, f.losslessFrames, f.unchangedFrames}) w.svarint(v);
  }
  return std::move(w.bytes());
}

EncoderStats decodeBlockStats(const std::vector<uint8_t>& bytes, int& block) {
  ByteReader r(bytes.data(), bytes.size(), kWhat);
  EncoderStats s;
  block = expect(r, kStats);
  s.fileBytes = r.u64();
  s.staticBytes = r.u64();
  s.connectivityBytes = r.u64();
  s.parametricGeometryBytes = r.u64();
  s.hierarchyBytes = r.u64();
  s.numPoints = r.svarint();
  s.baseVertices = r.svarint();
  s.levels = r.svarint();
  s.diagonal = r.f64();
  s.frames.resize(countOf(r, kFrameStatsBytes, "frames"));
  for (EncodedFrameStats& f : s.frames) {
    f.time = r.f64();
    f.type = char(r.u8());
    f.geometryBytes = r.u32();
    f.rmse = r.f64();
    f.maxError = r.f64();
    f.kg = r.f64();
    f.predictorMask = r.u32();
    f.parametricMask = r.u32();
  }
  s.fields.resize(countOf(r, kFieldStatsMinBytes, "arrays"));
  for (size_t k = 0; k < s.fields.size(); ++k) {
    EncodedFieldStats& f = s.fields[k];
    f.info = decodeFieldInfo(r, k);
    f.bytes = r.u64();
    f.maxError = r.f64();
    f.maxBound = r.f64();
    f.lossyFrames = r.svarint();
    f.losslessFrames = r.svarint();
    f.unchangedFrames = r.svarint();
  }
  done(r);
  return s;
}

} // namespace awc
