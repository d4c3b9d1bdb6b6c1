// What the format-4 value checksums cost a reader: decode time per frame of
// a 16,384-vertex cloth (generated, 4 bits per vertex, P-frames) next to
// the time of hashing one frame's coefficients.  Prints numbers; asserts
// nothing (docs/DESIGN.md, "Container", quotes them).
//   build/testing/benchmarks/awc_integrity_benchmark [frames]
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "container/ValueChecksum.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 40;
  const auto s = awc_test::wavingCloth(128, 128, frames);
  awc_test::TempDir dir;
  const std::string path = dir.file("cloth.awc");
  awc::Encoder e;
  e.open(path, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells);
  for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data());
  e.finish();

  using Clock = std::chrono::steady_clock;
  awc::Decoder d;
  d.open(path);
  awc::DecodedFrame out;
  d.frame(0, {}, out);  // static part
  const auto t0 = Clock::now();
  for (int64_t i = 0; i < d.numFrames(); ++i) d.frame(i, {}, out);
  const double decodeMs = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / double(frames);

  // A frame's coefficient vector is 3 x V values plus a few for base motion.
  std::vector<double> v(3 * size_t(s.mesh.numPoints()));
  for (size_t i = 0; i < v.size(); ++i) v[i] = 1e-3 * double(i);
  const int reps = 2000;
  uint32_t sink = 0;
  const auto t1 = Clock::now();
  for (int r = 0; r < reps; ++r) {
    v[size_t(r) % v.size()] += 1.0;
    sink ^= awc::valueChecksum(v.data(), v.size());
  }
  const double hashMs = std::chrono::duration<double, std::milli>(Clock::now() - t1).count() / reps;
  std::printf("vertices %lld, frames %d, decode %.3f ms/frame (full budget, checks on), "
              "checksum of one frame's coefficients %.4f ms (%.1f %% of the decode) [%u]\n",
              static_cast<long long>(s.mesh.numPoints()), frames, decodeMs, hashMs, 100.0 * hashMs / decodeMs, sink & 1u);
  return 0;
}
