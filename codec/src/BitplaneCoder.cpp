#include "awc/BitplaneCoder.h"

#include "awc/Error.h"
#include "awc/RangeCoder.h"

#include <algorithm>
#include <cmath>

namespace awc {
namespace {

constexpr int kTopPlane = 30;  // magnitudes are < 2^31
constexpr int kBlock = 16;
constexpr size_t kSuper = 16;  // blocks per super-block
constexpr double kScale = 2147483648.0;  // 2^31

// Groups of planes [hi .. lo]: 30..27, then pairs, then plane 0.
struct Group {
  int hi, lo;
  int kind() const { return hi - lo == 3 ? 0 : (hi - lo == 1 ? 1 : 2); }
  int symbols() const { return hi - lo + 2; }
};

std::vector<Group> groups() {
  std::vector<Group> g{{30, 27}};
  for (int hi = 26; hi >= 1; hi -= 2) g.push_back({hi, hi - 1});
  g.push_back({0, 0});
  return g;
}

int msbIndex(uint32_t q) { return q ? 31 - __builtin_clz(q) : -1; }

// Models of one frame: per context, per group kind.
struct Models {
  std::vector<AdaptiveModel> symbol;
  std::vector<BinaryModel> block, super;
  int numContexts;
  explicit Models(int n) : numContexts(n) {
    for (int c = 0; c < n; ++c)
      for (int k = 0; k < 3; ++k) symbol.emplace_back(k == 0 ? 5 : (k == 1 ? 3 : 2), 24, 1 << 13);
    block.resize(size_t(n) * 3);
    super.resize(size_t(n) * 3);
  }
  BinaryModel& sup(int ctx, int kind) { return super[size_t(ctx) * 3 + size_t(kind)]; }
  AdaptiveModel& sym(int ctx, int kind) { return symbol[size_t(ctx) * 3 + size_t(kind)]; }
  BinaryModel& blk(int ctx, int kind) { return block[size_t(ctx) * 3 + size_t(kind)]; }
};

} // namespace

std::vector<uint8_t> BitplaneEncoder::encode(const double* c, const BitplaneLayout& layout, double& maxAbs,
                                             size_t maxBytes) {
  const size_t n = layout.size();
  maxAbs = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(c[i])) throw Error("bitplane encoder: non-finite coefficient " + std::to_string(i));
    maxAbs = std::max(maxAbs, std::fabs(c[i]));
  }
  if (maxAbs == 0 || maxBytes == 0) return {};
  std::vector<uint32_t> q(n);
  for (size_t i = 0; i < n; ++i)
    q[i] = uint32_t(std::min(kScale - 1, std::floor(std::fabs(c[i]) / maxAbs * kScale)));

  RangeEncoder enc;
  Models models(layout.numContexts);
  std::vector<int8_t> msb(n);
  for (size_t i = 0; i < n; ++i) msb[i] = int8_t(msbIndex(q[i]));
  std::vector<uint8_t> significant(n, 0);
  std::vector<uint32_t> sigList;  // in the order coefficients became significant
  sigList.reserve(n);
  const size_t numBlocks = (n + kBlock - 1) / kBlock;
  std::vector<uint8_t> blockDone(numBlocks, 0);  // every member significant
  auto superDone = [&](size_t b) {
    for (size_t k = b; k < std::min(numBlocks, b + kSuper); ++k)
      if (!blockDone[k]) return false;
    return true;
  };

  // Work past the byte budget is wasted: the stream is cut there.
  bool full = false;
  for (const Group& g : groups()) {
    for (size_t b = 0; b < numBlocks && !full; ++b) {
      if (b % kSuper == 0 && superDone(b)) {
        b += kSuper - 1;
        continue;
      }
      if (b % kSuper == 0) {
        // Super-block flag: does anything in these kSuper blocks become
        // significant in this group?  Spares the block flags of quiet regions.
        bool any = false;
        for (size_t i = b * kBlock; i < std::min(n, (b + kSuper) * kBlock); ++i)
          any |= !significant[i] && msb[i] >= g.lo;
        enc.encodeBit(models.sup(layout.context[b * kBlock], g.kind()), any);
        if (!any) {
          b += kSuper - 1;
          continue;
        }
      }
      if (blockDone[b]) continue;
      const size_t i0 = b * kBlock, i1 = std::min(n, i0 + kBlock);
      bool any = false, allSig = true;
      for (size_t i = i0; i < i1; ++i)
        if (!significant[i]) any |= msb[i] >= g.lo;
      enc.encodeBit(models.blk(layout.context[i0], g.kind()), any);
      if (any) {
        for (size_t i = i0; i < i1; ++i) {
          if (significant[i]) continue;
          const int s = msb[i] >= g.lo ? msb[i] - g.lo + 1 : 0;
          enc.encode(models.sym(layout.context[i], g.kind()), s);
          if (s) {
            enc.encodeBypass(c[i] < 0, 1);
            significant[i] = 1;
            sigList.push_back(uint32_t(i));
          }
        }
      }
      for (size_t i = i0; i < i1; ++i) allSig &= significant[i] != 0;
      blockDone[b] = allSig;
      full = enc.bytesNeeded() >= maxBytes;
    }
    for (int p = g.hi; p >= g.lo && !full; --p) {
      for (uint32_t i : sigList)
        if (msb[i] > p) enc.encodeBypass((q[i] >> p) & 1u, 1);
      full = enc.bytesNeeded() >= maxBytes;
    }
    if (full) break;
  }
  enc.finish();
  std::vector<uint8_t> out = enc.bytes();
  if (out.size() > maxBytes) out.resize(maxBytes);
  return out;
}

