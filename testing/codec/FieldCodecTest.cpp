// Point and cell arrays through Encoder and Decoder: the guaranteed bounds on
// every value of every frame, lossless arrays bit-exact, non-finite values
// kept, selective and budgeted decoding, random access, determinism.
#include "ArrayFixtures.h"
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <fstream>

using awc::Association;
using awc::DataArray;
using awc::Decoder;
using awc::EncoderOptions;
using awc::FieldMode;
using awc::ValueType;
using awc_test::Sequence;
using awc_test::asDoubles;
using awc_test::makeArray;
using awc_test::TempDir;

namespace {

// A bending, drifting cloth with the arrays a solver writes: a velocity
// that is exactly 0 in the first frame (at rest), a height (double), a
// per-cell stretch measure, an integer flag and a constant.
struct FieldSequence {
  Sequence s;
  std::vector<std::vector<DataArray>> arrays;  // per frame
  std::vector<awc::FieldInfo> fields;
};

FieldSequence fieldSequence(int nx = 24, int ny = 20, int frames = 12) {
  FieldSequence q;
  q.s = awc_test::wavingCloth(nx, ny, frames);
  const int64_t V = q.s.mesh.numPoints(), C = q.s.mesh.cells.numCells();
  for (int f = 0; f < frames; ++f) {
    const auto& p = q.s.frames[size_t(f)];
    std::vector<float> vel(3 * size_t(V), 0.0f);
    const size_t nv = size_t(V), nc = size_t(C);
    std::vector<double> height(nv);
    std::vector<int32_t> flag(nv);
    std::vector<float> constant(nv, 3.5f), stretch(nc);
    for (int64_t v = 0; v < V; ++v) {
      if (f > 0)
        for (int k = 0; k < 3; ++k)
          vel[3 * size_t(v) + size_t(k)] = float((p[3 * size_t(v) + size_t(k)] - q.s.frames[size_t(f) - 1][3 * size_t(v) + size_t(k)]) / 0.04);
      height[size_t(v)] = p[3 * size_t(v) + 2];
      flag[size_t(v)] = p[3 * size_t(v) + 2] > 0.05 ? 1 : 0;
    }
    for (int64_t c = 0; c < C; ++c) {
      const int64_t a = q.s.mesh.cells.connectivity[size_t(q.s.mesh.cells.offsets[size_t(c)])];
      stretch[size_t(c)] = float(1.0 + 0.1 * std::sin(3 * p[3 * size_t(a)] + 0.5 * f) * p[3 * size_t(a) + 1]);
    }
    q.arrays.push_back({makeArray("Velocity", Association::Point, ValueType::Float32, 3, vel),
                        makeArray("Height", Association::Point, ValueType::Float64, 1, height),
                        makeArray("Flag", Association::Point, ValueType::Int32, 1, flag),
                        makeArray("Constant", Association::Point, ValueType::Float32, 1, constant),
                        makeArray("Stretch", Association::Cell, ValueType::Float32, 1, stretch)});
  }
  for (const DataArray& a : q.arrays[0]) q.fields.push_back(awc::fieldInfoOf(a));
  return q;
}

awc::EncoderStats encode(const FieldSequence& q, const std::string& path, const EncoderOptions& o) {
  awc::Encoder e;
  e.open(path, q.s.frames[0].data(), q.s.mesh.numPoints(), q.s.mesh.cells, o, q.fields);
  for (size_t f = 0; f < q.s.frames.size(); ++f) e.addFrame(q.s.times[f], q.s.frames[f].data(), q.arrays[f]);
  return e.finish();
}

double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

double rmsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double se = 0;
  for (size_t i = 0; i < a.size(); ++i) se += (a[i] - b[i]) * (a[i] - b[i]);
  return a.empty() ? 0.0 : std::sqrt(se / double(a.size()));
}

double frameRange(const std::vector<double>& v, int k) {
  double r = 0;
  for (int a = 0; a < k; ++a) {
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = size_t(a); i < v.size(); i += size_t(k)) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
    r = std::max(r, hi - lo);
  }
  return r;
}

