// FieldEncoder / FieldDecoder: one point or cell array across the frames of
// a series.  Each frame's values become one entry: unchanged, lossless
// (byte-shuffled zstd), hierarchical (point arrays under a max-error bound:
// closed-loop prediction on the geometry's hierarchy, residuals quantized
// within the bound, the integers bit-plane coded), a wavelet stream (point
// arrays under an RMSE or rate target: FieldTransform, then the embedded
// bit-plane coder) -- both I or P against the previous reconstruction --
// or quantized residuals (cell arrays: closed-loop uniform quantization
// against the previous cell or the previous frame, then IntegerCoder).
//
// The encoder holds a FieldDecoder of its own and feeds it every entry it
// writes, so its references are exactly what a reader reconstructs; every
// lossy entry is verified against the original values after the cast to
// the array's type, and an entry that cannot meet its bound (or holds a
// non-finite value) is stored losslessly instead.
#pragma once

#include "parallel/WorkShelf.h"
#include "transform/FieldTransform.h"
#include "awc/DataArray.h"
#include "awc/FieldCoding.h"

#include <cstdint>
#include <string>
#include <vector>

namespace awc {

struct FieldEntry {
  enum Kind : uint8_t {
    Unchanged = 0,  // the previous frame's values
    Lossless = 1,
    WaveletIntra = 2,
    WaveletPredicted = 3,  // residual to the previous frame's coefficients
    QuantizedIntra = 4,    // residual to the previous cell of this frame
    QuantizedPredicted = 5,  // residual to the previous frame's value
    // Point arrays, max-error bounds: closed-loop prediction on the
    // hierarchy, residuals quantized, the integers bit-plane coded.
    HierarchicalIntra = 6,
    HierarchicalPredicted = 7,  // ... plus the previous frame's detail
  };
  Kind kind = Unchanged;
  uint32_t size = 0;  // bytes in the frame payload
  uint32_t crc = 0;   // CRC-32 of those bytes
  double scale = 0;   // wavelet: the bit-plane coder's max|c|; quantized and hierarchical: the step
  uint64_t maxQ = 0;  // hierarchical: the largest |quantized residual| (the bit-plane coder's scale)
  uint8_t weight = 16;  // hierarchical P: the previous frame's details count weight / 16
  float range = 0;    // the run's range so far (the largest frame range up to this frame)
  float bound = 0;    // guaranteed max |error| (absolute; lossy kinds)
  float maxError = 0, rmse = 0;  // measured at the stored cut (rounded up)
  bool lossy() const { return kind >= WaveletIntra; }
  bool wavelet() const { return kind == WaveletIntra || kind == WaveletPredicted; }
  bool hierarchical() const { return kind == HierarchicalIntra || kind == HierarchicalPredicted; }
  bool embedded() const { return wavelet() || hierarchical(); }  // a stream any prefix of which decodes
  bool predicted() const {
    return kind == WaveletPredicted || kind == QuantizedPredicted || kind == HierarchicalPredicted;
  }
  bool pointKind() const { return wavelet() || hierarchical(); }
  // Decodes without an earlier frame: a random access starts here.
  bool startsChain() const { return kind != Unchanged && !predicted(); }
};

// Range of a frame's values: max - min of its widest component (finite
// values).  Relative targets refer to the largest range of any frame up to
// and including the one coded (stored per entry, so random access needs no
// history).
double fieldRange(const double* values, int64_t tuples, int components);

class FieldDecoder {
public:
  // One entry's buffers (lent by the owner's shelf): values, the entry's
  // doubles (a synthesis's output, a quantized entry's values); residuals,
  // a hierarchical entry's; ints, a quantized entry's.
  struct Work {
    std::vector<double> values, residuals;
    std::vector<int64_t> ints;
  };
  using Shelf = WorkShelf<Work>;

  FieldDecoder() = default;
  // shelf: where its entries borrow their buffers (must outlive it; nullptr:
  // buffers of their own per entry).
  FieldDecoder(const FieldInfo& info, const FieldTransform* transform, int64_t tuples, Shelf* shelf = nullptr);

  // Applies one frame's entry (`data`: its bytes, already checked against
  // its CRC).  cut: bytes of a wavelet stream to use (its size: all).
  void apply(const FieldEntry& e, const uint8_t* data, size_t cut, const std::string& where);
  // The same for an entry whose decoded values the caller already has
  // (the encoder's check of it: reconstructWavelet or
  // reconstructHierarchical of its whole stream, which apply() would
  // repeat): they become the state (the values stored in the array's
  // type, the coefficients swapped in).  coefficients: a wavelet entry's,
  // else nullptr.
  void applyDecoded(const FieldEntry& e, const std::vector<double>& values, std::vector<double>* coefficients,
                    const std::string& where);
  // No frame applied yet (the state before a series' first entry).
  void reset();

  bool ready() const { return ready_; }
  // The bytes its state holds (what a kept copy of it costs; the work
  // buffers of one entry's decoding are lent, not state).
  uint64_t memoryBytes() const { return bytes_.size() + 8 * coef_.size(); }
  size_t valueBytes() const { return bytes_.size(); }  // what copyValues writes
  // Becomes o's state (a kept copy, or one restored), reusing its own
  // buffers.
  void copyStateFrom(const FieldDecoder& o);
  // The state's values as doubles (floating arrays; exact: a decoded value
  // is already rounded to the array's type).  out is resized.
  void valuesInto(std::vector<double>& out) const;
  void output(DataArray& out) const;
  // out as output() would make it, without the values (bytes empty), and
  // the values written to `to` (tuples x components of the type).
  void describe(DataArray& out) const;
  void copyValues(void* to) const;
  const FieldReport& report() const { return report_; }