void BitplaneDecoder::decode(const uint8_t* data, size_t size, double maxAbs, const BitplaneLayout& layout,
                             double* values, const std::vector<size_t>& snapshots,
                             const std::function<void(size_t, const double*)>& onSnapshot) {
  const size_t n = layout.size();
  std::fill(values, values + n, 0.0);
  if (!(maxAbs > 0) || !std::isfinite(maxAbs)) {
    for (size_t k = 0; k < snapshots.size(); ++k)
      if (onSnapshot) onSnapshot(k, values);
    return;
  }
  std::vector<uint32_t> mag(n, 0);
  std::vector<int8_t> low(n, 31);  // lowest plane known; 31: not significant
  std::vector<uint8_t> negative(n, 0);
  std::vector<uint32_t> sigList;
  sigList.reserve(n);
  const size_t numBlocks = (n + kBlock - 1) / kBlock;
  std::vector<uint8_t> blockDone(numBlocks, 0);
  auto superDone = [&](size_t b) {
    for (size_t k = b; k < std::min(numBlocks, b + kSuper); ++k)
      if (!blockDone[k]) return false;
    return true;
  };
  Models models(layout.numContexts);
  const double unit = maxAbs / kScale;

  auto reconstruct = [&](double* out) {
    for (size_t i = 0; i < n; ++i) {
      if (low[i] == 31) {
        out[i] = 0;
        continue;
      }
      const double half = low[i] > 0 ? double(1u << (low[i] - 1)) : 0.5;
      const double v = (double(mag[i]) + half) * unit;
      out[i] = negative[i] ? -v : v;
    }
  };

  // Snapshots: a cut at s bytes decodes exactly the symbols decoded before
  // the decoder first needs byte s.
  size_t nextSnap = 0;
  std::vector<double> snap;
  RangeDecoder dec(data, size);
  auto takeSnapshots = [&](bool atEnd) {
    while (nextSnap < snapshots.size() && (atEnd || dec.position() > snapshots[nextSnap])) {
      if (onSnapshot) {
        snap.resize(n);
        reconstruct(snap.data());
        onSnapshot(nextSnap, snap.data());
      }
      ++nextSnap;
    }
  };
  takeSnapshots(false);
  bool done = dec.exhausted();
  for (const Group& g : groups()) {
    if (done) break;
    for (size_t b = 0; b < numBlocks && !done; ++b) {
      if (b % kSuper == 0 && superDone(b)) {
        b += kSuper - 1;
        continue;
      }
      if (b % kSuper == 0) {
        int any = 0;
        if (!dec.decodeBit(models.sup(layout.context[b * kBlock], g.kind()), any)) {
          done = true;
          break;
        }
        takeSnapshots(false);
        if (!any) {
          b += kSuper - 1;
          continue;
        }
      }
      if (blockDone[b]) continue;
      const size_t i0 = b * kBlock, i1 = std::min(n, i0 + kBlock);
      int any = 0;
      if (!dec.decodeBit(models.blk(layout.context[i0], g.kind()), any)) {
        done = true;
        break;
      }
      takeSnapshots(false);
      if (any) {
        for (size_t i = i0; i < i1; ++i) {
          if (low[i] != 31) continue;
          int s = 0;
          if (!dec.decode(models.sym(layout.context[i], g.kind()), s)) {
            done = true;
            break;
          }
          takeSnapshots(false);
          if (s) {
            uint32_t sign = 0;
            if (!dec.decodeBypass(1, sign)) {
              done = true;
              break;
            }
            // Significance and sign arrive together for reconstruction.
            const int m = g.lo + s - 1;
            mag[i] = 1u << m;
            low[i] = int8_t(m);
            negative[i] = uint8_t(sign);
            sigList.push_back(uint32_t(i));
            takeSnapshots(false);
          }
        }
      }
      bool allSig = true;
      for (size_t i = i0; i < i1; ++i) allSig &= low[i] != 31;
      blockDone[b] = allSig;
    }
    for (int p = g.hi; p >= g.lo && !done; --p)
      for (uint32_t i : sigList) {
        if (low[i] <= p) continue;  // msb at or below p: nothing to refine
        uint32_t bit = 0;
        if (!dec.decodeBypass(1, bit)) {
          done = true;
          break;
        }
        mag[i] |= bit << p;
        low[i] = int8_t(p);
        takeSnapshots(false);
      }
  }
  takeSnapshots(true);
  reconstruct(values);
}

} // namespace awc
