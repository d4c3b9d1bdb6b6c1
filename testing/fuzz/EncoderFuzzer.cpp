// libFuzzer target on the encoder's input: fuzz bytes -> a small mesh time
// series (EncoderInput.h: cells valid and invalid, coordinates huge, tiny,
// equal or not finite, times, options and arrays valid and invalid) ->
// awc::Encoder open / addFrame / startSegment / finish, segments on torn,
// remeshed or the same meshes (EncoderSegments.h).  The property:
//  - the encoder throws awc::Error with a message, and leaves no file; or
//  - the file decodes with awc::Decoder, with the segments started, each
//    frame's point and cell counts, cells, segment and diagonal those of
//    its input, and every frame keeps the encoder's promises (errors
//    relative to the first frame's diagonal, in every segment):
//    positions finite, within the rate mode's target
//    (MaxError: max vertex error / diagonal <= target; RelativeRmse and
//    KGError: the RMSE or KG error; FixedBitsPerVertex: the byte budget),
//    within the decoder's reported bounds at error-target budgets, the same
//    in random access (a fresh decoder, frames and cells in a shuffled
//    order, across segments) as in playback; lossless arrays bit-exact,
//    lossy ones within their coding's bound (its range restarting with
//    each segment, as the encoder's does).
// Calls the encoder must refuse -- startSegment() before a segment's first
// frame, a segment frame without every array, calls after finish() -- are
// refused with an awc::Error.
// Anything else -- another exception, a sanitizer report, a broken bound --
// aborts with a message that says what failed.
#include "EncoderChecks.h"
#include "EncoderInput.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"

#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <typeinfo>
#include <vector>

namespace fs = std::filesystem;
using namespace awc_fuzz;