// The codec's reference for relative bounds: the largest frame range of the
// run up to each frame (frames with non-finite values are stored exactly
// and do not count).
std::vector<double> runningRange(const FieldSequence& q, size_t k) {
  std::vector<double> out;
  double r = 0;
  for (const auto& frame : q.arrays) {
    const std::vector<double> x = asDoubles(frame[k]);
    bool finite = true;
    for (double v : x) finite &= std::isfinite(v);
    if (finite) r = std::max(r, frameRange(x, frame[k].components));
    out.push_back(r);
  }
  return out;
}

} // namespace

TEST(FieldCodec, GuaranteedBoundsHoldOnEveryValueOfEveryFrame) {
  const FieldSequence q = fieldSequence();
  TempDir dir;
  for (FieldMode mode : {FieldMode::RelativeMax, FieldMode::AbsoluteMax}) {
    for (double target : {1e-2, 1e-4}) {
      for (awc::FrameMode frames : {awc::FrameMode::PFrames, awc::FrameMode::IOnly}) {
        EncoderOptions o;
        o.arrays = {mode, target};
        o.frameMode = frames;
        o.keyframeInterval = 5;
        encode(q, dir.file("b.awc"), o);
        Decoder d;
        d.open(dir.file("b.awc"));
        std::vector<std::vector<double>> ranges;
        for (size_t k = 0; k < q.fields.size(); ++k) ranges.push_back(runningRange(q, k));
        for (int64_t i = 0; i < d.numFrames(); ++i) {
          const auto fr = d.frame(i);
          ASSERT_EQ(fr.arrays.size(), q.fields.size());
          for (size_t k = 0; k < fr.arrays.size(); ++k) {
            const DataArray& original = q.arrays[size_t(i)][k];
            if (!awc::isFloatingPoint(original.type)) {
              EXPECT_TRUE(fr.arrays[k] == original) << original.name;  // integer: bit-exact
              continue;
            }
            const std::vector<double> x = asDoubles(original), y = asDoubles(fr.arrays[k]);
            const double bound = mode == FieldMode::AbsoluteMax ? target : target * ranges[k][size_t(i)];
            const double err = maxAbsDiff(x, y);
            EXPECT_LE(err, bound) << original.name << " frame " << i << " target " << target;
            // Max bounds on point arrays: closed-loop hierarchical entries
            // (the at-rest frame and the constant: exact, other coders).
            if (original.association == Association::Point && bound > 0 && original.name != "Constant")
              EXPECT_EQ(fr.fieldReports[k].kind, 'H') << original.name << " frame " << i;
            EXPECT_LE(err, fr.fieldReports[k].maxErrorBound) << original.name << " frame " << i;
            // The stored bound is the target rounded up to float32.
            EXPECT_LE(fr.fieldReports[k].maxErrorBound, bound * (1 + 2.5e-7)) << original.name;
          }
        }
      }
    }
  }
}

TEST(FieldCodec, TheErrorsAFileRecordsAreThoseOfWhatItDecodesTo) {
  // The encoder keeps one of two candidate entries (intra, predicted) and
  // takes the values its check decoded as its state instead of decoding the
  // kept entry again: the errors stored for each entry must be those of the
  // values a reader gets, frame after frame (a mix-up of candidates or a
  // stale state would show here or in a later frame).
  const FieldSequence q = fieldSequence();
  TempDir dir;
  for (FieldMode mode : {FieldMode::RelativeMax, FieldMode::RelativeRmse}) {
    EncoderOptions o;
    o.arrays = {mode, 1e-3};
    o.keyframeInterval = 6;
    encode(q, dir.file("e.awc"), o);
    Decoder d;
    d.open(dir.file("e.awc"));
    int lossy = 0;
    for (int64_t i = 0; i < d.numFrames(); ++i) {
      const auto fr = d.frame(i);
      for (size_t k = 0; k < fr.arrays.size(); ++k) {
        const awc::FieldReport& r = fr.fieldReports[k];
        if (r.kind != 'H' && r.kind != 'W') continue;
        ++lossy;
        const std::vector<double> x = asDoubles(q.arrays[size_t(i)][k]), y = asDoubles(fr.arrays[k]);
        const double maxErr = maxAbsDiff(x, y), rmse = rmsDiff(x, y);
        // Stored rounded up to bfloat16 (8 bits of mantissa).
        const std::string what = q.arrays[size_t(i)][k].name + " frame " + std::to_string(i);
        EXPECT_GE(r.maxError, maxErr) << what;
        EXPECT_LE(r.maxError, maxErr * (1 + 1.0 / 128) + 1e-300) << what;
        EXPECT_GE(r.rmse, std::min(rmse, r.maxError)) << what;
        EXPECT_LE(r.rmse, rmse * (1 + 1.0 / 128) + 1e-300) << what;
      }
    }
    EXPECT_GT(lossy, 10) << "the sequence should have lossy point entries";
  }
}

