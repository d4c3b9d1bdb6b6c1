// Decoder start-up: what a reader pays before the first step of a file
// (section STAT parsed, cells, the codec's triangle mesh, the hierarchy
// record validated while its level rings are recorded, the parametric
// frame, the wavelet model) and what a later step costs, on any .awc file.
//
//   awc_startup_benchmark FILE.awc [--repeat N] [--fresh]
//
// Prints a Markdown table: each stage's median seconds over N runs (default
// 3) in this process, then the awc::Decoder's first and second frame (the
// way the reader gets them, every array decoded) and the peak resident
// memory of the process (either path; each frees its data before the next).
// The later runs reuse memory the earlier ones freed; --fresh first times
// the decoder's first frame once in the fresh process, as a reader's
// first step meets it (every buffer faulted in anew).  Meant for the
// million-vertex cloth (docs/BENCHMARKS.md, "Start-up at a million
// vertices", has the commands that make it).  Single segment files; the
// thread count follows AWC_NUM_THREADS like the reader's.
#include "BenchmarkSupport.h"

#include "awc/Decoder.h"
#include "awc/Error.h"
#include "container/AwcFile.h"
#include "container/StaticPart.h"
#include "mesh/LevelRings.h"
#include "parallel/WorkPool.h"
#include "sequence/SequenceModel.h"
#include "transform/ParametricGeometry.h"

#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using awc_bench::Clock;
using awc_bench::median;
using awc_bench::since;

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(stderr, "usage: awc_startup_benchmark FILE.awc [--repeat N] [--fresh]\n");
    return 2;
  }
  const std::string path = argv[1];
  int repeat = 3;
  bool fresh = false;
  for (int i = 2; i < argc; ++i) {
    if (i + 1 < argc && std::strcmp(argv[i], "--repeat") == 0) repeat = std::max(1, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--fresh") == 0) fresh = true;
  }
  try {
    const char* names[] = {"read STAT", "cells", "triangle mesh", "hierarchy + rings", "parametric frame",
                           "wavelet model", "decoder: first frame", "decoder: second frame"};
    std::vector<std::vector<double>> t(8);
    int64_t points = 0, cells = 0;
    double freshFirst = -1;
    if (fresh) {
      awc::Decoder d;
      d.open(path);
      const auto at = Clock::now();
      awc::DecodedFrame f;
      d.frame(0, awc::Budget{}, f);
      freshFirst = since(at);
    }
    for (int r = 0; r < repeat; ++r) {
      // The stages one by one, freed before the decoder runs.
      {
        auto at = Clock::now();
        awc::AwcFileReader file(path);
        if (file.segments().size() != 1) throw awc::Error(path + ": the benchmark reads single-segment files");
        const awc::SegmentRecord& seg = file.segments()[0];
        points = int64_t(seg.numPoints), cells = int64_t(seg.numCells);
        std::vector<uint8_t> bytes;
        file.readStaticPart(0, bytes);
        t[0].push_back(since(at));
        at = Clock::now();
        awc::StaticPart sp = awc::decodeStaticPart(bytes.data(), bytes.size(), points, cells, file.header().major, {});
        t[1].push_back(since(at));
        at = Clock::now();
        std::vector<double> zeros(3 * size_t(points), 0.0);
        awc::TriangleMesh mesh = awc::TriangleMesh::fromPolygons(zeros.data(), points, sp.cells, &sp.quadSplits);
        t[2].push_back(since(at));
        at = Clock::now();
        awc::LevelRings rings;
        awc::ProgressiveHierarchy h =
            awc::ProgressiveHierarchy::deserialize(sp.hierarchyRecord.data(), sp.hierarchyRecord.size(), mesh, &rings);
        t[3].push_back(since(at));
        at = Clock::now();
        const std::vector<double> pos = sp.quantizer.dequantize(
            awc::decodeParametricGeometry(sp.geometry.data(), sp.geometry.size(), h, rings, sp.quantizer.bits, sp.formatMajor));
        mesh.setPositions(pos.data());
        t[4].push_back(since(at));
        at = Clock::now();
        const awc::SequenceModel model = awc::makeSequenceModel(std::move(mesh), std::move(h), rings,
                                                                file.header().options.transform,
                                                                file.header().options.contexts);
        t[5].push_back(since(at));
      }

      awc::Decoder d;
      d.open(path);
      auto at = Clock::now();
      awc::DecodedFrame f;
      d.frame(0, awc::Budget{}, f);
      t[6].push_back(since(at));
      if (d.numFrames() > 1) {
        at = Clock::now();
        d.frame(1, awc::Budget{}, f);
        t[7].push_back(since(at));
      }
    }
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::printf("%s: %lld points, %lld cells, %d threads, median of %d runs\n\n", path.c_str(), (long long)points,
                (long long)cells, awc::WorkPool::shared().threads(), repeat);
    std::printf("| stage | s |\n|---|---|\n");
    if (freshFirst >= 0) std::printf("| decoder: first frame, fresh process | %.3f |\n", freshFirst);
    for (size_t k = 0; k < t.size(); ++k)
      if (!t[k].empty()) std::printf("| %s | %.3f |\n", names[k], median(t[k]));
    std::printf("\npeak resident memory: %.0f MB\n", double(usage.ru_maxrss) / 1024.0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "awc_startup_benchmark: %s\n", e.what());
    return 1;
  }
  return 0;
}