  // The wavelet reference of a P entry: the coefficients of the current state.
  const std::vector<double>& referenceCoefficients();

private:
  // out's name, association, type, components and tuples (not its bytes).
  void describeAs(DataArray& out) const;
  friend class FieldEncoder;
  void setFromBytes(const uint8_t* raw);
  const std::vector<double>& referenceCoefficients(Work& w);
  // This frame's decoded values (count_ doubles) become the state: checked,
  // and stored in the array's type.
  void adopt(const double* values, const std::string& where);
  // The coefficients no longer describe the state: their memory goes too.
  void dropCoefficients();
  // The report and readiness after entry e (cut bytes of it) was applied.
  void record(const FieldEntry& e, size_t cut, bool previousBelow, char kind);
  // What a reader reconstructs from the first `cut` bytes of an entry's
  // stream: the decoder's own step, and the encoder's check of a candidate
  // (so the two cannot differ).  Wavelet: coef holds the reference
  // coefficients when predicted and receives reference + decoded (in
  // place).  Hierarchical: coef receives the residuals.  out: the values
  // in the array's type.  previous: the state (bytes_ of the decoder
  // predicted from, in the array's type), nullptr for intra entries.
  void reconstructWavelet(const uint8_t* data, size_t cut, double scale, bool predicted, std::vector<double>& coef,
                          double* out) const;
  void reconstructHierarchical(const FieldEntry& e, const uint8_t* data, size_t cut, const uint8_t* previous,
                               std::vector<double>& coef, double* out) const;
  FieldInfo info_;
  const FieldTransform* transform_ = nullptr;
  int64_t tuples_ = 0;
  size_t count_ = 0;  // tuples x components
  bool ready_ = false;
  // The state is the values in the array's type and, after a wavelet
  // entry, their coefficients (the next predicted entry's reference).  A
  // double copy of the values would be the same numbers at twice the size
  // (at a million vertices 25 MB per 3-component array, per kept copy):
  // an entry's doubles live in buffers lent for the entry (shelf_).
  Shelf* shelf_ = nullptr;
  std::vector<uint8_t> bytes_;   // current values in the array's type
  std::vector<double> coef_;     // wavelet coefficients of bytes_ when coefValid_, else empty
  bool coefValid_ = false;
  FieldReport report_;
};

class FieldEncoder {
public:
  // One entry's buffers, lent by the encoder's shelf: the arrays of a frame
  // are coded side by side, each on one thread from start to end, so the
  // shelf holds about one per thread (at a million vertices 48 bytes a
  // value of the largest array each, where each array held its own).
  // x: the frame's values; c: their coefficients (or integers) to code;
  // trial, values: a candidate's coefficients and values as a reader
  // decodes them; q: quantized residuals; reference: the model's values,
  // the prediction's reference.
  struct Work {
    std::vector<double> x, c, trial, values, reference;
    std::vector<int64_t> q;
  };
  using Shelf = WorkShelf<Work>;

  FieldEncoder() = default;
  // The shelves lend its entries' buffers and its model's (they must
  // outlive it; nullptr: buffers of its own per entry).
  FieldEncoder(const FieldInfo& info, const FieldTransform* transform, int64_t tuples, Shelf* shelf = nullptr,
               FieldDecoder::Shelf* modelShelf = nullptr);

  // Codes one frame's array (nullptr: missing from the frame, unchanged).
  // intra: the geometry frame is an I-frame (lossy entries refer to nothing
  // earlier, so random access stays within a keyframe interval).
  FieldEntry encode(const DataArray* a, bool intra, std::vector<uint8_t>& out, const std::string& where);
  // An RMSE bound f x the coding's (a spatial block: the reader takes only
  // the values it owns, see BlockedEncoder.cpp).  Not stored: the entries
  // record what they measured.
  void setRmseFactor(double f) { rmseFactor_ = f; }
  const FieldReport& lastReport() const { return model_.report(); }

private:
  FieldEntry encodeWavelet(const double* x, double bound, bool predict, std::vector<uint8_t>& out);
  FieldEntry encodeQuantized(const double* x, double bound, bool predict, std::vector<uint8_t>& out);
  // A hierarchical entry and its stream (out, replaced), not yet checked:
  // verifyHierarchical decodes it as a reader would (into the work's values) and
  // sets its measured errors.
  FieldEntry encodeHierarchical(const double* x, double bound, bool predict, std::vector<uint8_t>& out);
  bool verifyHierarchical(FieldEntry& e, const std::vector<uint8_t>& stream, const double* x, double bound);
  FieldEntry encodeLossless(const DataArray& a, std::vector<uint8_t>& out);
  bool meets(const double* x, const double* y, double bound, double& maxErr, double& rmse) const;

  FieldInfo info_;
  const FieldTransform* transform_ = nullptr;
  int64_t tuples_ = 0;
  size_t count_ = 0;
  FieldDecoder model_;  // what a reader has after each entry
  Shelf* shelf_ = nullptr;
  Work* w_ = nullptr;   // the entry's loan, during encode()
  double rmseFactor_ = 1.0;
  std::vector<uint8_t> previous_;  // the last frame's original bytes
  size_t lastCut_ = 0;              // bytes of the last wavelet entry
  int lastStepExponent_[2] = {-41, -41};  // a bits-per-value quantized entry's step, intra and predicted
  double runningRange_ = 0;         // the largest frame range so far
};

} // namespace awc