namespace {

std::string gDir;

struct Segment {
  Mesh mesh;
  std::vector<double> first;  // open()'s parametric frame, or startSegment()'s first frame
  size_t firstFrame = 0;
  bool inheritAsked = false;
  double diagonal = 1;
};

struct Series {
  awc::EncoderOptions options;
  std::vector<Segment> segments;
  std::vector<size_t> segmentOf;  // per frame
  std::vector<awc::FieldInfo> fields;
  std::vector<double> times;
  std::vector<std::vector<double>> positions;
  std::vector<std::vector<awc::DataArray>> arrays;  // per frame, per field: the values in effect
  awc::EncoderStats stats;
};

std::string describe(const awc::EncoderOptions& o) {
  char b[256];
  std::snprintf(b, sizeof b, "rate mode %d, bpv %g, target %g, frame mode %d, keyframes %d, group %d, reference bpv %g",
                int(o.rateMode), o.bitsPerVertex, o.targetError, int(o.frameMode), o.keyframeInterval, o.groupSize,
                o.referenceBitsPerVertex);
  return b;
}

bool sameCells(const awc::PolygonCells& a, const awc::PolygonCells& b) {
  return a.offsets == b.offsets && a.connectivity == b.connectivity;
}

// The segment table, per segment and per frame, against what was encoded.
void verifySegments(awc::Decoder& d, const Series& q) {
  const size_t F = q.times.size(), S = q.segments.size();
  CHECK(d.numSegments() == int64_t(S), "%lld segments decoded, %zu encoded", (long long)d.numSegments(), S);
  CHECK(q.stats.segments.size() == S, "encoder stats: %zu segments, %zu started", q.stats.segments.size(), S);
  const Mesh& m0 = q.segments[0].mesh;
  CHECK(d.numPoints() == m0.numPoints && d.numCells() == m0.cells.numCells(), "point or cell count differs");
  CHECK(d.diagonal() == q.segments[0].diagonal, "diagonal %.17g, expected %.17g", d.diagonal(), q.segments[0].diagonal);
  for (size_t k = 0; k < S; ++k) {
    const Segment& g = q.segments[k];
    const size_t n = (k + 1 < S ? q.segments[k + 1].firstFrame : F) - g.firstFrame;
    const awc::SegmentInfo si = d.segment(int64_t(k));
    CHECK(si.firstFrame == int64_t(g.firstFrame) && si.numFrames == int64_t(n),
          "segment %zu: frames %lld + %lld decoded, %zu + %zu encoded", k, (long long)si.firstFrame,
          (long long)si.numFrames, g.firstFrame, n);
    CHECK(si.numPoints == g.mesh.numPoints && si.numCells == g.mesh.cells.numCells(),
          "segment %zu: %lld points, %lld cells decoded; %lld, %lld encoded", k, (long long)si.numPoints,
          (long long)si.numCells, (long long)g.mesh.numPoints, (long long)g.mesh.cells.numCells());
    CHECK(si.diagonal == g.diagonal, "segment %zu: diagonal %.17g, expected %.17g", k, si.diagonal, g.diagonal);
    const awc::EncodedSegmentStats& st = q.stats.segments[k];
    CHECK(st.firstFrame == int64_t(g.firstFrame) && st.numPoints == g.mesh.numPoints &&
              st.numCells == g.mesh.cells.numCells() && st.diagonal == g.diagonal,
          "encoder stats of segment %zu differ from its input", k);
    CHECK(g.inheritAsked || !st.inheritedParametricFrame,
          "segment %zu inherited its parametric frame, though startSegment() was told not to", k);
  }
  for (size_t f = 0; f < F; ++f) {
    const Segment& g = q.segments[q.segmentOf[f]];
    CHECK(d.segmentOf(int64_t(f)) == int64_t(q.segmentOf[f]), "frame %zu: in segment %lld, encoded in %zu", f,
          (long long)d.segmentOf(int64_t(f)), q.segmentOf[f]);
    CHECK(d.numPoints(int64_t(f)) == g.mesh.numPoints && d.numCells(int64_t(f)) == g.mesh.cells.numCells(),
          "frame %zu: %lld points, %lld cells decoded; %lld, %lld encoded", f, (long long)d.numPoints(int64_t(f)),
          (long long)d.numCells(int64_t(f)), (long long)g.mesh.numPoints, (long long)g.mesh.cells.numCells());
    CHECK(d.diagonal(int64_t(f)) == g.diagonal, "frame %zu: diagonal %.17g, expected %.17g", f,
          d.diagonal(int64_t(f)), g.diagonal);
    CHECK(sameCells(d.cells(int64_t(f)), g.mesh.cells), "frame %zu (segment %zu): decoded cells differ from the input",
          f, q.segmentOf[f]);
  }
  CHECK(sameCells(d.cells(), m0.cells), "decoded cells differ from the input cells");
}

void verify(const std::string& path, const Series& q, uint64_t seed) {
  const size_t F = q.times.size();
  const awc::EncoderOptions& o = q.options;
  const std::string opts = describe(o);
  awc::Decoder d;
  d.open(path);
  CHECK(d.numFrames() == int64_t(F), "%lld frames decoded, %zu encoded", (long long)d.numFrames(), F);
  CHECK(d.times() == q.times, "time values differ");
  verifySegments(d, q);
  CHECK(d.fields().size() == q.fields.size(), "field count differs");
  for (size_t k = 0; k < q.fields.size(); ++k) {
    const awc::FieldInfo& a = d.fields()[k];
    const awc::FieldInfo& b = q.fields[k];
    CHECK(a.name == b.name && a.association == b.association && a.type == b.type && a.components == b.components,
          "field %zu's declaration differs", k);
    CHECK(a.coding == awc::codingFor(o, b), "field '%s': coding %s, options say %s", b.name.c_str(),
          awc::formatFieldCoding(a.coding).c_str(), awc::formatFieldCoding(awc::codingFor(o, b)).c_str());
  }
  CHECK(q.stats.frames.size() == F, "encoder stats: %zu frames", q.stats.frames.size());

  // Playback at the full budget: the rate mode's promise, the reported
  // bound, the arrays.  Relative errors, bounds and budgets of every
  // segment use one unit, the file's first frame's diagonal (d.diagonal();
  // a segment's own diagonal(i) is informational).
  const double unit = q.segments[0].diagonal;
  std::vector<awc::DecodedFrame> full(F);
  std::vector<double> range(q.fields.size(), 0.0);
  double runSquared = 0, runVertices = 0;  // a whole-run target's account
  for (size_t f = 0; f < F; ++f) {
    const Segment& g = q.segments[q.segmentOf[f]];
    const int64_t V = g.mesh.numPoints;
    const double diag = unit;
    if (f == g.firstFrame) std::fill(range.begin(), range.end(), 0.0);  // the arrays start over
    awc::DecodedFrame& fr = full[f];
    d.frame(int64_t(f), awc::Budget{}, fr);
    const std::vector<double>& X = q.positions[f];
    CHECK(fr.positions.size() == X.size(), "frame %zu: %zu coordinates", f, fr.positions.size());
    CHECK(fr.segment == int64_t(q.segmentOf[f]), "frame %zu: decoded as segment %lld", f, (long long)fr.segment);
    for (double x : fr.positions) CHECK(std::isfinite(x), "frame %zu: a decoded coordinate is %g", f, x);
    CHECK(fr.time == q.times[f], "frame %zu: time differs", f);
    CHECK(!fr.drift, "frame %zu: drift at the full budget", f);
    const Measured e = measure(X.data(), fr.positions.data(), V);
    CHECK(within(e.maxError, fr.maxErrorBound * diag),
          "frame %zu (%c): max error %.17g / diagonal = %.17g above the reported bound %.17g (%s)", f,
          d.frameType(int64_t(f)), e.maxError, e.maxError / diag, fr.maxErrorBound, opts.c_str());
    CHECK(within(e.rmse, fr.rmseBound * diag), "frame %zu: RMSE %.17g / diagonal above the reported bound %.17g (%s)",
          f, e.rmse / diag, fr.rmseBound, opts.c_str());
    CHECK(within(e.maxError, q.stats.frames[f].maxError * diag),
          "frame %zu: max error %.17g / diagonal above the encoder's stats %.17g", f, e.maxError / diag,
          q.stats.frames[f].maxError);
    const double t = o.targetError;
    switch (o.rateMode) {
    case awc::RateMode::MaxError:
      CHECK(within(e.maxError, t * diag), "frame %zu (%c): max error / diagonal %.17g > target %.17g (%s)", f,
            d.frameType(int64_t(f)), e.maxError / diag, t, opts.c_str());
      break;
    case awc::RateMode::RelativeRmse:
      CHECK(within(e.rmse, t * diag), "frame %zu: RMSE / diagonal %.17g > target %.17g (%s)", f, e.rmse / diag, t,
            opts.c_str());
      break;
    case awc::RateMode::KGError: {
      const double spread = spreadOf(X.data(), V);
      if (spread > 0)
        CHECK(within(100.0 * e.rmse / spread, t), "frame %zu: KG error %.17g > target %.17g (%s)", f,
              100.0 * e.rmse / spread, t, opts.c_str());
      else
        CHECK(e.rmse == 0, "frame %zu: zero spread but RMSE %.17g (KG target %g)", f, e.rmse, t);
      break;
    }
    case awc::RateMode::SequenceRmse: {  // every prefix of the run that ends at an anchor within the target
      runSquared += double(V) * e.rmse * e.rmse;
      runVertices += double(V);
      const double runRmse = std::sqrt(runSquared / runVertices);
      // B-frames are coded after the anchor that follows them.
      if (d.frameType(int64_t(f)) != 'B')
        CHECK(within(runRmse, t * diag), "frames 0..%zu: whole-run RMSE / diagonal %.17g > target %.17g (%s)", f,
              runRmse / diag, t, opts.c_str());
      break;
    }
    case awc::RateMode::FixedBitsPerVertex: {
      // Spatial blocks: each block's stream holds at least one byte a frame.
      const double budget = std::max(1.0, std::floor(o.bitsPerVertex * double(V) / 8.0)) +
                            double(std::max<int64_t>(0, d.numBlocks() - 1));
      CHECK(double(q.stats.frames[f].geometryBytes) <= budget, "frame %zu: %u geometry bytes, budget %g", f,
            q.stats.frames[f].geometryBytes, budget);
      break;
    }
    }
    // Arrays.
    CHECK(fr.arrays.size() == q.fields.size() && fr.fieldReports.size() == q.fields.size(),
          "frame %zu: %zu arrays decoded", f, fr.arrays.size());
    for (size_t k = 0; k < q.fields.size(); ++k) {
      const awc::DataArray& orig = q.arrays[f][k];
      if (awc::isFloatingPoint(orig.type)) {
        const std::vector<double> x = awc_test::asDoubles(orig);
        // A blocked file's blocks each keep the range of their finite
        // share: at most the range of the finite values of the whole.
        if (allFinite(x)) range[k] = std::max(range[k], frameRange(x, orig.components));
        else if (d.numBlocks() > 1) range[k] = std::max(range[k], frameRange(finiteOnly(x, orig.components), 1));
      }
      checkArray(d.fields()[k], orig, fr.arrays[k], fr.fieldReports[k], range[k], f, d.numBlocks() > 1);
    }
  }

  // Error-target budgets: the reported bounds hold (the chain is read at the
  // reference cut, so there is no drift).
  const double maxTarget = o.rateMode == awc::RateMode::MaxError ? o.targetError : 1e-3;
  const awc::Budget maxBudget{awc::Budget::MaxError, maxTarget};
  std::vector<std::vector<double>> atMax(F);
  for (const awc::Budget& b : {maxBudget, awc::Budget{awc::Budget::RelativeRmse, 1e-3}}) {
    for (size_t f = 0; f < F; ++f) {
      const Segment& g = q.segments[q.segmentOf[f]];
      const double diag = unit;
      const awc::DecodedFrame fr = d.frame(int64_t(f), b);
      for (double x : fr.positions) CHECK(std::isfinite(x), "frame %zu at budget %d/%g: coordinate %g", f, int(b.kind), b.value, x);
      CHECK(!fr.drift, "frame %zu: drift at error budget %d/%g", f, int(b.kind), b.value);
      const Measured e = measure(q.positions[f].data(), fr.positions.data(), g.mesh.numPoints);
      CHECK(within(e.maxError, fr.maxErrorBound * diag),
            "frame %zu (%c) at budget %d/%g: max error / diagonal %.17g above the reported bound %.17g (%u bytes; %s)",
            f, d.frameType(int64_t(f)), int(b.kind), b.value, e.maxError / diag, fr.maxErrorBound, fr.bytesUsed,
            opts.c_str());
      CHECK(within(e.rmse, fr.rmseBound * diag),
            "frame %zu at budget %d/%g: RMSE / diagonal %.17g above the reported bound %.17g (%s)", f, int(b.kind),
            b.value, e.rmse / diag, fr.rmseBound, opts.c_str());
      if (b == maxBudget) atMax[f] = fr.positions;
    }
  }
  // A low bit budget: only that it decodes to finite positions.
  for (size_t f = 0; f < F; ++f) {
    const awc::DecodedFrame fr = d.frame(int64_t(f), awc::Budget{awc::Budget::BitsPerVertex, 1.0});
    for (double x : fr.positions) CHECK(std::isfinite(x), "frame %zu at 1 bpv: coordinate %g", f, x);
  }

  // Random access: a fresh decoder, the frames (and their cells) in a
  // shuffled order, gives playback's bytes, at the full budget and at an
  // error target.
  std::vector<size_t> order(F);
  for (size_t f = 0; f < F; ++f) order[f] = f;
  for (size_t f = F; f > 1; --f) {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(order[f - 1], order[size_t(seed >> 33) % f]);
  }
  awc::Decoder r;
  r.open(path);
  for (size_t f : order) {
    const Segment& g = q.segments[q.segmentOf[f]];
    const awc::DecodedFrame fr = r.frame(int64_t(f));
    CHECK(fr.positions == full[f].positions, "frame %zu (segment %zu): random access decodes other positions than playback",
          f, q.segmentOf[f]);
    CHECK(fr.segment == int64_t(q.segmentOf[f]), "frame %zu: random access decodes it as segment %lld", f,
          (long long)fr.segment);
    for (size_t k = 0; k < fr.arrays.size(); ++k)
      CHECK(fr.arrays[k] == full[f].arrays[k], "frame %zu: random access decodes array %zu differently", f, k);
    CHECK(sameCells(r.cells(int64_t(f)), g.mesh.cells), "frame %zu: random access decodes other cells", f);
    const awc::DecodedFrame fb = r.frame(int64_t(f), maxBudget);
    CHECK(fb.drift || fb.positions == atMax[f],
          "frame %zu (segment %zu) at max error %g: random access decodes other positions than playback", f,
          q.segmentOf[f], maxTarget);
  }
}

bool dirEmpty() { return fs::is_empty(gDir); }

void clearDir() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(gDir, ec)) fs::remove_all(e.path(), ec);
}