TEST(FieldCodec, ExactCasesCostAlmostNothing) {
  // The at-rest first frame (velocity 0) and a constant array have range 0:
  // their relative bound is 0, so they must come back exactly.
  const FieldSequence q = fieldSequence();
  TempDir dir;
  const auto stats = encode(q, dir.file("e.awc"), {});
  Decoder d;
  d.open(dir.file("e.awc"));
  const auto f0 = d.frame(0);
  EXPECT_TRUE(f0.arrays[0] == q.arrays[0][0]);  // Velocity at rest
  for (int64_t i = 0; i < d.numFrames(); ++i) EXPECT_TRUE(d.frame(i).arrays[3] == q.arrays[size_t(i)][3]);
  // The constant array: one lossless frame, then unchanged or empty P-frames.
  EXPECT_LT(stats.fields[3].bytes, 200u);
}

TEST(FieldCodec, TighterBoundsCostMoreAndErrFewer) {
  const FieldSequence q = fieldSequence();
  TempDir dir;
  uint64_t previousBytes = 0;
  double previousError = INFINITY;
  for (double target : {1e-2, 1e-3, 1e-4, 1e-5}) {
    EncoderOptions o;
    o.arrays = {FieldMode::RelativeMax, target};
    const auto stats = encode(q, dir.file("t.awc"), o);
    const auto& vel = stats.fields[0];
    EXPECT_GT(vel.bytes, previousBytes) << target;
    EXPECT_LT(vel.maxError, previousError) << target;
    EXPECT_EQ(vel.losslessFrames, 0) << "the at-rest frame is an empty stream, not a lossless copy";
    previousBytes = vel.bytes;
    previousError = vel.maxError;
  }
}

TEST(FieldCodec, RmseAndBitsPerValueModes) {
  const FieldSequence q = fieldSequence();
  TempDir dir;
  EncoderOptions o;
  o.arrays = {FieldMode::RelativeRmse, 1e-3};
  encode(q, dir.file("r.awc"), o);
  Decoder d;
  d.open(dir.file("r.awc"));
  const std::vector<double> range = runningRange(q, 0);
  for (int64_t i = 1; i < d.numFrames(); ++i) {
    const auto fr = d.frame(i);
    const std::vector<double> x = asDoubles(q.arrays[size_t(i)][0]), y = asDoubles(fr.arrays[0]);
    EXPECT_LE(rmsDiff(x, y), 1e-3 * range[size_t(i)]) << i;
    EXPECT_LE(maxAbsDiff(x, y), fr.fieldReports[0].maxErrorBound) << "the reported bound is the measured max";
    EXPECT_EQ(fr.fieldReports[0].kind, 'W') << "an RMSE target: a wavelet stream";
  }
  o.arrays = {FieldMode::BitsPerValue, 4};
  o.frameMode = awc::FrameMode::IOnly;
  const auto stats = encode(q, dir.file("b.awc"), o);
  const double values = double(q.s.mesh.numPoints()) * 3 * double(q.s.frames.size());
  EXPECT_LE(8.0 * double(stats.fields[0].bytes), 4.0 * values + 8.0 * double(q.s.frames.size()));
  EXPECT_GT(8.0 * double(stats.fields[0].bytes), 2.0 * values);
}

