// The HEAD payload: counts, the encoder's options and the field table,
// written and read with every check a reader makes before it allocates
// (docs/FORMAT.md section 3).
#include "container/AwcFile.h"

#include "container/ByteStream.h"
#include "container/FormatConstants.h"
#include "sequence/PredictionStructure.h"
#include "awc/Error.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace awc {

std::vector<uint8_t> encodeHeader(const SequenceHeader& h) {
  ByteWriter w;
  const EncoderOptions& o = h.options;
  // Format 4: the major version again, under HEAD's CRC (the file header
  // has none): a version byte changed in the file header is refused
  // instead of selecting another layout.
  w.u16(kFormatMajor);
  w.u64(h.numPoints);
  w.u64(h.numCells);
  w.u8(uint8_t(o.rateMode));
  w.f64(o.bitsPerVertex);
  w.f64(o.targetError);
  w.u8(uint8_t(o.frameMode));
  w.u32(uint32_t(o.keyframeInterval));
  w.f64(o.referenceBitsPerVertex);
  w.u8(uint8_t(o.transform.weights));
  w.f64(o.transform.epsilonW);
  w.f64(o.transform.sigmaW);
  w.f64(o.transform.maxStencilMass);
  w.u8(uint8_t(o.transform.normalization));
  w.u32(uint32_t(o.parametricBits));
  w.u8(uint8_t(o.contexts));
  w.u32(uint32_t(o.truncationPoints));
  w.u32(uint32_t(o.hierarchy.baseVerticesPerComponent));
  w.f64(o.hierarchy.edgeLengthCapFactor);
  w.f64(o.hierarchy.maxNormalTurn);
  w.f64(o.hierarchy.minTriangleQuality);
  w.f64(o.hierarchy.boundaryCornerAngle);
  for (int k = 0; k < 3; ++k) w.f64(h.boundsMin[k]);
  for (int k = 0; k < 3; ++k) w.f64(h.boundsMax[k]);
  w.f64(h.diagonal);
  w.u32(h.numBlocks);
  w.varint(h.fields.size());
  for (const FieldInfo& f : h.fields) encodeFieldInfo(w, f);
  w.u8(o.secondOrderPrediction ? 1 : 0);  // format 6
  w.u16(uint16_t(o.groupSize));            // format 7
  w.u8(o.float32Points ? 1 : 0);           // format 7
  w.f64(o.transform.scaleExponent);        // format 13
  return std::move(w.bytes());
}

void encodeFieldInfo(ByteWriter& w, const FieldInfo& f) {
  w.string(f.name);
  w.u8(uint8_t(f.association));
  w.u8(uint8_t(f.type));
  w.varint(uint64_t(f.components));
  w.u8(uint8_t(f.coding.mode));
  w.f64(f.coding.target);
}

FieldInfo decodeFieldInfo(ByteReader& r, size_t k) {
  FieldInfo f;
  f.name = r.string();
  const std::string where = r.what() + ": array " + std::to_string(k) + " (" + quoteName(f.name) + ")";
  const uint8_t assoc = r.u8(), type = r.u8();
  if (assoc > 1 || type > uint8_t(ValueType::Float64)) throw Error(where + ": unknown association or type");
  f.association = Association(assoc);
  f.type = ValueType(type);
  f.components = int32_t(r.varint(1024, "array components"));
  if (f.components < 1 || f.name.empty()) throw Error(where + ": no name or no components");
  const uint8_t mode = r.u8();
  if (mode > uint8_t(FieldMode::BitsPerValue)) throw Error(where + ": unknown coding mode");
  f.coding.mode = FieldMode(mode);
  f.coding.target = r.finite("array target");
  return f;
}

