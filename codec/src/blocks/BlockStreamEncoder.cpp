// BlockStreamEncoder: one spatial block's stream, an unchanged one-stream
// awc::Encoder on the block's mesh, opened and fed by the messages of the
// process that holds the whole mesh (BlockedFileEncoder).
#include "awc/BlockedEncoding.h"

#include "blocks/BlockMessages.h"
#include "sequence/EncoderImpl.h"
#include "awc/Encoder.h"
#include "awc/Error.h"

#include <cstdio>

namespace awc {

BlockStreamEncoder::BlockStreamEncoder(const std::string& path, const std::vector<uint8_t>& opening) {
  const BlockOpening o = decodeBlockOpening(opening);
  block_ = o.block;
  numPoints_ = int64_t(o.positions.size() / 3);
  encoder_.reset(new Encoder);
  encoder_->open(path, o.positions.data(), int64_t(o.positions.size() / 3), o.cells, o.options, o.fields);
  std::vector<FieldEncoder>& encoders = encoder_->impl_->fieldEncoders;
  for (size_t k = 0; k < encoders.size() && k < o.fields.size(); ++k)
    encoders[k].setRmseFactor(o.fields[k].association == Association::Point ? o.pointRmseFactor : o.cellRmseFactor);
}

// An unfinished awc::Encoder removes its own temporary; the stream appears
// at its path only when finish() succeeds.
BlockStreamEncoder::~BlockStreamEncoder() = default;

int BlockStreamEncoder::block() const { return block_; }

void BlockStreamEncoder::addFrame(const std::vector<uint8_t>& message) {
  const BlockFrame f = decodeBlockFrame(message);
  if (f.block != block_)
    throw Error("spatial block " + std::to_string(block_) + ": handed a frame of block " + std::to_string(f.block));
  addFrame(f.time, f.positions, f.arrays);
}

void BlockStreamEncoder::addFrame(double time, const std::vector<double>& positions,
                                  const std::vector<DataArray>& arrays) {
  if (positions.size() != size_t(3 * numPoints_))
    throw Error("spatial block " + std::to_string(block_) + ": a frame of " + std::to_string(positions.size() / 3) +
                " points for its " + std::to_string(numPoints_));
  encoder_->addFrame(time, positions.data(), arrays);
}

std::vector<uint8_t> BlockStreamEncoder::finish() { return encodeBlockStats(block_, encoder_->finish()); }

} // namespace awc