// A bits-per-value cell array takes, each frame, the finest power-of-two
// step whose stream fits the budget.  Its noise changes by orders of
// magnitude from frame to frame, so the step the encoder starts its search
// from (the last frame's) is far off: a search that stopped early would
// take a coarser step (fewer bits), one that overshot would not fit.
TEST(FieldCodec, BitsPerValueCellArraysTakeTheFinestStepThatFits) {
  FieldSequence q = fieldSequence(24, 20, 8);
  const size_t C = size_t(q.s.mesh.cells.numCells());
  const double amplitude[] = {1e-1, 1e-5, 1e-2, 1e-7, 1e-7, 1e-3, 1e-6, 1e-1};
  for (size_t f = 0; f < q.arrays.size(); ++f) {
    std::vector<float> v(C);
    uint32_t h = 12345u + uint32_t(f);
    for (size_t c = 0; c < C; ++c) {
      h = h * 1664525u + 1013904223u;
      v[c] = float(1.0 + std::sin(0.05 * double(c)) + amplitude[f] * (double(h >> 8) / double(1u << 24) - 0.5));
    }
    q.arrays[f] = {makeArray("Noise", Association::Cell, ValueType::Float32, 1, v)};
  }
  q.fields = {awc::fieldInfoOf(q.arrays[0][0])};
  TempDir dir;
  for (double bpv : {3.0, 6.0}) {
    EncoderOptions o;
    o.arrays = {FieldMode::BitsPerValue, bpv};
    encode(q, dir.file("n.awc"), o);
    Decoder d;
    d.open(dir.file("n.awc"));
    for (int64_t i = 0; i < d.numFrames(); ++i) {
      const auto fr = d.frame(i);
      const awc::FieldReport& r = fr.fieldReports[0];
      ASSERT_EQ(r.kind, 'Q') << i;
      const double bits = 8.0 * r.bytesStored / double(C);
      EXPECT_LE(bits, bpv) << "frame " << i << ": over the budget";
      // Half the step costs about one bit per value more and did not fit.
      EXPECT_GT(bits, bpv - 1.5) << "frame " << i << ": a coarser step than fits";
    }
  }
}

TEST(FieldCodec, LosslessArraysAndNonFiniteValuesStayBitExact) {
  FieldSequence q = fieldSequence(12, 10, 6);
  // A NaN and an infinity in a lossy array, in one frame.
  float* v = reinterpret_cast<float*>(q.arrays[3][0].bytes.data());
  v[7] = NAN;
  v[8] = INFINITY;
  TempDir dir;
  EncoderOptions o;
  o.arrayCodings.push_back({"Height", Association::Point, false, {FieldMode::Lossless, 0}});
  const auto stats = encode(q, dir.file("n.awc"), o);
  EXPECT_EQ(stats.fields[1].info.coding.mode, FieldMode::Lossless);
  EXPECT_EQ(stats.fields[2].info.coding.mode, FieldMode::Lossless);  // integer
  Decoder d;
  d.open(dir.file("n.awc"));
  const std::vector<double> range = runningRange(q, 0);
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const auto fr = d.frame(i);
    EXPECT_TRUE(fr.arrays[1] == q.arrays[size_t(i)][1]) << i;
    EXPECT_TRUE(fr.arrays[2] == q.arrays[size_t(i)][2]) << i;
    if (i == 3) {
      EXPECT_TRUE(fr.arrays[0] == q.arrays[3][0]) << "a frame with NaN/Inf is kept exactly";
      EXPECT_EQ(fr.fieldReports[0].kind, 'L');
    }
    // The frame after it is lossy again and within its bound.
    const std::vector<double> x = asDoubles(q.arrays[size_t(i)][0]), y = asDoubles(fr.arrays[0]);
    if (i != 3) EXPECT_LE(maxAbsDiff(x, y), 1e-3 * range[size_t(i)]) << i;
  }
}

