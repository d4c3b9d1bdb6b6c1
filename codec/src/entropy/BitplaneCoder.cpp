#include "entropy/BitplaneCoder.h"
#include "container/FormatConstants.h"

#include "awc/Error.h"
#include "entropy/RangeCoder.h"

#include <algorithm>
#include <cmath>

namespace awc {
namespace {

constexpr int kBlock = format::kBitplaneBlock;
constexpr size_t kSuper = format::kBitplaneSuperBlock;  // blocks per super-block
constexpr double kScale = format::kBitplaneScale;       // 2^31: magnitudes are < 2^31

// Groups of planes [hi .. lo]: 30..27, then pairs, then plane 0.
struct Group {
  int hi, lo;
  int kind() const { return hi - lo == 3 ? 0 : (hi - lo == 1 ? 1 : 2); }
};

const std::vector<Group>& groups() {
  static const std::vector<Group> g = [] {
    std::vector<Group> v{{30, 27}};
    for (int hi = 26; hi >= 1; hi -= 2) v.push_back({hi, hi - 1});
    v.push_back({0, 0});
    return v;
  }();
  return g;
}

// Every block of the super-block starting at block b is fully significant.
bool superBlockDone(const std::vector<uint8_t>& blockDone, size_t b) {
  for (size_t k = b; k < std::min(blockDone.size(), b + kSuper); ++k)
    if (!blockDone[k]) return false;
  return true;
}

int msbIndex(uint32_t q) { return q ? 31 - __builtin_clz(q) : -1; }

// Adaptive binary models of one frame.  The most significant bit position
// of a coefficient inside a group is sent as binary decisions -- "significant
// in this group?", then which plane (two decisions for the first group of
// four planes, one for a pair) -- each with its own model per context and
// group kind: cheaper to code and faster to decode than one multi-symbol
// model.
struct Models {
  std::vector<BinaryModel> m;
  int numContexts;
  enum {
    kSig = 0, kPlaneHi = 3, kPlaneLo = 4, kPair = 6, kBlockFlag = 7, kSuperFlag = 10,
    kSigParentSignificant = 13,  // kSig's models for a coefficient whose parent is significant
    kSigSibling = 16, kSigBoth = 19,
    kPerContext = 22
  };
  explicit Models(int n) : m(size_t(n) * kPerContext), numContexts(n) {}
  void reset(int n) {
    numContexts = n;
    m.assign(size_t(n) * kPerContext, BinaryModel{});
  }
  BinaryModel& at(int ctx, int which) { return m[size_t(ctx) * kPerContext + size_t(which)]; }
};

// The model set of coefficient i's significance bit.  With parent/sibling
// contexts (ContextModel::Parent) it depends on whether the parent and the
// sibling are significant so far; encoder and decoder ask this one function,
// each with its own record of significance, so they cannot disagree.
// parent, sibling: the layout's arrays (null without those contexts), as
// pointers so that the decoder's passes keep them in registers.
template <class IsSignificant>
int significanceModel(const int32_t* parent, const int32_t* sibling, size_t i, IsSignificant isSignificant) {
  if (!parent) return Models::kSig;
  const bool p = parent[i] >= 0 && isSignificant(size_t(parent[i]));
  const bool s = sibling[i] >= 0 && isSignificant(size_t(sibling[i]));
  return p ? (s ? Models::kSigBoth : Models::kSigParentSignificant) : (s ? Models::kSigSibling : Models::kSig);
}

const int32_t* parentsOf(const BitplaneLayout& layout) { return layout.parent.empty() ? nullptr : layout.parent.data(); }
const int32_t* siblingsOf(const BitplaneLayout& layout) { return layout.parent.empty() ? nullptr : layout.sibling.data(); }

// Encodes the plane offset s (1 .. group size) of a newly significant
// coefficient; returns nothing to decode for a single-plane group.
void encodeOffset(RangeEncoder& e, Models& md, int ctx, const Group& g, int s) {
  const int k = g.kind();
  if (k == 0) {
    const int v = s - 1;  // 0..3
    e.encodeBit(md.at(ctx, Models::kPlaneHi), v >> 1);
    e.encodeBit(md.at(ctx, Models::kPlaneLo + (v >> 1)), v & 1);
  } else if (k == 1) {
    e.encodeBit(md.at(ctx, Models::kPair), s - 1);
  }
}

[[gnu::always_inline]] inline bool decodeOffset(RangeDecoder& d, Models& md, int ctx, const Group& g, int& s) {
  const int k = g.kind();
  if (k == 0) {
    int hi = 0, lo = 0;
    if (!d.decodeBit(md.at(ctx, Models::kPlaneHi), hi) || !d.decodeBit(md.at(ctx, Models::kPlaneLo + hi), lo))
      return false;
    s = 1 + (hi << 1) + lo;
  } else if (k == 1) {
    int b = 0;
    if (!d.decodeBit(md.at(ctx, Models::kPair), b)) return false;
    s = 1 + b;
  } else {
    s = 1;
  }
  return true;
}

// Buffers reused from call to call (one set per thread): the per-frame path
// allocates nothing once they have grown to the mesh's size.
struct EncoderWork {
  // sigQ: the magnitudes of the significant coefficients in the order they
  // became significant (the refinement passes read them in a row);
  // planes: per block, bit p set where a coefficient's top bit is plane p,
  // bit 31 where one is zero (never significant).
  std::vector<uint32_t> q, sigQ, planes;
  std::vector<int8_t> msb;
  std::vector<uint8_t> significant, blockDone;
  Models models{1};
};

// A block's plane bits: which groups make any of its coefficients
// significant (its flag), and whether all are once a group is done.
constexpr uint32_t kZeroBit = 1u << 31;
uint32_t planeBit(int8_t msb) { return msb >= 0 ? 1u << msb : kZeroBit; }
uint32_t groupBits(const Group& g) { return ((2u << g.hi) - 1) & ~((1u << g.lo) - 1); }
uint32_t belowBits(const Group& g) { return ((1u << g.lo) - 1) | kZeroBit; }

struct DecoderWork {
  std::vector<uint32_t> mag, sigList;
  std::vector<int8_t> low;
  std::vector<uint8_t> negative, blockDone;
  std::vector<double> snap;
  Models models{1};
};

// One per thread, shared by every instantiation of decodePasses (a
// thread_local inside the template would be one per instantiation).  Not
// inlined: in the ParaView plugin (position-independent code) every
// thread_local access is a call to __tls_get_addr, and inlined into the
// passes the compiler redid that call in their loops instead of keeping
// the address (4 % of a million-vertex step through the reader).
[[gnu::noinline]] DecoderWork& decoderWork() {
  thread_local DecoderWork w;
  return w;
}

[[gnu::noinline]] EncoderWork& encoderWork() {
  thread_local EncoderWork w;
  return w;
}

} // namespace

std::vector<uint8_t> BitplaneEncoder::encode(const double* c, const BitplaneLayout& layout, double& maxAbs,
                                             size_t maxBytes, int lowestPlane, bool powerOfTwoScale) {
  const size_t n = layout.size();
  maxAbs = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(c[i])) throw Error("bitplane encoder: non-finite coefficient " + std::to_string(i));
    maxAbs = std::max(maxAbs, std::fabs(c[i]));
  }
  // The smallest power of two >= max|c|: max|c| / scale stays in [1/2, 1],
  // so the top plane is as full as before, and the index stores 1 byte.
  if (powerOfTwoScale && maxAbs > 0) {
    int e = 0;
    const double m = std::frexp(maxAbs, &e);
    maxAbs = std::ldexp(1.0, m == 0.5 ? e - 1 : e);
  }
  if (maxAbs == 0 || maxBytes == 0) return {};
  EncoderWork& w = encoderWork();
  w.q.resize(n);
  w.msb.resize(n);
  const size_t numBlocks = (n + kBlock - 1) / kBlock;
  w.planes.assign(numBlocks, 0);
  for (size_t i = 0; i < n; ++i) {
    w.q[i] = uint32_t(std::min(kScale - 1, std::floor(std::fabs(c[i]) / maxAbs * kScale)));
    w.msb[i] = int8_t(msbIndex(w.q[i]));
    w.planes[i / kBlock] |= planeBit(w.msb[i]);
  }
  w.significant.assign(n, 0);
  w.sigQ.clear();
  w.blockDone.assign(numBlocks, 0);
  w.models.reset(layout.numContexts);
  const uint8_t* ctx = layout.context.data();
  RangeEncoder enc;
  // Work past the byte budget is wasted: the stream is cut there.
  bool full = false;
  for (const Group& g : groups()) {
    const int kind = g.kind();
    // A coefficient becomes significant in the group that holds its top
    // bit, so "any insignificant one reaches plane lo" is "any top bit in
    // lo..hi": the block's plane bits say it without reading the block.
    const uint32_t inGroup = groupBits(g);
    for (size_t b = 0; b < numBlocks && !full; ++b) {
      if (b % kSuper == 0) {
        if (superBlockDone(w.blockDone, b)) {
          b += kSuper - 1;
          continue;
        }
        // Super-block flag: does anything in these blocks become significant
        // in this group?  Spares the block flags of quiet regions.
        uint32_t planes = 0;
        for (size_t k = b; k < std::min(numBlocks, b + kSuper); ++k) planes |= w.planes[k];
        const bool any = (planes & inGroup) != 0;
        enc.encodeBit(w.models.at(ctx[b * kBlock], Models::kSuperFlag + kind), any);
        if (!any) {
          b += kSuper - 1;
          continue;
        }
      }
      if (w.blockDone[b]) continue;
      const size_t i0 = b * kBlock, i1 = std::min(n, i0 + kBlock);
      const bool any = (w.planes[b] & inGroup) != 0;
      enc.encodeBit(w.models.at(ctx[i0], Models::kBlockFlag + kind), any);
      if (any) {
        for (size_t i = i0; i < i1; ++i) {
          if (w.significant[i]) continue;
          const bool sig = w.msb[i] >= g.lo;
          const int which =
              significanceModel(parentsOf(layout), siblingsOf(layout), i, [&](size_t j) { return w.significant[j] != 0; });
          enc.encodeBit(w.models.at(ctx[i], which + kind), sig);
          if (sig) {
            encodeOffset(enc, w.models, ctx[i], g, w.msb[i] - g.lo + 1);
            enc.encodeBypassBit(c[i] < 0);
            w.significant[i] = 1;
            w.sigQ.push_back(w.q[i]);
          }
        }
        // All significant now: no top bit below this group, no zero.
        w.blockDone[b] = (w.planes[b] & belowBits(g)) == 0;
      }
      full = enc.bytesNeeded() >= maxBytes;
    }
    // Refinement bits: plane p of each coefficient whose top bit is above
    // it (q >= 2^(p+1)), in the order they became significant.
    for (int p = g.hi; p >= g.lo && !full; --p) {
      for (uint32_t q : w.sigQ)
        if (q >> (p + 1)) enc.encodeBypassBit((q >> p) & 1u);
      full = enc.bytesNeeded() >= maxBytes;
    }
    if (full || g.lo <= lowestPlane) break;
  }
  enc.finish();
  std::vector<uint8_t> out = enc.bytes();
  if (out.size() > maxBytes) out.resize(maxBytes);
  return out;
}

