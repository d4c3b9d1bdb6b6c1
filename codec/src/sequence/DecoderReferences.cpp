// Decoder::Impl's references: which frames a frame is predicted from
// (PredictionStructure, or the stored chain of files before format 7), the
// reference built of them (ReferenceStore), the few decoded references kept
// between calls, and the depth-first replay of what a step lacks.
#include "sequence/DecoderImpl.h"

namespace awc {

// Which frames frame i (of the current segment) is predicted from: the
// prediction structure from format 7 on, the stored chain before.
FrameRole Decoder::Impl::roleOf(int64_t i) const {
  if (file->majorVersion() >= 7) return seg->structure.role(i);
  FrameRole r;
  r.type = record(i).type;
  r.ref0 = record(i).reference;
  return r;
}
// Whether B-frame role r may predict from its third reference (code 3).
bool Decoder::Impl::quadraticAllowed(const FrameRole& r) const { return file->majorVersion() >= 12 && r.ref2 >= 0; }

// The reconstructions frame i's reference is built of (at most three).
int Decoder::Impl::directReferences(int64_t i, int64_t out[3]) const {
  const FrameRole r = roleOf(i);
  if (r.type == FrameType::I) return 0;
  out[0] = r.ref0;
  if (r.type == FrameType::B) {
    out[1] = r.ref1;
    if (quadraticAllowed(r) && ReferenceStore::usesQuadratic(record(i).predictorMask)) return out[2] = r.ref2, 3;
    return 2;
  }
  if (record(i).predictorMask) return out[1] = roleOf(r.ref0).ref0, 2;
  return 1;
}

// Builds frame i's reference from the kept references (present at
// `key`); returns whether any of them drifted.
bool Decoder::Impl::predict(int64_t i, const Budget& key) {
  DecoderSegment& g = *seg;
  const FrameRecord& rec = record(i);
  const FrameRole r = roleOf(i);
  if (r.type == FrameType::B && ReferenceStore::usesQuadratic(rec.predictorMask) && !quadraticAllowed(r))
    throw Error(frameWhere(i) + ": a B-frame part on the quadratic " +
                (file->majorVersion() < 12
                     ? "(format " + std::to_string(file->majorVersion()) + " has none)"
                     : std::string("where the frame has no third reference (the middle of a group after a keyframe)")) +
                " (file corrupted)");
  if ((r.type == FrameType::B ? !g.references.validBChoice(g.model, rec.predictorMask, true)
                              : (rec.predictorMask & ~ReferenceStore::allParts(g.model)) != 0) ||
      !ReferenceStore::validIntraMask(g.model, rec.parametricMask))
    throw Error(frameWhere(i) + ": the predictor mask names hierarchy levels the segment does not have (file corrupted)");
  if (r.type == FrameType::I) {
    g.references.predictIntra(g.model, rec.parametricMask);
    return false;
  }
  auto kept = [&](int64_t j) -> StoredReference& {
    StoredReference* s = g.references.find(j, key);
    if (!s) throw Error(frameWhere(i) + ": internal error: reference frame " + std::to_string(j) + " not decoded");
    s->lastUse = ++g.useClock;
    return *s;
  };
  StoredReference& r0 = kept(r.ref0);
  if (r.type == FrameType::B) {
    StoredReference& r1 = kept(r.ref1);
    StoredReference* r2 = nullptr;
    double q[3] = {};
    if (ReferenceStore::usesQuadratic(rec.predictorMask)) {  // validBChoice: format 12, a third reference
      r2 = &kept(r.ref2);
      quadraticWeights(times[size_t(i)], times[size_t(r.ref0)], times[size_t(r.ref1)], times[size_t(r.ref2)], q);
    }
    g.references.predictB(g.model, r0, r1, interpolationWeight(times[size_t(i)], times[size_t(r.ref0)], times[size_t(r.ref1)]),
                          rec.predictorMask, r2, q);
    return r0.drift || r1.drift || (r2 && r2->drift);
  }
  StoredReference* r00 = nullptr;
  double factor = -1;  // the chain's 2 R0 - R00
  if (rec.predictorMask) {
    const int64_t j00 = roleOf(r.ref0).ref0;
    r00 = &kept(j00);
    if (usesGroups(header().options))
      factor = extrapolationFactor(times[size_t(i)], times[size_t(r.ref0)], times[size_t(j00)]);
  }
  g.references.predictP(g.model, r0, r00, rec.predictorMask, factor);
  g.references.takeParametricLevels(g.model, rec.parametricMask);
  return r0.drift || (r00 && r00->drift);
}

// A new kept reference for frame j at `key`: first drops the least
// recently used entries beyond the capacity, except those in `keep`
// (what the frames still to be decoded need, and the current prediction's).
StoredReference& Decoder::Impl::keepReference(int64_t j, const Budget& key, bool referencesDrift, bool cutDrift,
                                              const std::vector<int64_t>& keep) {
  DecoderSegment& g = *seg;
  while (g.references.entries().size() >= g.referenceCapacity) {
    StoredReference* victim = nullptr;
    for (const auto& e : g.references.entries()) {
      const bool needed = e->budget == key && std::find(keep.begin(), keep.end(), e->frame) != keep.end();
      if (!needed && (!victim || e->lastUse < victim->lastUse)) victim = e.get();
    }
    if (!victim) break;  // all needed: hold one more for now
    g.references.release(victim);
  }
  StoredReference& e = g.references.acquire(j);
  e.budget = key;
  e.referencesDrift = referencesDrift;
  e.drift = referencesDrift || cutDrift;
  e.lastUse = ++g.useClock;
  return e;
}

// Decodes into the kept references every frame frame i's reference needs
// (directly or on the way) that is not kept at budget b, from its
// keyframe or from what is kept: a chain replays the frames since the
// keyframe, a hierarchical group the anchors and at most ceil(log2 G)
// B-frames.  The streams are independent of each other, so they are
// decoded a few at a time on all threads; only the cheap accumulation
// into the references is sequential.  Returns the streams decoded.

// The frames frame i's reference needs that are not kept at budget b
// (the frames in `assumeKept` counted as kept), references before the frames
// predicted from them: depth first from i.
std::vector<int64_t> Decoder::Impl::replayOrder(int64_t i, const Budget& b, const std::vector<int64_t>& assumeKept) const {
  const DecoderSegment& g = *seg;
  const Budget key = referenceKey(b);
  auto missing = [&](int64_t j) {
    return std::find(assumeKept.begin(), assumeKept.end(), j) == assumeKept.end() && !g.references.find(j, key);
  };
  std::vector<int64_t> order;
  std::vector<std::pair<int64_t, bool>> stack;
  int64_t d[3];
  for (int n = directReferences(i, d), k = 0; k < n; ++k)
    if (missing(d[k])) stack.push_back({d[k], false});
  while (!stack.empty()) {
    auto [j, expanded] = stack.back();
    const bool done = std::find(order.begin(), order.end(), j) != order.end();
    if (done || expanded) {
      stack.pop_back();
      if (!done) order.push_back(j);
      continue;
    }
    stack.back().second = true;
    for (int n = directReferences(j, d), k = 0; k < n; ++k)
      if (missing(d[k]) && std::find(order.begin(), order.end(), d[k]) == order.end()) stack.push_back({d[k], false});
  }
  return order;
}

std::vector<int64_t> Decoder::Impl::playbackStreams(int64_t i, const Budget& b, bool iKept, size_t count) const {
  const Budget key = referenceKey(b);
  std::vector<int64_t> streams, kept;
  if (iKept) kept.push_back(i);
  const int64_t n = int64_t(times.size());
  for (int64_t k = i + 1; k < n && sameSegment(i, k) && streams.size() < count; ++k) {
    // Frame k's missing references, then its own stream unless it was
    // among them (a reference is displayed from what is kept).
    for (int64_t j : replayOrder(k, b, kept)) {
      streams.push_back(j);
      kept.push_back(j);
    }
    if (std::find(kept.begin(), kept.end(), k) == kept.end() && !seg->references.find(k, key)) {
      streams.push_back(k);
      if (roleOf(k).isReference) kept.push_back(k);
    }
  }
  if (streams.size() > count) streams.resize(count);
  return streams;
}

int64_t Decoder::Impl::prepareReferences(int64_t i, const Budget& b, OwnStream* own) {
  DecoderSegment& g = *seg;
  const Budget key = referenceKey(b);
  const std::vector<int64_t> order = replayOrder(i, b);
  int64_t d[3];
  // What the frames after position t still need.
  auto neededAfter = [&](size_t t) {
    std::vector<int64_t> keep;
    for (size_t u = t; u <= order.size(); ++u) {
      const int n = directReferences(u < order.size() ? order[u] : i, d);
      keep.insert(keep.end(), d, d + n);
    }
    return keep;
  };
  // A stream decoded ahead during an earlier call (playback: the next
  // frame's missing references) is not decoded again.
  auto prefetched = [&](int64_t j) { return this->prefetched(j, b) != nullptr; };
  std::string ownError;
  for (size_t j0 = 0; j0 < order.size(); j0 += kChainBatch) {
    const size_t n = std::min<size_t>(order.size() - j0, kChainBatch);
    for (size_t t = 0; t < n; ++t)
      if (!prefetched(order[j0 + t])) readGeometry(order[j0 + t], batchPayload[t]);
    // Frame i's own stream joins the last batch: it depends on no reference.
    const bool withOwn = own && j0 + n == order.size();
    if (withOwn) readGeometry(i, *own->payload);
    std::vector<std::string> errors(n);
    WorkPool::shared().parallelFor(int64_t(n + withOwn), 1, [&](int64_t t0, int64_t t1) {
      for (int64_t t = t0; t < t1; ++t) {
        if (size_t(t) == n) {
          try {
            decodeReadStream(i, own->cut, own->chainCut, *own->payload, *own->values, *own->chainValues);
          } catch (const std::exception& e) {
            ownError = e.what();
          }
          continue;
        }
        const int64_t j = order[j0 + size_t(t)];
        if (prefetched(j)) continue;
        try {
          batchValues[size_t(t)].resize(g.model.numCoefficients());
          const size_t cut = chainCutFor(j, b);
          BitplaneDecoder::decode(batchPayload[size_t(t)].data(), cut, record(j).maxAbs, g.model.layout,
                                  batchValues[size_t(t)].data());
          checkCoefficients(j, cut, batchValues[size_t(t)].data());
        } catch (const std::exception& e) {
          errors[size_t(t)] = e.what();
        }
      }
    });
    for (size_t t = 0; t < n; ++t) {
      const int64_t j = order[j0 + t];
      if (!errors[t].empty()) throw Error(errors[t]);
      const bool drift = predict(j, key);
      StoredReference& e = keepReference(j, key, drift, chainCutFor(j, b) < record(j).referenceBytes, neededAfter(j0 + t));
      Prefetched* p = this->prefetched(j, b);
      const std::vector<double>& v = p ? chainSide(cutFor(j, b), chainCutFor(j, b), p->values, p->chainValues)
                                       : batchValues[t];
      g.references.reconstruct(g.model, v.data(), e.base.data(), e.det.data());
      if (p) p->clear();
    }
    if (withOwn) {
      // Reported after the references' errors, as the call would without it.
      if (!ownError.empty()) throw Error(ownError);
      own->decoded = true;
    }
  }
  return int64_t(order.size());
}

} // namespace awc
