// Decoder::Impl's streams decoded ahead (Impl::ahead): while frame() shows
// frame i, a worker decodes the streams the next calls need, and a call
// settles the ones it reads.  Why three on small meshes, why none after a
// jump: docs/DESIGN.md, "Hierarchical groups".
#include "sequence/DecoderImpl.h"

#include "parallel/WorkPool.h"

#include <algorithm>

namespace awc {

Decoder::Impl::CallKind Decoder::Impl::settleAheadFor(int64_t i, const Budget& budget, bool kept) {
  CallKind call;
  call.playback = i == lastFrame + 1 && budget == lastBudget;
  call.first = lastFrame == kNoCall;
  lastFrame = i;
  lastBudget = budget;
  // In playback (the frame after the previous call's, at its budget) the
  // slots this call reads are settled (frame i's stream, its missing
  // references') and a slot decoding a later stream runs on.  Any other
  // call settles them all first, so that the workers can help its replay.
  if (!call.playback) {
    settle();
    return call;
  }
  std::vector<int64_t> needs = kept ? std::vector<int64_t>{} : replayOrder(i, budget);
  needs.push_back(i);
  auto needed = [&](const Prefetched& p) {
    return p.running && std::find(needs.begin(), needs.end(), p.planned) != needs.end();
  };
  for (Prefetched& p : ahead)
    if (needed(p)) {
      // Rather than wait for a worker still on it, decode a later stream
      // no worker has started (the workers are behind: on small meshes a
      // stream takes longer than a synthesis).
      if (!p.task->done())
        for (Prefetched& q : ahead)
          if (&q != &p && !needed(q) && q.running && q.task->runHere()) break;
      p.settle();
    }
  return call;
}

void Decoder::Impl::decodeAhead(int64_t i, const Budget& budget, bool iKept, const CallKind& call) {
  // The streams the next calls need (playbackStreams): frame i + 1's, or in
  // a group the first reference of frame i + 1 that is not kept (frame 5 of
  // a group of 8 needs frame 6 first), and on small meshes the two after
  // it.  Their bytes are read here.  The tasks run on after frame()
  // returns (aheadOutlivesCall), beside what the caller does with the
  // frame, until a call that reads them settles them.  A failure there is
  // dropped: the call that needs that stream decodes it again and reports
  // it.  A frame of another segment needs that segment's model: it is not
  // decoded ahead.  A task runs only if a worker is free (WorkPool.h): one
  // that no worker started in time is not waited for.
  //   None after a jump: the next call may jump again, and a stream decoded
  // ahead and not asked for holds the worker that call's replay could use
  // (or is waited for).  The calls after the first of a playback get them,
  // and the first call on a file one (a viewer shows a file's first step,
  // then often plays it).
  WorkPool& pool = WorkPool::shared();
  std::vector<int64_t> plan;
  if (pool.threads() > 1)
    plan = playbackStreams(i, budget, iKept, call.playback ? aheadDepth(int64_t(segmentRecord(i).numPoints)) : call.first ? 1 : 0);
  for (Prefetched& p : ahead)
    if (p.stream() >= 0 && !(p.budget == budget && std::find(plan.begin(), plan.end(), p.stream()) != plan.end()))
      p.clear();
  for (int64_t j : plan) {
    if (std::any_of(ahead.begin(), ahead.end(), [&](const Prefetched& p) { return p.stream() == j; })) continue;
    auto free = std::find_if(ahead.begin(), ahead.end(), [](const Prefetched& p) { return p.stream() < 0; });
    if (free == ahead.end()) break;
    Prefetched& p = *free;
    try {
      readGeometry(j, p.payload);
    } catch (...) {
      break;  // reported by the call that needs it
    }
    p.planned = j;
    p.budget = budget;
    p.running = true;
    p.taskDecoded = false;
    pool.speculate(
        [this, &p, j, budget] {
          try {
            decodeReadStream(j, cutFor(j, budget), chainCutFor(j, budget), p.payload, p.values, p.chainValues);
            p.taskDecoded = true;
          } catch (...) {
          }
        },
        *p.task);
  }
}

} // namespace awc
