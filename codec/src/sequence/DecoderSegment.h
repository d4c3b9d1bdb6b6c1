// DecoderSegment: what the decoder holds for one segment of a file (a
// stretch of frames on one mesh): its static part decoded (cells, the
// sequence model on its parametric frame), the geometry's references and
// the array decoders with their chains.  The decoder keeps the segment
// it is in and the one it came from, so playback and scrubbing across a
// mesh change do not decode a static part twice.
#pragma once

#include "container/AwcFile.h"
#include "sequence/FieldCoder.h"
#include "sequence/PredictionStructure.h"
#include "sequence/ReferenceStore.h"
#include "sequence/SequenceModel.h"
#include "transform/FieldTransform.h"
#include "awc/Decoder.h"

#include <algorithm>
#include <memory>
#include <vector>

namespace awc {

// Segment `index`'s cells decoded from the file alone: from the last
// segment at or before it whose cells are coded, through the edits.
PolygonCells segmentCells(AwcFileReader& file, size_t index);

struct DecoderSegment {
  // Field k's chain: the frame it last decoded, at which budget, and
  // states it passed through.  An array's entries form a chain from its
  // keyframe (an I-frame or lossless entry), so a jump with arrays selected
  // would replay up to a keyframe interval of entries: it goes on from the
  // nearest kept state of the chain before it instead (Impl::decodeField).
  // Kept: every kKeepStride-th frame of a chain, and the frame a jump asked
  // for; `keptLimit` bytes of them, the least recently used dropped first.
  struct FieldChain {
    FieldDecoder decoder;
    int64_t at = -1;
    double budget = 0;
    std::vector<uint8_t> bytes;
    struct Kept {
      int64_t frame = -1;
      double budget = 0;
      uint64_t lastUse = 0;
      FieldDecoder state;
    };
    static constexpr int64_t kKeepStride = 4;
    std::vector<Kept> kept;
    uint64_t keptLimit = 0, clock = 0;
    // The kept state nearest before or at frame i among frames [start, i]
    // at budget b, or null.
    const Kept* nearest(int64_t start, int64_t i, double b);
    // Keeps the decoder's state as frame j's at budget b, where it fits.
    void keep(int64_t j, double b);
    // Whether a state for every one of `frames` frames fits (small arrays):
    // then playback keeps them too, and a looped playback goes on from
    // them instead of decoding each entry again.  Fewer slots than frames
    // would be evicted, least recently used, before a loop came back.
    bool keepsEveryFrame(int64_t frames) const {
      const uint64_t one = std::max<uint64_t>(1, decoder.memoryBytes());
      return decoder.ready() && frames <= kMaxKept && keptLimit / one >= uint64_t(frames);
    }
    static constexpr int64_t kMaxKept = 4096;
  };

  size_t index = 0;  // in the file's segment table
  // The user's cells; empty once released (Decoder::releaseCells), when
  // `cellsReleased` says to decode them again from the file if asked.
  PolygonCells cells;
  bool cellsReleased = false;
  // The sequence model without its mesh and hierarchy (released once the
  // transform and layout are built), and M_par's positions.
  SequenceModel model;
  std::vector<double> parametric;
  FieldTransformSet fieldTransforms;  // the field decoders point into these
  FieldDecoder::Shelf fieldShelf;     // ... and borrow their entries' buffers here
  std::vector<FieldChain> fieldChains;
  // Geometry: which frame is predicted from which (format 7; older files
  // have their chain's types in the index), and the decoded references
  // (coefficient domain, each at the cuts of one budget), the least
  // recently used dropped first beyond `referenceCapacity`: what playback
  // needs (`playbackCapacity`), or more where the decoder's reference
  // memory holds more (setReferenceMemory).
  PredictionStructure structure;
  ReferenceStore references;
  size_t playbackCapacity = 3;
  size_t referenceCapacity = 3;
  uint64_t useClock = 0;
  // The references kept: as many as `bytes` holds, never fewer than
  // playback needs; the arrays' kept states: `bytes` shared by the arrays.
  void setReferenceMemory(uint64_t bytes);
  // Scratch, sized on first use: the coefficients at the display and the
  // chain cut (chainValues only where the two differ) and a reconstruction
  // that is not kept (base, det).
  std::vector<double> values, chainValues, base, det;

  // Reads and decodes segment `index`'s static part (STAT), checked against
  // the counts and checksum of its segment record.  A parametric frame
  // inherited from the previous segment comes from `previous` when that is
  // the previous segment, else it is decoded from the file.  Not movable
  // once built: the field decoders refer to its transforms.
  // progress(fraction, stage) as the start-up goes (Decoder::setProgressReport).
  using Progress = Decoder::ProgressReport;
  static std::unique_ptr<DecoderSegment> load(AwcFileReader& file, size_t index, const DecoderSegment* previous,
                                              const Progress& progress = {});
};

} // namespace awc