TEST(FieldCodec, UnselectedArraysAreNeverRead) {
  const FieldSequence q = fieldSequence(12, 10, 4);
  TempDir dir;
  const auto stats = encode(q, dir.file("s.awc"), {});
  // Damage the bytes of Velocity in every frame (its CRC no longer matches).
  std::vector<uint8_t> bytes = awc_test::fileBytes(dir.file("s.awc"));
  ASSERT_GT(stats.fields[0].bytes, 0u);
  // Flip a byte inside frame 1's Velocity stream, the first bytes after
  // the geometry stream in the frame's payload.
  Decoder probe;
  probe.open(dir.file("s.awc"));
  const auto report = probe.storedField(1, 0);
  ASSERT_GT(report.bytesStored, 0u);
  // Find frame 1's FRAM section: the second "FRAM" tag in the file.
  size_t at = 0;
  for (int seen = 0; at + 4 < bytes.size(); ++at)
    if (std::memcmp(&bytes[at], "FRAM", 4) == 0 && ++seen == 2) break;
  const size_t geometryBytes = size_t(std::llround(probe.storedBitsPerVertex(1) * double(q.s.mesh.numPoints()) / 8.0));
  const size_t velocityStart = at + 12 + geometryBytes;
  bytes[velocityStart] ^= 0x5a;
  awc_test::writeFileBytes(dir.file("s.awc"), bytes);
  Decoder d;
  d.open(dir.file("s.awc"));
  std::vector<bool> selection(q.fields.size(), true);
  selection[0] = false;
  d.setFieldSelection(selection);
  const auto fr = d.frame(1);
  ASSERT_EQ(fr.arrays.size(), q.fields.size() - 1);
  EXPECT_EQ(fr.arrays[0].name, "Height");
  Decoder all;
  all.open(dir.file("s.awc"));
  try {
    all.frame(1);
    FAIL() << "a damaged Velocity stream must be reported";
  } catch (const awc::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'Velocity'"), std::string::npos) << m;
    EXPECT_NE(m.find("time step 1"), std::string::npos) << m;
  }
}

TEST(FieldCodec, LowerFieldBudgetDriftsAndSaysSo) {
  const FieldSequence q = fieldSequence();
  TempDir dir;
  EncoderOptions o;
  o.arrays = {FieldMode::RelativeMax, 1e-5};
  o.keyframeInterval = 6;
  encode(q, dir.file("l.awc"), o);
  Decoder d;
  d.open(dir.file("l.awc"));
  d.setFieldBudget(0, 2.0);
  const std::vector<double> range = runningRange(q, 0);
  double worst = 0;
  int drifting = 0;
  for (int64_t i = 1; i < d.numFrames(); ++i) {
    const auto fr = d.frame(i);
    EXPECT_TRUE(std::isinf(fr.fieldReports[0].maxErrorBound)) << i;
    // Only predicted entries drift (the encoder may code a frame of a chain
    // as an I entry where that is smaller; arrays are chained in time
    // order whatever the geometry's B-frames do); frame 1 refers to the
    // at-rest frame 0, whose stream is empty, never cut.
    EXPECT_TRUE(!fr.fieldReports[0].drift || (d.frameType(i) != 'I' && i != 1)) << i;
    drifting += fr.fieldReports[0].drift;
    EXPECT_LE(fr.fieldReports[0].bytesRead, size_t(2.0 * double(q.s.mesh.numPoints()) * 3 / 8));
    const std::vector<double> x = asDoubles(q.arrays[size_t(i)][0]), y = asDoubles(fr.arrays[0]);
    worst = std::max(worst, maxAbsDiff(x, y) / range[size_t(i)]);
    for (double v : y) ASSERT_TRUE(std::isfinite(v));
  }
  EXPECT_GT(drifting, 0);
  EXPECT_GT(worst, 1e-5);  // truncated: worse than the stored bound
  EXPECT_LT(worst, 0.5);   // but still the field
}

TEST(FieldCodec, RandomAccessEqualsPlaybackAndThreadsDoNotChangeBytes) {
  const FieldSequence q = fieldSequence();
  TempDir dir;
  EncoderOptions o;
  o.keyframeInterval = 4;
  encode(q, dir.file("a.awc"), o);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  encode(q, dir.file("one.awc"), o);
  omp_set_num_threads(threads);
  EXPECT_EQ(awc_test::fileBytes(dir.file("a.awc")), awc_test::fileBytes(dir.file("one.awc")));
  Decoder play, jump;
  play.open(dir.file("a.awc"));
  jump.open(dir.file("a.awc"));
  std::vector<awc::DecodedFrame> sequential;
  for (int64_t i = 0; i < play.numFrames(); ++i) sequential.push_back(play.frame(i));
  for (int64_t i : {9, 2, 11, 6, 7, 0, 5}) {
    const auto fr = jump.frame(i);
    for (size_t k = 0; k < fr.arrays.size(); ++k) EXPECT_TRUE(fr.arrays[k] == sequential[size_t(i)].arrays[k]) << i << " " << k;
  }
}