SequenceHeader decodeHeader(const uint8_t* data, size_t size, uint16_t major) {
  // Fields a newer minor version appends after these are ignored.
  ByteReader r(data, size, "section HEAD");
  SequenceHeader h;
  h.major = major;
  EncoderOptions& o = h.options;
  if (major >= 4) {
    const uint16_t inHead = r.u16();
    if (inHead != major)
      throw Error("section HEAD does not match the format version " + std::to_string(major) +
                  " of the file header (file corrupted)");
  }
  h.numPoints = r.u64();
  h.numCells = r.u64();
  if (h.numPoints == 0 || h.numPoints > (1ull << 30) || h.numCells > (1ull << 32))
    throw Error("section HEAD: implausible point or cell count");
  const uint8_t rate = r.u8();
  if (rate > (major >= 6 ? 4 : 3)) throw Error("section HEAD: unknown rate mode");
  o.rateMode = RateMode(rate);
  o.bitsPerVertex = r.finite("bits per vertex");
  o.targetError = r.finite("target error");
  const uint8_t mode = r.u8();
  if (mode > 1) throw Error("section HEAD: unknown frame mode");
  o.frameMode = FrameMode(mode);
  const uint32_t keyframeInterval = r.u32();
  if (keyframeInterval < 1 || keyframeInterval > uint32_t(INT32_MAX))
    throw Error("section HEAD: keyframe interval " + std::to_string(keyframeInterval) + " out of range");
  o.keyframeInterval = int32_t(keyframeInterval);
  o.referenceBitsPerVertex = r.finite("reference bits per vertex");
  const uint8_t weights = r.u8();
  if (weights > 1) throw Error("section HEAD: unknown predictor weights");
  if (major < 4) {
    o.transform = format3TransformOptions(PredictorWeights(weights));
  } else {
    o.transform.weights = PredictorWeights(weights);
    o.transform.epsilonW = r.finite("predictor epsilon");
    o.transform.sigmaW = r.finite("predictor sigma");
    o.transform.maxStencilMass = r.finite("stencil mass cap");
    const uint8_t norm = r.u8();
    if (!(o.transform.epsilonW > 0) || !(o.transform.sigmaW > 0) || !(o.transform.maxStencilMass >= 1))
      throw Error("section HEAD: predictor options out of range (epsilon " + std::to_string(o.transform.epsilonW) +
                  ", sigma " + std::to_string(o.transform.sigmaW) + ", stencil mass cap " +
                  std::to_string(o.transform.maxStencilMass) + ")");
    if (norm > 2) throw Error("section HEAD: unknown detail normalization " + std::to_string(norm));
    o.transform.normalization = TransformOptions::Normalization(norm);
  }
  o.parametricBits = int32_t(r.u32());
  if ((o.parametricBits < 8 || o.parametricBits > 30) && !(major >= 6 && o.parametricBits == 0))
    throw Error("section HEAD: parametric bits out of range");
  const uint8_t ctx = r.u8();
  if (ctx > 2) throw Error("section HEAD: unknown context model");
  o.contexts = ContextModel(ctx);
  const uint32_t truncationPoints = r.u32();
  if (truncationPoints < 1 || truncationPoints > 64)
    throw Error("section HEAD: " + std::to_string(truncationPoints) + " truncation points (1..64)");
  o.truncationPoints = int32_t(truncationPoints);
  o.hierarchy.baseVerticesPerComponent = int32_t(r.u32());
  o.hierarchy.edgeLengthCapFactor = r.finite("hierarchy option");
  o.hierarchy.maxNormalTurn = r.finite("hierarchy option");
  o.hierarchy.minTriangleQuality = r.finite("hierarchy option");
  o.hierarchy.boundaryCornerAngle = r.finite("hierarchy option");
  for (int k = 0; k < 3; ++k) h.boundsMin[k] = r.finite("bounds");
  for (int k = 0; k < 3; ++k) h.boundsMax[k] = r.finite("bounds");
  h.diagonal = r.finite("diagonal");
  if (!(h.diagonal > 0)) throw Error("section HEAD: diagonal " + formatNumber(h.diagonal) + " is not positive");
  h.numBlocks = r.u32();
  if (h.numBlocks != 1)
    throw Error("section HEAD: " + std::to_string(h.numBlocks) +
                " spatial blocks; this reader decodes files with one block");
  const size_t numFields = size_t(r.varint(4096, "array count"));
  for (size_t k = 0; k < numFields; ++k) {
    FieldInfo f = decodeFieldInfo(r, k);
    for (const FieldInfo& g : h.fields)
      if (g.name == f.name && g.association == f.association)
        throw Error("section HEAD: array " + std::to_string(k) + " (" + quoteName(f.name) + "): listed twice");
    h.fields.push_back(std::move(f));
  }
  h.options.secondOrderPrediction = false;
  if (major >= 6) {
    const uint8_t second = r.u8();
    if (second > 1) throw Error("section HEAD: bad second-order predictor flag");
    h.options.secondOrderPrediction = second == 1;
  }
  h.options.groupSize = 0;
  if (major >= 7) {
    const uint16_t g = r.u16();
    if (g > 256) throw Error("section HEAD: group size " + std::to_string(g) + " out of range (0..256)");
    h.options.groupSize = g;
    const uint8_t precision = r.u8();
    if (precision > 1) throw Error("section HEAD: unknown point precision " + std::to_string(precision));
    h.options.float32Points = precision == 1;
  }
  h.options.transform.scaleExponent = 0.5;  // the square root before format 13
  if (major >= 13) {
    const double e = r.finite("detail scale exponent");
    if (!(e > 0 && e <= 1))
      throw Error("section HEAD: detail scale exponent " + formatNumber(e) + " out of range (0, 1]");
    h.options.transform.scaleExponent = e;
  }
  return h;
}

} // namespace awc
