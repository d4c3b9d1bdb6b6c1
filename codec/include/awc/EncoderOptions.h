// Options of awc::Encoder, with their defaults.  Every option is recorded in
// the file's header.
#pragma once

#include "awc/FieldCoding.h"
#include "awc/ProgressiveHierarchy.h"
#include "awc/TransformOptions.h"

#include <cstdint>
#include <vector>

namespace awc {

enum class FrameMode : uint8_t { IOnly = 0, PFrames = 1 };

enum class RateMode : uint8_t {
  FixedBitsPerVertex = 0,  // bitsPerVertex bits per vertex per frame
  RelativeRmse = 1,        // per frame: RMSE / bbox diagonal <= targetError
  KGError = 2,             // per frame: KG error (percent) <= targetError
  MaxError = 3,            // per frame: max vertex error / diagonal <= targetError (guaranteed)
  // Format 6: the RMSE over every vertex of every frame / diagonal <=
  // targetError (guaranteed at every prefix of the run), bits spread over
  // the frames at an equal rate-distortion slope.
  SequenceRmse = 4,
};

enum class ContextModel : uint8_t {
  Single = 0,        // one adaptive model for every coefficient
  AxisAndLevel = 1,  // per axis (tangent 1, tangent 2, normal, base) x level class
  Parent = 2,        // one model set; a detail's significance bit is coded under whether the
                     // same axis of its parent (the vertex it collapsed onto) is significant yet
};

constexpr int32_t kAutomaticGroupSize = -1;

struct EncoderOptions {
  RateMode rateMode = RateMode::FixedBitsPerVertex;
  double bitsPerVertex = 4.0;  // FixedBitsPerVertex: geometry bits per vertex per frame
  double targetError = 1e-4;   // the other rate modes
  FrameMode frameMode = FrameMode::PFrames;
  int32_t keyframeInterval = 32;  // an I-frame every this many frames (P-frames mode)
  // P-frames: predict each part (base, each detail level) to second order,
  // 2 R(t-1) - R(t-2), where that leaves smaller residuals (format 6).
  bool secondOrderPrediction = true;
  // I- and P-frames: predict a detail level from the parametric frame's own
  // details where that codes cheaper (format 11; the frames' masks in the
  // index say where, so the header stores nothing).  Off: I-frames on zero
  // details and P-frames on their reference alone, as format 10 coded them.
  bool parametricDetails = true;
  // Format 12: B-frames may predict a level from the quadratic through
  // their two references and a third on their way from the keyframe (the
  // far end of the interval bisection halved), where that codes cheaper
  // than the interpolation: motion that curves across the span.  Off
  // only to measure what it gives.
  bool quadraticInterpolation = true;
  // Format 7: frames between anchors every groupSize frames are B-frames,
  // predicted from the decoded frames on both sides in bisection order
  // (PredictionStructure.h): a random-access step decodes the anchors from
  // its keyframe and at most ceil(log2 groupSize) B-frames instead of
  // every frame since the keyframe.  0 or 1: the I/P chain of format 6.
  // -1 (the default): groups of 8 under an error target, the chain at a
  // fixed bit rate (docs/DESIGN.md, "Hierarchical groups": equal bits for
  // every frame suit a chain; a hierarchy needs its anchors coded better,
  // which an error target does by itself).  The file stores what it used.
  int32_t groupSize = kAutomaticGroupSize;
  // The input's points were float32 (format 7): readers hand them back as
  // float32, so a float series does not double in memory or on disk when
  // it is read or decoded.  The codec itself works in double either way.
  bool float32Points = false;
  // The reference of a P-frame is the previous frame decoded at this budget;
  // 0 means the full stored frame (closed loop at the encoded rate).  Readers
  // at or above it decode without drift.
  double referenceBitsPerVertex = 0;
  TransformOptions transform;  // the predictor (stored in HEAD)
  // Quantization of the parametric frame, bits per coordinate; 0 (the
  // default): automatic, 10..20 from the mesh's edge lengths
  // (ParametricGeometry.h says why coarser is better).
  int32_t parametricBits = 0;
  // Single by default: per-axis/level models measured 0.3-4 % worse RMSE at
  // equal rate on both shared sequences (docs/BENCHMARKS.md) -- the adaptive
  // binary models learn the statistics faster than split contexts pay off.
  ContextModel contexts = ContextModel::Parent;
  // Entries of each frame's truncation table, sqrt(2) apart in bytes (10:
  // down to 1/23 of the stored size; format 6: 2 bytes each below it).
  int32_t truncationPoints = 10;
  HierarchyOptions hierarchy;
  // Point and cell arrays: the coding of every floating-point array unless
  // `arrayCodings` names it (integer arrays are always lossless).  The
  // default guarantees |error| <= 1e-3 x the run's range so far on every
  // value: a quarter of one step of a 256-colour map (docs/DESIGN.md,
  // "Fields", says why and what it costs).
  FieldCoding arrays;
  std::vector<NamedFieldCoding> arrayCodings;
  // Spatial blocks (format 8): the mesh is cut into this many blocks of
  // cells, each coded as its own stream with its own hierarchy, so that a
  // parallel reader decodes only the blocks it returns; seam points are
  // stored exactly, once, so blocks meet without cracks at every budget
  // (docs/DESIGN.md, "Spatial blocks").  1 (the default): one stream, the
  // format 7 layout.  0: one block per kPointsPerBlock points.  Blocks need
  // one mesh for the whole run (no segments).
  int32_t blocks = 1;
};

// What blocks = 0 aims at per block.
constexpr int64_t kPointsPerBlock = int64_t(1) << 19;
// The block count `o` gives a mesh of numPoints points.
int32_t resolvedBlocks(const EncoderOptions& o, int64_t numPoints);

// The group size `o` resolves to (groupSize, or for kAutomaticGroupSize
// what its rate mode calls for).
int32_t resolvedGroupSize(const EncoderOptions& o);

// The coding `o` gives an array (integer arrays: lossless).
FieldCoding codingFor(const EncoderOptions& o, const FieldInfo& f);

} // namespace awc
