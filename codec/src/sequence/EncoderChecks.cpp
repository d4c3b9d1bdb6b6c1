#include "sequence/EncoderChecks.h"

#include "mesh/Vec3.h"
#include "sequence/FieldCoder.h"
#include "entropy/StaticCodec.h"
#include "awc/Error.h"

#include <algorithm>
#include "awc/FieldCoding.h"

#include <cmath>
#include <string>

namespace awc {

// The first frame is the parametric frame: the hierarchy, the predictor's
// weights and the local frames of every later frame come from its shape.
// A frame whose points coincide (or lie on a line) has none, and every later
// frame would be coded on a meaningless hierarchy, so it is refused.
void refuseDegenerateFirstFrame(const TriangleMesh& mesh, const double* X, double diagonal, const std::string& where) {
  const std::string advice = "; the first frame is the parametric frame every later one is coded on, so it must "
                             "have the mesh's shape: start the series at a step where it has";
  if (!(diagonal > 0))
    throw Error(where + ": all " + std::to_string(mesh.numVertices()) + " points coincide (bounding-box diagonal 0)" +
                advice);
  double area = 0;
  const auto& t = mesh.triangles();
  for (size_t k = 0; k < t.size(); k += 3) area += triangleArea(X, t[k], t[k + 1], t[k + 2]);
  if (!(area > 1e-12 * diagonal * diagonal))
    throw Error(where + ": its " + std::to_string(mesh.numTriangles()) +
                " triangles have no area (the points lie on a line or coincide)" + advice);
}

void checkCoordinates(const double* X, int64_t V, const std::string& where) {
  // The index stores errors and spreads as float32: coordinates must keep
  // them finite (1e36 leaves room for differences and sums).
  constexpr double kMaxCoordinate = 1e36;
  for (int64_t i = 0; i < 3 * V; ++i) {
    if (!std::isfinite(X[i])) throw Error(where + ": vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
    if (std::fabs(X[i]) > kMaxCoordinate)
      throw Error(where + ": vertex " + std::to_string(i / 3) + " has the coordinate " + formatNumber(X[i]) +
                  ", beyond the +-1e36 AWC can store errors for");
  }
}

void checkFrameTime(double time, const double* previous, const std::string& where) {
  if (!std::isfinite(time)) throw Error(where + ": time value is not finite");
  if (previous && !(time > *previous))
    throw Error(where + ": time values must increase (previous " + formatNumber(*previous) + ")");
}

void checkFrameArrays(const std::vector<FieldInfo>& table, const std::vector<DataArray>& arrays, int64_t V,
                      int64_t numCells, bool segmentStart, bool firstOfFile, const std::string& where,
                      std::vector<const DataArray*>& found) {
  found.assign(table.size(), nullptr);
  for (const DataArray& a : arrays) {
    validateArray(a, V, numCells, where);
    size_t k = 0;
    while (k < table.size() && !(table[k].name == a.name && table[k].association == a.association)) ++k;
    const std::string what = where + ": " + describeArray(fieldInfoOf(a));
    if (k == table.size()) throw Error(what + " was not declared when the file was opened");
    if (found[k]) throw Error(what + " is given twice");
    if (a.type != table[k].type || a.components != table[k].components)
      throw Error(what + " changed its type or component count");
    found[k] = &a;
  }
  if (segmentStart)
    for (size_t k = 0; k < table.size(); ++k)
      if (!found[k])
        throw Error(where + ": " + describeArray(table[k]) + " is missing from the first frame" +
                    (firstOfFile ? "" : " of a segment"));
}

// Options the codec cannot honour are refused with the value, before
// anything is built or written.
int32_t resolvedBlocks(const EncoderOptions& o, int64_t numPoints) {
  if (o.blocks > 0) return o.blocks;
  return int32_t(std::clamp<int64_t>((numPoints + kPointsPerBlock - 1) / kPointsPerBlock, 1, 64));
}

void validateOptions(const EncoderOptions& o) {
  if (o.blocks < 0 || o.blocks > 256)
    throw Error("encoder options: " + std::to_string(o.blocks) + " spatial blocks (0 automatic, 1 to 256)");
  if (uint8_t(o.rateMode) > 4 || uint8_t(o.frameMode) > 1 || uint8_t(o.contexts) > 2)
    throw Error("encoder options: unknown rate mode, frame mode or context model");
  // Every option is stored in HEAD, and a reader refuses a non-finite one,
  // whether or not the rate mode uses it.
  if (!std::isfinite(o.bitsPerVertex) || !std::isfinite(o.targetError))
    throw Error("encoder options: BitsPerVertex and the target error must be finite, got " +
                formatNumber(o.bitsPerVertex) + " and " + formatNumber(o.targetError));
  const HierarchyOptions& ho = o.hierarchy;
  for (const double x : {ho.edgeLengthCapFactor, ho.maxNormalTurn, ho.minTriangleQuality, ho.boundaryCornerAngle})
    if (!std::isfinite(x)) throw Error("encoder options: hierarchy option not finite (" + formatNumber(x) + ")");
  if (ho.baseVerticesPerComponent < 1)
    throw Error("encoder options: base vertices per component must be at least 1, got " +
                std::to_string(ho.baseVerticesPerComponent));
  if (o.rateMode == RateMode::FixedBitsPerVertex && !(o.bitsPerVertex > 0 && o.bitsPerVertex <= 1024))
    throw Error("encoder options: BitsPerVertex must be in (0, 1024], got " + std::to_string(o.bitsPerVertex));
  if (o.rateMode != RateMode::FixedBitsPerVertex && !(o.targetError > 0 && std::isfinite(o.targetError)))
    throw Error("encoder options: the target error must be positive and finite, got " + formatNumber(o.targetError));
  if (o.keyframeInterval < 1)
    throw Error("encoder options: KeyframeInterval must be at least 1, got " + std::to_string(o.keyframeInterval));
  if (o.groupSize < kAutomaticGroupSize || o.groupSize > 256)
    throw Error("encoder options: GroupSize must be -1 (automatic) or 0..256 (0 or 1: no B-frames), got " +
                std::to_string(o.groupSize));
  if (!(o.referenceBitsPerVertex >= 0) || !std::isfinite(o.referenceBitsPerVertex))
    throw Error("encoder options: ReferenceBitsPerVertex must be >= 0, got " + formatNumber(o.referenceBitsPerVertex));
  if (o.truncationPoints < 1 || o.truncationPoints > 64)
    throw Error("encoder options: truncation points must be 1..64, got " + std::to_string(o.truncationPoints));
  const TransformOptions& t = o.transform;
  if (!(t.epsilonW > 0 && std::isfinite(t.epsilonW)) || !(t.sigmaW > 0 && std::isfinite(t.sigmaW)) ||
      !(t.maxStencilMass >= 1 && std::isfinite(t.maxStencilMass)) || uint8_t(t.normalization) > 2 ||
      uint8_t(t.weights) > 1)
    throw Error("encoder options: predictor options out of range (epsilon " + formatNumber(t.epsilonW) + ", sigma " +
                formatNumber(t.sigmaW) + ", stencil mass cap " + formatNumber(t.maxStencilMass) + ")");
  if (!(t.scaleExponent > 0 && t.scaleExponent <= 1))
    throw Error("encoder options: detail scale exponent must be in (0, 1], got " + formatNumber(t.scaleExponent));
  validateFieldCoding(o.arrays, "encoder options: default array coding");
  for (const NamedFieldCoding& n : o.arrayCodings) validateFieldCoding(n.coding, "encoder options: array " + quoteName(n.name));
  if (o.parametricBits != 0 && (o.parametricBits < 8 || o.parametricBits > 30))
    throw Error("encoder options: ParametricBits must be 0 (automatic) or 8..30, got " + std::to_string(o.parametricBits));
}

int32_t resolvedGroupSize(const EncoderOptions& o) {
  if (o.groupSize != kAutomaticGroupSize) return o.groupSize;
  return o.rateMode == RateMode::FixedBitsPerVertex ? 0 : 8;
}

} // namespace awc
