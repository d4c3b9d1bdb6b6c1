#include "mesh/HierarchyRecordCoder.h"

#include "awc/Error.h"
#include "container/ByteStream.h"
#include "container/FormatConstants.h"
#include "entropy/LengthCodedValue.h"
#include "entropy/RangeCoder.h"
#include "entropy/Zstd.h"

#include <algorithm>

namespace awc {
namespace {

constexpr int kLengths = 33;      // bit lengths 0..32
constexpr int kTreeBits = 6;      // bits below the leading one in the models' tree
constexpr int kDirectTargets = 16;  // target indices 0..15 as symbols, then an escape

struct Models {
  std::vector<AdaptiveModel> length;            // by the previous vertex's length
  std::vector<BinaryModel> tree;                // (length, node) of the bits below the leading one
  AdaptiveModel target{kDirectTargets + 1, format::kModelIncrement, format::kModelLimit};
  Models() : length(kLengths, AdaptiveModel(kLengths, format::kModelIncrement, format::kModelLimit)),
             tree(size_t(kLengths) << kTreeBits) {}
  BinaryModel& node(int len, uint32_t n) { return tree[(size_t(len) << kTreeBits) + n]; }
};

void encodeBatch(RangeEncoder& enc, Models& m, int& previous, uint32_t s) {
  const int len = bitLength(s);
  enc.encode(m.length[size_t(previous)], len);
  previous = len;
  uint32_t n = 1;
  for (int bit = len - 2; bit >= 0; --bit) {
    const int b = int((s >> bit) & 1u);
    if (len - 2 - bit < kTreeBits) {
      enc.encodeBit(m.node(len, n), b);
      n = 2 * n + uint32_t(b);
    } else {
      enc.encodeBypass(uint32_t(b), 1);
    }
  }
}

bool decodeBatch(RangeDecoder& dec, Models& m, int& previous, uint32_t& s) {
  int len = 0;
  if (!dec.decode(m.length[size_t(previous)], len)) return false;
  previous = len;
  s = len ? 1 : 0;
  uint32_t n = 1;
  for (int bit = len - 2; bit >= 0; --bit) {
    int b = 0;
    if (len - 2 - bit < kTreeBits) {
      if (!dec.decodeBit(m.node(len, n), b)) return false;
      n = 2 * n + uint32_t(b);
    } else {
      uint32_t raw = 0;
      if (!dec.decodeBypass(1, raw)) return false;
      b = int(raw);
    }
    s = (s << 1) | uint32_t(b);
  }
  return true;
}

void encodeTarget(RangeEncoder& enc, Models& m, uint32_t t) {
  enc.encode(m.target, int(std::min<uint32_t>(t, kDirectTargets)));
  if (t < uint32_t(kDirectTargets)) return;
  const uint32_t rest = t - kDirectTargets;
  const int len = bitLength(rest);
  enc.encodeBypass(uint32_t(len), 6);
  if (len > 1) enc.encodeBypass(rest & ((1u << (len - 1)) - 1), len - 1);
}

bool decodeTarget(RangeDecoder& dec, Models& m, uint32_t& t) {
  int symbol = 0;
  if (!dec.decode(m.target, symbol)) return false;
  t = uint32_t(symbol);
  if (symbol < kDirectTargets) return true;
  uint32_t len = 0, low = 0;
  if (!dec.decodeBypass(6, len) || len > 31) return false;
  if (len > 1 && !dec.decodeBypass(int(len) - 1, low)) return false;
  t = kDirectTargets + (len ? (1u << (len - 1)) | low : 0);
  return true;
}

RecordSymbols decodeZstd(const uint8_t* data, size_t size, uint32_t V, const std::string& what) {
  // V varints of at most 5 bytes, one target varint per collapse, the counts.
  const std::vector<uint8_t> raw = zstdUnpack(data, size, size_t(V) * 10 + 32, what);
  ByteReader r(raw.data(), raw.size(), what);
  RecordSymbols s;
  if (r.varint() != V)
    throw Error(what + ": written for a different mesh (vertex count does not match " + std::to_string(V) + ")");
  s.numVertices = V;
  s.numBatches = uint32_t(r.varint(V, "batch count"));
  s.batchPlusOne.resize(V);
  size_t removed = 0;
  for (uint32_t& b : s.batchPlusOne) removed += (b = uint32_t(r.varint(s.numBatches, "vertex batch"))) != 0;
  s.targets.resize(removed);
  for (uint32_t& t : s.targets) t = uint32_t(r.varint(UINT32_MAX, "target index"));
  if (r.remaining() != 0) throw Error(what + ": trailing bytes");
  return s;
}

} // namespace

std::vector<uint8_t> encodeRecordSymbols(const RecordSymbols& s) {
  ByteWriter head;
  head.u8(kRecordVersionRange);
  head.varint(s.numVertices);
  head.varint(s.numBatches);
  RangeEncoder enc;
  Models m;
  int previous = 0;
  for (uint32_t b : s.batchPlusOne) encodeBatch(enc, m, previous, b);
  for (uint32_t t : s.targets) encodeTarget(enc, m, t);
  enc.finish();
  std::vector<uint8_t> out = head.bytes();
  out.insert(out.end(), enc.bytes().begin(), enc.bytes().end());
  return out;
}

RecordSymbols decodeRecordSymbols(const uint8_t* data, size_t size, uint32_t V, const std::string& what) {
  ByteReader head(data, size, what);
  const uint8_t version = head.u8();
  if (version == kRecordVersionZstd) return decodeZstd(data + 1, size - 1, V, what);
  if (version != kRecordVersionRange) throw Error(what + ": unknown version " + std::to_string(version));
  RecordSymbols s;
  if (head.varint() != V)
    throw Error(what + ": written for a different mesh (vertex count does not match " + std::to_string(V) + ")");
  s.numVertices = V;
  s.numBatches = uint32_t(head.varint(V, "batch count"));
  const size_t used = size - head.remaining();
  RangeDecoder dec(data + used, size - used);
  Models m;
  int previous = 0;
  s.batchPlusOne.resize(V);
  size_t removed = 0;
  for (uint32_t v = 0; v < V; ++v) {
    uint32_t& b = s.batchPlusOne[v];
    if (!decodeBatch(dec, m, previous, b)) throw Error(what + ": truncated (the batch of vertex " + std::to_string(v) + ")");
    if (b > s.numBatches)
      throw Error(what + ": vertex batch = " + std::to_string(b) + " exceeds " + std::to_string(s.numBatches) +
                  " (vertex " + std::to_string(v) + ")");
    removed += b != 0;
  }
  s.targets.resize(removed);
  for (size_t k = 0; k < removed; ++k)
    if (!decodeTarget(dec, m, s.targets[k]))
      throw Error(what + ": truncated (the target of collapse " + std::to_string(k) + ")");
  return s;
}

} // namespace awc