namespace {

// The decoder's passes; Snapping is a template parameter so that the plain
// decode (the reader's path) carries no snapshot checks in its loops.
// Adding: the decoded values are added to `values` (v + 0.0 for a
// coefficient the stream leaves out, as a separate sum would give).
template <bool Snapping, bool Adding = false>
void decodePasses(const uint8_t* data, size_t size, double maxAbs, const BitplaneLayout& layout, double* values,
                  const std::vector<size_t>& snapshots, const std::function<void(size_t, const double*)>& onSnapshot) {
  const size_t n = layout.size();
  if (!(maxAbs > 0) || !std::isfinite(maxAbs)) {
    if constexpr (Adding)
      for (size_t i = 0; i < n; ++i) values[i] += 0.0;
    else
      std::fill(values, values + n, 0.0);
    for (size_t k = 0; k < snapshots.size(); ++k)
      if (onSnapshot) onSnapshot(k, values);
    return;
  }
  DecoderWork& w = decoderWork();
  w.mag.assign(n, 0);
  w.low.assign(n, 31);  // lowest plane known; 31: not significant
  w.negative.assign(n, 0);
  // Sized once: a coefficient enters the list once.  Written through a
  // pointer and a count, not push_back, whose call would let the range
  // decoder's state escape and keep it in memory through the passes.
  if (w.sigList.size() < n) w.sigList.resize(n);
  uint32_t* const sigList = w.sigList.data();
  size_t numSig = 0;
  const size_t numBlocks = (n + kBlock - 1) / kBlock;
  w.blockDone.assign(numBlocks, 0);
  w.models.reset(layout.numContexts);
  const uint8_t* ctx = layout.context.data();
  const double unit = maxAbs / kScale;

  // Everything below works through local pointers: a store through an
  // int8_t or uint8_t array may alias anything, so the vectors' data
  // pointers would be reloaded after every one.
  int8_t* const low = w.low.data();
  uint32_t* const mag = w.mag.data();
  uint8_t* const negative = w.negative.data();
  const int32_t* const parent = parentsOf(layout);
  const int32_t* const sibling = siblingsOf(layout);

  // The middle of the interval the received bits leave open, times the
  // signed unit; 0 for a coefficient not significant (31).  Branch-free:
  // the loop was a fifth of a frame's decoding, with a mispredicted branch
  // per coefficient.  -(a * u) == a * -u exactly, so the values are the
  // same bits.
  double halfOf[32];
  for (int lo = 0; lo < 31; ++lo) halfOf[lo] = lo > 0 ? double(1u << (lo - 1)) : 0.5;
  halfOf[31] = 0;
  const double signedUnit[2] = {unit, -unit};
  auto reconstruct = [&](double* out) {
    for (size_t i = 0; i < n; ++i) {
      const int lo = low[i];
      const double f = lo == 31 ? 0.0 : signedUnit[negative[i]];
      const double v = (double(mag[i]) + halfOf[lo]) * f;
      if constexpr (Adding)
        out[i] += v;
      else
        out[i] = v;
    }
  };

  // A cut at s bytes decodes exactly the symbols decoded before the decoder
  // first needs byte s: snapshot then.
  size_t nextSnap = 0;
  RangeDecoder dec(data, size);
  auto takeSnapshotsAt = [&](bool atEnd, size_t position) {
    while (nextSnap < snapshots.size() && (atEnd || position > snapshots[nextSnap])) {
      if (onSnapshot) {
        w.snap.resize(n);
        reconstruct(w.snap.data());
        onSnapshot(nextSnap, w.snap.data());
      }
      ++nextSnap;
    }
  };
  auto takeSnapshots = [&](bool atEnd) { takeSnapshotsAt(atEnd, dec.position()); };

  auto whichModel = [&](size_t i) { return significanceModel(parent, sibling, i, [&](size_t j) { return low[j] != 31; }); };
  // Significance pass over one flagged block of group g: each coefficient
  // not yet significant sends whether it becomes so, its plane and its sign.
  // False when the stream ends.
  auto significancePass = [&](const Group& g, int kind, size_t i0, size_t i1) {
    for (size_t i = i0; i < i1; ++i) {
      if (low[i] != 31) continue;
      int sig = 0, s = 0;
      uint32_t sign = 0;
      // Significance, plane and sign arrive together for reconstruction:
      // a cut inside them leaves the coefficient insignificant.
      if (!dec.decodeBit(w.models.at(ctx[i], whichModel(i) + kind), sig)) return false;
      if (sig) {
        if (!decodeOffset(dec, w.models, ctx[i], g, s)) return false;
        // A cut that ends before the sign leaves this coefficient out.
        if constexpr (Snapping) takeSnapshotsAt(false, dec.position());
        if (!dec.decodeBypassBit(sign)) return false;
        const int m = g.lo + s - 1;
        mag[i] = 1u << m;
        low[i] = int8_t(m);
        negative[i] = uint8_t(sign);
        sigList[numSig++] = uint32_t(i);
      }
      if constexpr (Snapping) takeSnapshots(false);
    }
    // Only a flagged block can have changed: the others keep their state
    // (this loop over every block of every group was a fifth of decoding).
    bool allSig = true;
    for (size_t i = i0; i < i1; ++i) allSig &= low[i] != 31;
    w.blockDone[i0 / kBlock] = allSig;
    return true;
  };

  // Refinement pass of group g: one raw bit per plane for every coefficient
  // significant above it.  False when the stream ends.
  auto refinementPass = [&](const Group& g) {
    for (int p = g.hi; p >= g.lo; --p)
      for (size_t k = 0; k < numSig; ++k) {
        const uint32_t i = sigList[k];
        if (low[i] <= p) continue;  // msb at or below p: nothing to refine
        uint32_t bit = 0;
        if (!dec.decodeBypassBit(bit)) return false;
        mag[i] |= bit << p;
        low[i] = int8_t(p);
        if constexpr (Snapping) takeSnapshots(false);
      }
    return true;
  };

  if constexpr (Snapping) takeSnapshots(false);
  bool done = dec.exhausted();
  for (const Group& g : groups()) {
    if (done) break;
    const int kind = g.kind();
    // Block flags (in super-blocks of kSuper), then the flagged blocks.
    for (size_t b = 0; b < numBlocks && !done; ++b) {
      if (b % kSuper == 0) {
        if (superBlockDone(w.blockDone, b)) {
          b += kSuper - 1;
          continue;
        }
        int any = 0;
        if (!dec.decodeBit(w.models.at(ctx[b * kBlock], Models::kSuperFlag + kind), any)) {
          done = true;
          break;
        }
        if constexpr (Snapping) takeSnapshots(false);
        if (!any) {
          b += kSuper - 1;
          continue;
        }
      }
      if (w.blockDone[b]) continue;
      const size_t i0 = b * kBlock, i1 = std::min(n, i0 + kBlock);
      int any = 0;
      if (!dec.decodeBit(w.models.at(ctx[i0], Models::kBlockFlag + kind), any)) {
        done = true;
        break;
      }
      if constexpr (Snapping) takeSnapshots(false);
      if (any && !significancePass(g, kind, i0, i1)) done = true;
    }
    if (!done && !refinementPass(g)) done = true;
  }
  if constexpr (Snapping) takeSnapshots(true);
  reconstruct(values);
}

} // namespace

void BitplaneDecoder::decode(const uint8_t* data, size_t size, double maxAbs, const BitplaneLayout& layout,
                             double* values, const std::vector<size_t>& snapshots,
                             const std::function<void(size_t, const double*)>& onSnapshot) {
  if (snapshots.empty())
    decodePasses<false>(data, size, maxAbs, layout, values, snapshots, onSnapshot);
  else
    decodePasses<true>(data, size, maxAbs, layout, values, snapshots, onSnapshot);
}

void BitplaneDecoder::decodeAdding(const uint8_t* data, size_t size, double maxAbs, const BitplaneLayout& layout,
                                   double* values) {
  decodePasses<false, true>(data, size, maxAbs, layout, values, {}, {});
}

} // namespace awc
