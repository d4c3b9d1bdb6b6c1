#include "blocks/BlockedEncoder.h"

#include "parallel/WorkPool.h"
#include "awc/Error.h"

#include <exception>

namespace awc {

Encoder::Blocked::Blocked(const std::string& target, const double* firstFrame, int64_t numPoints,
                          const PolygonCells& cells, const EncoderOptions& o, const std::vector<FieldInfo>& fields,
                          int blocks)
    : file(target, firstFrame, numPoints, cells, o, fields, blocks) {
  streams.resize(size_t(blocks));
  // The blocks are independent encoders: their hierarchies build side by
  // side (each encoder's output does not depend on its threads).
  forEachBlock([&](size_t b) {
    streams[b].reset(new BlockStreamEncoder(file.streamPath(int(b)), file.openingMessage(int(b))));
  });
}

void Encoder::Blocked::forEachBlock(const std::function<void(size_t)>& fn) {
  std::vector<std::string> errors(streams.size());
  WorkPool::shared().parallelFor(int64_t(streams.size()), 1, [&](int64_t a, int64_t z) {
    for (size_t b = size_t(a); b < size_t(z); ++b) {
      try {
        fn(b);
      } catch (const std::exception& e) {
        errors[b] = "spatial block " + std::to_string(b) + " of " + std::to_string(streams.size()) + ": " + e.what();
      }
    }
  });
  for (const std::string& e : errors)
    if (!e.empty()) throw Error(e);
}

void Encoder::Blocked::codeFrame(double time, const double* X, const std::vector<DataArray>& arrays) {
  // In this process the shares go straight to the blocks' encoders (the
  // messages would copy them twice); they are what the messages carry.
  positionsOf.resize(streams.size());
  arraysOf.resize(streams.size());
  forEachBlock([&](size_t b) {
    file.frameShare(int(b), X, arrays, positionsOf[b], arraysOf[b]);
    streams[b]->addFrame(time, positionsOf[b], arraysOf[b]);
  });
}

const EncoderStats& Encoder::Blocked::finish() {
  if (file.frames() == 0) throw Error("encoder: no frames were added");
  std::vector<std::vector<uint8_t>> figures(streams.size());
  for (size_t b = 0; b < streams.size(); ++b) figures[b] = streams[b]->finish();
  streams.clear();
  stats_ = file.finish(figures);
  return stats_;
}

} // namespace awc
