// Encoder::Impl: the encoder's state for an open file (header, records,
// the current segment's model, references and pending frames), shared by
// Encoder.cpp (segments, frames, prediction) and EncoderTargets.cpp (the
// cut of a frame's stream under an error target, and its truncation table).
#pragma once

#include "awc/Encoder.h"

#include "container/AwcFile.h"
#include "container/Crc32.h"
#include "container/ValueChecksum.h"
#include "container/FormatConstants.h"
#include "sequence/FieldCoder.h"
#include "sequence/EncoderChecks.h"
#include "sequence/InheritedFrame.h"
#include "transform/FieldTransform.h"
#include "transform/ParametricGeometry.h"
#include "sequence/RateControl.h"
#include "sequence/PredictionStructure.h"
#include "sequence/ReferenceStore.h"
#include "sequence/SequenceModel.h"
#include "entropy/StaticCodec.h"
#include "container/StaticPart.h"
#include "container/ByteStream.h"
#include "entropy/BitplaneCoder.h"
#include "awc/Error.h"
#include "awc/Metrics.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>

namespace awc {

// Every this many frames of a segment (and at every keyframe) the arrays'
// entries are coded without the previous frame, so a jump replays at most
// this many entries of each array, as many frames as a group of B-frames
// spans (docs/DESIGN.md, "Fields": +1.9-4.0 % bytes with the Bullet
// scenes' solver arrays, jumps with nothing kept 1.6-2.0x faster).
constexpr int64_t kArrayChainFrames = 8;

struct Encoder::Impl {
  EncoderOptions options;
  SequenceHeader header;
  std::unique_ptr<AwcFileWriter> writer;
  std::vector<FrameRecord> records;
  std::vector<SegmentRecord> segments;
  EncoderStats stats;
  bool finished = false;
  // The current segment: its model, counts and first frame.
  SequenceModel model;
  int64_t V = 0, numCells = 0, segmentFirst = 0;
  // References (frames as the decoder reconstructs them) and scratch.
  ReferenceStore refs;
  // Frames added and not yet written (the first is frame records.size()):
  // under groups, those since the last anchor; each with its arrays already
  // coded (they are coded in time order, on their own chains).
  struct PendingFrame {
    std::vector<double> X;
    FrameRecord rec;
    std::vector<uint8_t> stream, fields;
    EncodedFrameStats stats;
  };
  std::vector<PendingFrame> pending;
  int64_t added = 0;  // frames given to addFrame
  // startSegment closed the segment and then refused its new mesh: no
  // frame may join the closed one (its last frame was coded as an anchor).
  bool segmentClosed = false;
  FrameRecord& recordOf(int64_t j) {
    return j < int64_t(records.size()) ? records[size_t(j)] : pending[size_t(j) - records.size()].rec;
  }
  std::vector<double> base, det, coef, values, recBase, recDet, positions;
  // Fields: one transform per component count (they share the geometry's
  // stencils), one encoder per declared array.
  FieldTransformSet fieldTransforms;
  // The buffers the arrays' entries borrow (about one per thread each),
  // declared first so that they outlive the encoders that point to them.
  FieldEncoder::Shelf fieldEncoderShelf;
  FieldDecoder::Shelf fieldModelShelf;
  std::vector<FieldEncoder> fieldEncoders;
  std::vector<const DataArray*> frameArrays;
  ParametricQuantizer quantizer;  // the current segment's parametric quantizer
  // Under a target: the last stored size of each kind of frame (I, P, B by
  // bisection level), and the kind being coded.
  size_t lastTargetBytes[16] = {};
  int targetClass = 0;
  // A whole-run target: squared error and vertices of the stored frames so
  // far, and the rate-distortion slope (equalSlopeCut).
  double runSquaredError = 0, runVertices = 0, runLambda = 0;
  PolygonCells cells;             // the current segment's cells

  const SegmentRecord& segment() const { return segments.back(); }
  // The unit of relative errors for the whole file: the first frame's
  // diagonal (HEAD), in every segment, so a target means the same thing
  // before and after a mesh change (a segment's own diagonal is recorded).
  double diagonal() const { return header.diagonal; }
  size_t bytesFor(double bitsPerVertex) const { return std::max<size_t>(1, budgetBytes(bitsPerVertex, uint64_t(V))); }
  // Reconstructed positions from decoded coefficient values, on the chain's
  // current reference.
  const std::vector<double>& reconstruct(const double* v) {
    refs.reconstruct(model, v, recBase.data(), recDet.data());
    model.transform.synthesize(recBase.data(), recDet.data(), positions.data());
    return positions;
  }
  double largestParametricStep(const SegmentRecord& seg) const;
  std::vector<uint8_t> buildSegment(const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
                                    const std::string& where, bool inherit);
  void checkFrame(size_t index, double time, const double* X, const std::vector<DataArray>& arrays,
                  const std::string& where);
  std::vector<uint8_t> encodeToTarget(const double* X, FrameRecord& rec, std::vector<double>& refValues,
                                      const std::string& where);
  void measureCuts(const double* X, const std::vector<uint8_t>& stream, FrameRecord& rec,
                   std::vector<double>& refValues);
  EncodedFrameStats frameStats(const FrameRecord& rec) const;
  uint32_t choosePredictor(const FrameRole& role, double time);
  void predictP(const FrameRole& role, uint32_t mask, double time);
  uint32_t chooseBPredictor(const FrameRole& role, const StoredReference& r0, const StoredReference& r1, double w,
                            const StoredReference* r2, const double* q);
  uint32_t chooseIntraPredictor();
  uint32_t chooseParametricLevels(const FrameRole& role);
  void partCosts(int64_t j, size_t parts, double* out);
  void partCosts(double d, size_t parts, double* out);
  void codeFrame(const PredictionStructure& ps, int64_t j);
  void codePending(int64_t end);
  void codePendingGeometry(int64_t end);
  void writePending();
  void writeFrame(PendingFrame& p);
  double equalSlopeError(const std::vector<size_t>& cuts, const std::vector<TruncationPoint>& measured,
                         double allowed);
  void encodeFields(bool intra, FrameRecord& rec, std::vector<uint8_t>& payload, const std::string& where,
                    const std::function<void()>& beside = {});
};

} // namespace awc