std::string listDir() {
  std::string s;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(gDir, ec)) s += " " + e.path().filename().string();
  return s;
}

// A call the encoder must refuse with a message (and stay usable after:
// these are refused before anything changes).
template <class Call>
void mustRefuse(Call call, const char* what) {
  bool refused = false;
  try {
    call();
  } catch (const awc::Error& x) {
    refused = x.what()[0] != 0;
  }
  CHECK(refused, "%s was not refused with a message", what);
}

void run(const Spec& s, uint64_t seed) {
  Series q;
  q.options = options(s);
  arrayCodings(s, q.options);
  {
    Segment g;
    g.mesh = mesh(s);
    g.first = g.mesh.points;
    applyCoords(s.coords, g.first);
    tame(g.first);
    g.diagonal = diagonalOf(g.first);
    q.segments.push_back(std::move(g));
  }
  for (size_t k = 0; k < s.arrays.size(); ++k) q.fields.push_back(arrayInfo(s, k));
  const std::vector<double> times = awc_fuzz::times(s);
  const std::string path = gDir + "/series.awc";
  bool done = false;
  {
    awc::Encoder e;
    try {
      {
        const Segment& g = q.segments[0];
        e.open(path, g.first.data(), g.mesh.numPoints, g.mesh.cells, q.options, q.fields);
        if (!s.segments.empty() && s.segments[0].flags & 8)  // before the first frame
          mustRefuse([&] { e.startSegment(g.first.data(), g.mesh.numPoints, g.mesh.cells); },
                     "startSegment() before the first frame");
      }
      std::vector<awc::DataArray> current(q.fields.size());
      for (size_t f = 0; f < s.frames.size(); ++f) {
        const SegmentSpec* gs = segmentAt(s, f);
        std::vector<double> pos;
        if (gs) {  // a new segment, from this frame on
          Segment g;
          g.mesh = segmentMesh(s, q.segments.back().mesh, *gs);
          pos = framePositions(s, g.mesh, f);
          g.first = segmentFirstFrame(s, g.mesh, *gs, pos);
          g.firstFrame = q.times.size();  // in the frames accepted
          g.inheritAsked = segmentInherits(*gs);
          g.diagonal = diagonalOf(g.first);
          e.startSegment(g.first.data(), g.mesh.numPoints, g.mesh.cells, g.inheritAsked);
          if (gs->flags & 8)
            mustRefuse([&] { e.startSegment(g.first.data(), g.mesh.numPoints, g.mesh.cells, g.inheritAsked); },
                       "a second startSegment() before the segment's first frame");
          q.segments.push_back(std::move(g));
        } else {
          pos = framePositions(s, q.segments.back().mesh, f);
        }
        const Mesh& m = q.segments.back().mesh;
        const std::vector<awc::DataArray> arrays = frameArrays(s, f, m, pos, gs && !(gs->flags & 4));
        // A refused frame is left out and the series goes on: the encoder is
        // as it was (or, after a failure while coding, refuses everything
        // from then on and leaves no file), so the file must hold exactly
        // the frames it accepted.
        try {
          e.addFrame(times[f], pos.data(), arrays);
        } catch (const awc::Error& x) {
          CHECK(x.what()[0] != 0, "awc::Error with an empty message");
          if (std::getenv("AWC_FUZZ_VERBOSE")) std::fprintf(stderr, "frame %zu refused: %s\n", f, x.what());
          continue;
        }
        // Accepted: every array is a declared one, given once; a segment's
        // first frame gives them all (sized to its mesh: the old values are
        // gone).
        std::vector<bool> given(q.fields.size(), false);
        for (const awc::DataArray& a : arrays)
          for (size_t k = 0; k < q.fields.size(); ++k)
            if (q.fields[k].name == a.name && q.fields[k].association == a.association) current[k] = a, given[k] = true;
        if (gs)
          for (size_t k = 0; k < q.fields.size(); ++k)
            CHECK(given[k], "frame %zu starts a segment without array '%s', and addFrame() accepted it", f,
                  q.fields[k].name.c_str());
        q.segmentOf.push_back(q.segments.size() - 1);
        q.times.push_back(times[f]);
        q.positions.push_back(std::move(pos));
        q.arrays.push_back(current);
      }
      q.stats = e.finish();
      done = true;
      if (s.misuse % 8 == 7) {  // calls after finish() are refused
        bool refused = false;
        try {
          e.addFrame(times.back() + 1, q.positions.back().data());
        } catch (const awc::Error& x) {
          refused = x.what()[0] != 0;
        }
        CHECK(refused, "addFrame() after finish() was not refused with a message");
        refused = false;
        try {
          e.finish();
        } catch (const awc::Error& x) {
          refused = x.what()[0] != 0;
        }
        CHECK(refused, "a second finish() was not refused with a message");
        const Segment& g = q.segments.back();
        mustRefuse([&] { e.startSegment(g.first.data(), g.mesh.numPoints, g.mesh.cells); },
                   "startSegment() after finish()");
      }
    } catch (const awc::Error& x) {
      CHECK(x.what()[0] != 0, "awc::Error with an empty message");
      CHECK(!done, "an awc::Error after finish(): %s", x.what());
      if (std::getenv("AWC_FUZZ_VERBOSE")) std::fprintf(stderr, "refused: %s\n", x.what());
    } catch (const std::exception& x) {
      fail("the encoder threw %s (not awc::Error): %s", typeid(x).name(), x.what());
    } catch (...) {
      fail("the encoder threw something that is not a std::exception");
    }
  }
  if (!done) {
    CHECK(dirEmpty(), "a refused series left files behind:%s", listDir().c_str());
    return;
  }
  CHECK(fs::exists(path), "finish() succeeded but left no file (directory:%s)", listDir().c_str());
  try {
    verify(path, q, seed);
  } catch (const awc::Error& x) {
    fail("the decoder refuses the file the encoder wrote (%s, %lld points, %lld cells, %zu frames, %zu segments): %s",
         describe(q.options).c_str(), (long long)q.segments[0].mesh.numPoints,
         (long long)q.segments[0].mesh.cells.numCells(), q.times.size(), q.segments.size(), x.what());
  } catch (const std::exception& x) {
    fail("decoding threw %s (not awc::Error): %s", typeid(x).name(), x.what());
  }
  if (std::getenv("AWC_FUZZ_VERBOSE")) {
    std::fprintf(stderr, "verified: %zu frames, %zu segments, %llu bytes\n", q.times.size(), q.segments.size(),
                 (unsigned long long)q.stats.fileBytes);
    for (const awc::EncodedSegmentStats& g : q.stats.segments)
      std::fprintf(stderr, "  segment from frame %lld: %lld points, %lld cells, %llu static bytes%s%s\n",
                   (long long)g.firstFrame, (long long)g.numPoints, (long long)g.numCells,
                   (unsigned long long)g.staticBytes, g.inheritedParametricFrame ? ", inherited frame" : "",
                   g.editedCells ? ", edited cells" : "");
  }
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // One thread, and idle OpenMP threads asleep: the decoder's
  // `num_threads(2) if (...)` leaves a 2-thread request behind in LLVM's
  // libomp even when the region runs serially, and a spinning second
  // thread halves the executions per second.
  setenv("OMP_WAIT_POLICY", "passive", 0);
  setenv("KMP_BLOCKTIME", "0", 0);
  omp_set_num_threads(1);
  char tmpl[] = "/tmp/awc-encoder-fuzz-XXXXXX";
  const char* dir = ::mkdtemp(tmpl);
  if (!dir) fail("cannot create a temporary directory");
  gDir = dir;
  // The directory goes when the process ends normally.
  std::atexit([] {
    std::error_code ec;
    fs::remove_all(gDir, ec);
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Spec s = parse(data, size);
  uint64_t seed = 1469598103934665603ull;  // FNV-1a of the input: the random-access order
  for (size_t i = 0; i < size; ++i) seed = (seed ^ data[i]) * 1099511628211ull;
  run(s, seed);
  clearDir();
  return 0;
}