TEST(FieldCodec, BadArraysAreRefusedWithTheirNames) {
  const FieldSequence q = fieldSequence(8, 8, 3);
  TempDir dir;
  auto errorOf = [](auto fn) {
    try {
      fn();
    } catch (const awc::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  awc::Encoder e;
  e.open(dir.file("x.awc"), q.s.frames[0].data(), q.s.mesh.numPoints(), q.s.mesh.cells, {}, q.fields);
  std::vector<DataArray> missing = q.arrays[0];
  missing.pop_back();
  std::string m = errorOf([&] { e.addFrame(0, q.s.frames[0].data(), missing); });
  EXPECT_NE(m.find("'Stretch'"), std::string::npos) << m;
  EXPECT_NE(m.find("first frame"), std::string::npos) << m;
  e.addFrame(0, q.s.frames[0].data(), q.arrays[0]);
  DataArray extra = q.arrays[1][1];
  extra.name = "Pressure";
  m = errorOf([&] { e.addFrame(1, q.s.frames[1].data(), {extra}); });
  EXPECT_NE(m.find("'Pressure'"), std::string::npos) << m;
  EXPECT_NE(m.find("time step 1"), std::string::npos) << m;
  EncoderOptions bad;
  bad.arrays = {FieldMode::RelativeMax, -1};
  awc::Encoder e2;
  m = errorOf([&] { e2.open(dir.file("y.awc"), q.s.frames[0].data(), q.s.mesh.numPoints(), q.s.mesh.cells, bad, q.fields); });
  EXPECT_NE(m.find("positive"), std::string::npos) << m;
  EXPECT_NE(errorOf([] { awc::parseFieldCoding("rel-max:x"); }).find("not a number"), std::string::npos);
  EXPECT_EQ(awc::parseFieldCoding("abs-max:0.5").mode, FieldMode::AbsoluteMax);
  EXPECT_EQ(awc::formatFieldCoding(awc::parseFieldCoding("bpv:3")), "bpv:3");
}

TEST(FieldCodec, ValuesFarFromZeroStayLossyWithinTheBound) {
  // A temperature of 300 K varying by 1 K: float32's rounding of the values
  // (about 2e-5) is a visible share of a 1e-4 x range bound.
  FieldSequence q = fieldSequence(16, 12, 5);
  for (size_t f = 0; f < q.arrays.size(); ++f) {
    std::vector<float> t(size_t(q.s.mesh.numPoints()));
    for (size_t v = 0; v < t.size(); ++v)
      t[v] = float(300.0 + 0.5 * std::sin(3 * q.s.frames[f][3 * v] + 0.7 * double(f)) * q.s.frames[f][3 * v + 1]);
    q.arrays[f][1] = makeArray("Temperature", Association::Point, ValueType::Float32, 1, t);
  }
  q.fields[1] = awc::fieldInfoOf(q.arrays[0][1]);
  TempDir dir;
  for (double target : {1e-3, 1e-4}) {
    EncoderOptions o;
    o.arrays = {FieldMode::RelativeMax, target};
    const auto stats = encode(q, dir.file("t.awc"), o);
    EXPECT_EQ(stats.fields[1].losslessFrames, 0) << target;
    Decoder d;
    d.open(dir.file("t.awc"));
    const std::vector<double> range = runningRange(q, 1);
    for (int64_t i = 0; i < d.numFrames(); ++i) {
      const auto fr = d.frame(i);
      EXPECT_LE(maxAbsDiff(asDoubles(q.arrays[size_t(i)][1]), asDoubles(fr.arrays[1])), target * range[size_t(i)]) << i;
    }
  }
}
