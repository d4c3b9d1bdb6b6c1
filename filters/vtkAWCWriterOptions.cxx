// vtkAWCWriter's properties as the codec's options: rate, frames, arrays
// (ArrayCodings parsed here), a second file of vtkAWCWriter.
#include "vtkAWCWriter.h"

#include "awc/EncoderOptions.h"
#include "awc/Error.h"
#include "awc/FieldCoding.h"

#include <sstream>
#include <string>
#include <vector>

namespace {

// "NAME=CODING;NAME=CODING" -> per-array codings.
std::vector<awc::NamedFieldCoding> parseArrayCodings(const char* text) {
  std::vector<awc::NamedFieldCoding> out;
  std::stringstream s(text ? text : "");
  std::string entry;
  while (std::getline(s, entry, ';')) {
    entry.erase(0, entry.find_first_not_of(" \t"));
    entry.erase(entry.find_last_not_of(" \t") + 1);
    if (entry.empty()) {
      continue;
    }
    const size_t eq = entry.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw awc::Error("ArrayCodings: '" + entry + "' is not NAME=CODING");
    }
    awc::NamedFieldCoding n;
    n.name = entry.substr(0, eq);
    n.coding = awc::parseFieldCoding(entry.substr(eq + 1));
    out.push_back(n);
  }
  return out;
}

} // namespace

// The VTK layer's enums are the codec's values: they are copied by value.
static_assert(vtkAWCWriter::FIXED_BITS_PER_VERTEX == int(awc::RateMode::FixedBitsPerVertex) &&
                vtkAWCWriter::RELATIVE_RMSE == int(awc::RateMode::RelativeRmse) &&
                vtkAWCWriter::KG_ERROR == int(awc::RateMode::KGError) &&
                vtkAWCWriter::MAX_ERROR == int(awc::RateMode::MaxError) &&
                vtkAWCWriter::SEQUENCE_RMSE == int(awc::RateMode::SequenceRmse),
              "vtkAWCWriter::RateModes must match awc::RateMode");
static_assert(vtkAWCWriter::I_FRAMES_ONLY == int(awc::FrameMode::IOnly) &&
                vtkAWCWriter::P_FRAMES == int(awc::FrameMode::PFrames),
              "vtkAWCWriter::FrameModes must match awc::FrameMode");
static_assert(vtkAWCWriter::ARRAYS_LOSSLESS == int(awc::FieldMode::Lossless) &&
                vtkAWCWriter::ABSOLUTE_MAX == int(awc::FieldMode::AbsoluteMax) &&
                vtkAWCWriter::RELATIVE_MAX == int(awc::FieldMode::RelativeMax) &&
                vtkAWCWriter::RELATIVE_ARRAY_RMSE == int(awc::FieldMode::RelativeRmse) &&
                vtkAWCWriter::BITS_PER_VALUE == int(awc::FieldMode::BitsPerValue),
              "vtkAWCWriter::ArrayErrorModes must match awc::FieldMode");

awc::EncoderOptions vtkAWCWriter::CodecOptions() const {
  awc::EncoderOptions options;
  int mode = this->RateMode;
  if (mode == AUTOMATIC) {
    mode = this->BitsPerVertex > 0 ? FIXED_BITS_PER_VERTEX : RELATIVE_RMSE;
  }
  options.rateMode = awc::RateMode(mode);
  // 0 ("unset") at a fixed rate: 4, the rate before AUTOMATIC was the default.
  options.bitsPerVertex = mode == FIXED_BITS_PER_VERTEX && this->BitsPerVertex == 0 ? 4.0 : this->BitsPerVertex;
  options.targetError = this->TargetError;
  options.frameMode = awc::FrameMode(this->FrameMode);
  options.keyframeInterval = this->KeyframeInterval;
  options.referenceBitsPerVertex = this->ReferenceBitsPerVertex;
  options.transform.weights = this->Anisotropic ? awc::PredictorWeights::Anisotropic : awc::PredictorWeights::Isotropic;
  options.secondOrderPrediction = this->SecondOrderPrediction;
  options.groupSize = this->GroupSize;
  options.parametricBits = this->ParametricBits;
  options.transform.scaleExponent = this->DetailScaleExponent;
  options.blocks = this->SpatialBlocks;
  if (this->LosslessArrays) {
    options.arrays.mode = awc::FieldMode::Lossless;
  } else {
    options.arrays.mode = awc::FieldMode(this->ArrayErrorMode);
    options.arrays.target = this->ArrayErrorTarget;
    options.arrayCodings = parseArrayCodings(this->ArrayCodings);
  }
  return options;
}
