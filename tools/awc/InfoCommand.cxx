// awc info: what an .awc file holds, from its header and frame index.
//
// Unlike encode and decode this reads the file through awc::Decoder
// directly: the per-frame table (types, stored and reference rates) is
// codec metadata that vtkAWCReader has no reason to expose per frame.
#include "Cli.h"

#include "awc/Decoder.h"
#include "awc/Error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace awc_cli {

const char* const kInfoHelp =
  "usage: awc info IN.awc [options]\n"
  "\n"
  "Prints the point, cell and frame counts (per segment where the mesh\n"
  "changes: first frame, frames, points, cells, diagonal, static bytes), the\n"
  "time values, the encoder\n"
  "options, the overall rate and compression ratio (against float32 xyz per\n"
  "vertex per frame), the arrays (coding, bytes and bits per value over all\n"
  "frames, frames stored lossy / lossless / unchanged, the largest guaranteed\n"
  "max error of any frame and the largest measured one, absolute), where the\n"
  "file's bytes go (the static part with its cells, parametric frame and\n"
  "hierarchy record, the index, the geometry streams, the arrays), and a table\n"
  "with one row per frame: time, type (I/P/B), stored and reference geometry\n"
  "bits per vertex.  Reads the header, the index and the static parts' length\n"
  "prefixes; decodes nothing unless --bounds.\n"
  "\n"
  "  --json        the same as one JSON object on standard output\n"
  "  --bounds      also decode every frame at full budget and list the error\n"
  "                bounds the encoder recorded (relative RMSE and max error,\n"
  "                fractions of the diagonal; KG error, percent)\n"
  "  --no-frames   leave out the per-frame table\n"
  "  -h, --help    this text\n";

namespace {

// Points two or more spatial blocks hold.
int64_t seamPoints(const awc::Decoder& d) {
  if (d.numBlocks() < 2) return 0;
  std::vector<uint8_t> held(size_t(d.numPoints()), 0);
  int64_t seams = 0;
  for (int64_t k = 0; k < d.numBlocks(); ++k)
    for (int64_t v : d.blockPointIds(k)) seams += ++held[size_t(v)] == 2;
  return seams;
}

const char* rateText(const awc::EncoderOptions& o, char* buffer, size_t size) {
  switch (o.rateMode) {
  case awc::RateMode::FixedBitsPerVertex: std::snprintf(buffer, size, "%g bits per vertex", o.bitsPerVertex); break;
  case awc::RateMode::RelativeRmse: std::snprintf(buffer, size, "relative RMSE <= %g", o.targetError); break;
  case awc::RateMode::KGError: std::snprintf(buffer, size, "KG error <= %g %%", o.targetError); break;
  case awc::RateMode::MaxError: std::snprintf(buffer, size, "relative max error <= %g", o.targetError); break;
  case awc::RateMode::SequenceRmse: std::snprintf(buffer, size, "whole-run relative RMSE <= %g", o.targetError); break;
  }
  return buffer;
}

const char* typeName(awc::ValueType t) {
  static const char* const names[] = {"Int8",   "UInt8",  "Int16",  "UInt16",  "Int32",
                                      "UInt32", "Int64",  "UInt64", "Float32", "Float64"};
  return unsigned(t) < 10 ? names[unsigned(t)] : "?";
}

// One array over the whole file, from the index alone.
struct ArraySummary {
  awc::FieldInfo info;
  uint64_t bytes = 0;
  double bitsPerValue = 0;
  int64_t lossy = 0, lossless = 0, unchanged = 0;
  double maxBound = 0, maxError = 0;
};

std::vector<ArraySummary> summarizeArrays(const awc::Decoder& d) {
  std::vector<ArraySummary> out;
  for (size_t k = 0; k < d.fields().size(); ++k) {
    ArraySummary a;
    a.info = d.fields()[k];
    for (int64_t i = 0; i < d.numFrames(); ++i) {
      const awc::FieldReport r = d.storedField(i, k);
      a.bytes += r.bytesStored;
      (r.kind == 'U' ? a.unchanged : r.kind == 'L' ? a.lossless : a.lossy) += 1;
      if (r.kind != 'U') {
        a.maxBound = std::max(a.maxBound, r.maxErrorBound);
        a.maxError = std::max(a.maxError, r.maxError);
      }
    }
    double tuples = 0;  // over all frames: a segment has its own counts
    for (int64_t i = 0; i < d.numFrames(); ++i)
      tuples += double(a.info.association == awc::Association::Point ? d.numPoints(i) : d.numCells(i));
    a.bitsPerValue = 8.0 * double(a.bytes) / (tuples * a.info.components);
    out.push_back(a);
  }
  return out;
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      out += b;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// Every segment's information, read once (each reads its static part's
// length prefixes from the file).
std::vector<awc::SegmentInfo> segmentsOf(const awc::Decoder& d) {
  std::vector<awc::SegmentInfo> out;
  for (int64_t k = 0; k < d.numSegments(); ++k) out.push_back(d.segment(k));
  return out;
}

// The frames' geometry streams, from their stored rates.
uint64_t geometryStreamBytes(const awc::Decoder& d) {
  uint64_t bytes = 0;
  for (int64_t i = 0; i < d.numFrames(); ++i)
    bytes += uint64_t(std::llround(d.storedBitsPerVertex(i) * double(d.numPoints(i)) / 8.0));
  return bytes;
}

uint64_t arrayBytesOf(const std::vector<ArraySummary>& arrays) {
  uint64_t bytes = 0;
  for (const ArraySummary& a : arrays) bytes += a.bytes;
  return bytes;
}

// Where the file's bytes go: the static parts (with their parts, bits per
// vertex of the segments' points), the index, the geometry streams, the
// arrays, and the rest (file and section headers, checksums, seams).
void printLayout(const awc::Decoder& d, const std::vector<awc::SegmentInfo>& segments,
                 const std::vector<ArraySummary>& arrays) {
  uint64_t stat = 0, cells = 0, frame = 0, hierarchy = 0;
  double points = 0;
  for (const awc::SegmentInfo& g : segments) {
    stat += g.staticBytes, cells += g.connectivityBytes, frame += g.parametricGeometryBytes;
    hierarchy += g.hierarchyBytes, points += double(g.numPoints);
  }
  const uint64_t geometry = geometryStreamBytes(d), arrayBytes = arrayBytesOf(arrays);
  const uint64_t file = d.fileBytes(), index = d.indexBytes();
  const uint64_t known = stat + index + geometry + arrayBytes;
  auto share = [&](uint64_t b) { return 100.0 * double(b) / double(file); };
  auto bpv = [&](uint64_t b) { return 8.0 * double(b) / points; };
  std::printf("layout         static part %llu bytes (%.1f %%; %.1f bits per vertex", (unsigned long long)stat,
              share(stat), bpv(stat));
  if (cells + frame + hierarchy > 0)
    std::printf(": cells %.1f, parametric frame %.1f, hierarchy %.1f", bpv(cells), bpv(frame), bpv(hierarchy));
  std::printf("), index %llu (%.1f %%; %.1f bytes per frame), geometry streams %llu (%.1f %%), arrays %llu "
              "(%.1f %%), the rest %llu (headers, checksums%s)\n",
              (unsigned long long)index, share(index), double(index) / double(d.numFrames()),
              (unsigned long long)geometry, share(geometry), (unsigned long long)arrayBytes, share(arrayBytes),
              (unsigned long long)(file > known ? file - known : 0), d.numBlocks() > 1 ? ", seam records" : "");
}

void printJson(const awc::Decoder& d, const std::string& path) {
  const std::vector<ArraySummary> arrays = summarizeArrays(d);
  const uint64_t arrayBytes = arrayBytesOf(arrays), geometryBytes = geometryStreamBytes(d);
  std::printf("{\"file\": %s, \"bytes\": %llu, \"frames\": %lld, \"points\": %lld, \"cells\": %lld,\n",
              jsonString(path).c_str(), (unsigned long long)d.fileBytes(), (long long)d.numFrames(),
              (long long)d.numPoints(), (long long)d.numCells());
  std::string types;
  for (int64_t i = 0; i < d.numFrames(); ++i) types += d.frameType(i);
  std::printf(" \"geometryStreamBytes\": %llu, \"arrayBytes\": %llu, \"indexBytes\": %llu, \"format\": %u,"
              " \"blocks\": %lld, \"diagonal\": %.17g, \"groupSize\": %d, \"frameTypes\": \"%s\",\n \"segments\": [",
              (unsigned long long)geometryBytes, (unsigned long long)arrayBytes, (unsigned long long)d.indexBytes(),
              unsigned(d.formatVersion()), (long long)d.numBlocks(), d.diagonal(), d.options().groupSize, types.c_str());
  // points, cells and diagonal above are the first segment's.
  const std::vector<awc::SegmentInfo> segments = segmentsOf(d);
  for (size_t k = 0; k < segments.size(); ++k) {
    const awc::SegmentInfo& g = segments[k];
    std::printf("%s\n  {\"firstFrame\": %lld, \"frames\": %lld, \"points\": %lld, \"cells\": %lld, "
                "\"diagonal\": %.17g, \"staticBytes\": %llu, \"connectivityBytes\": %llu, "
                "\"parametricGeometryBytes\": %llu, \"hierarchyBytes\": %llu, \"inheritedParametricFrame\": %s, "
                "\"editedCells\": %s}",
                k ? "," : "", (long long)g.firstFrame, (long long)g.numFrames, (long long)g.numPoints,
                (long long)g.numCells, g.diagonal, (unsigned long long)g.staticBytes,
                (unsigned long long)g.connectivityBytes, (unsigned long long)g.parametricGeometryBytes,
                (unsigned long long)g.hierarchyBytes, g.inheritedParametricFrame ? "true" : "false",
                g.editedCells ? "true" : "false");
  }
  std::printf("\n ],\n \"arrays\": [");
  for (size_t k = 0; k < arrays.size(); ++k) {
    const ArraySummary& a = arrays[k];
    std::printf("%s\n  {\"name\": %s, \"association\": \"%s\", \"type\": \"%s\", \"components\": %d, "
                "\"coding\": %s, \"bytes\": %llu, \"bitsPerValue\": %.6g, \"lossyFrames\": %lld, "
                "\"losslessFrames\": %lld, \"unchangedFrames\": %lld, \"maxBound\": %.9g, \"maxError\": %.9g}",
                k ? "," : "", jsonString(a.info.name).c_str(),
                a.info.association == awc::Association::Point ? "point" : "cell", typeName(a.info.type),
                a.info.components, jsonString(awc::formatFieldCoding(a.info.coding)).c_str(),
                (unsigned long long)a.bytes, a.bitsPerValue, (long long)a.lossy, (long long)a.lossless,
                (long long)a.unchanged, a.maxBound, a.maxError);
  }
  std::printf("\n ]}\n");
}

} // namespace

int infoCommand(const std::vector<std::string>& args) {
  std::vector<std::string> positional;
  bool bounds = false, frames = true, json = false;
  for (const std::string& a : args) {
    if (a == "-h" || a == "--help") {
      std::fputs(kInfoHelp, stdout);
      return kOk;
    } else if (a == "--bounds") {
      bounds = true;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--no-frames") {
      frames = false;
    } else if (!a.empty() && a[0] == '-') {
      return usageError("info", "unknown option " + a);
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 1) {
    return usageError("info", "needs IN.awc");
  }

  try {
    awc::Decoder d;
    d.open(positional[0]);
    if (json) {
      printJson(d, positional[0]);
      return kOk;
    }
    const int64_t n = d.numFrames(), V = d.numPoints();
    const std::vector<double>& t = d.times();
    int64_t iFrames = 0, bFrames = 0;
    for (int64_t i = 0; i < n; ++i) {
      iFrames += d.frameType(i) == 'I';
      bFrames += d.frameType(i) == 'B';
    }
    const awc::EncoderOptions& o = d.options();
    char rate[128];
    std::printf("file           %s (%llu bytes)\n", positional[0].c_str(), (unsigned long long)d.fileBytes());
    std::printf("frames         %lld (t = %s .. %s), %lld I + %lld P + %lld B\n", (long long)n,
                awc::formatNumber(t.front()).c_str(), awc::formatNumber(t.back()).c_str(),
                (long long)iFrames, (long long)(n - iFrames - bFrames), (long long)bFrames);
    double vertexFrames = 0;
    for (int64_t i = 0; i < n; ++i) {
      vertexFrames += double(d.numPoints(i));
    }
    const std::vector<awc::SegmentInfo> segments = segmentsOf(d);
    if (segments.size() == 1) {
      std::printf("points         %lld\ncells          %lld\n", (long long)V, (long long)d.numCells());
      if (d.numBlocks() > 1)
        std::printf("blocks         %lld spatial blocks, %lld seam points stored exactly\n",
                    (long long)d.numBlocks(), (long long)seamPoints(d));
      std::printf("diagonal       %g (of the first frame's bounding box)\n", d.diagonal());
    } else {
      // One line per stretch of frames on one mesh (docs/FORMAT.md, "Segments").
      std::printf("segments       %lld (the mesh changes; each has its own static part)\n", (long long)d.numSegments());
      std::printf("  %7s %7s %10s %10s %12s %12s\n", "first", "frames", "points", "cells", "diagonal", "static bytes");
      for (const awc::SegmentInfo& g : segments) {
        std::printf("  %7lld %7lld %10lld %10lld %12g %12llu\n", (long long)g.firstFrame, (long long)g.numFrames,
                    (long long)g.numPoints, (long long)g.numCells, g.diagonal, (unsigned long long)g.staticBytes);
      }
    }
    std::printf("rate           %s\n", rateText(o, rate, sizeof rate));
    if (o.frameMode == awc::FrameMode::IOnly) {
      std::printf("frames mode    I-frames only\n");
    } else {
      std::printf("frames mode    P-frames, keyframe interval %d, %s, reference %s\n", o.keyframeInterval,
                  o.groupSize >= 2 ? ("groups of " + std::to_string(o.groupSize) + " (B-frames)").c_str() : "I/P chain",
                  o.referenceBitsPerVertex > 0 ? (std::to_string(o.referenceBitsPerVertex) + " bits per vertex").c_str()
                                               : "full stored frame");
    }
    std::printf("predictor      %s, parametric bits %s, detail scale (area ratio)^%g\n",
                o.transform.weights == awc::PredictorWeights::Anisotropic ? "anisotropic" : "isotropic",
                o.parametricBits ? std::to_string(o.parametricBits).c_str() : "automatic (per segment, 10-20)",
                o.transform.scaleExponent);
    const std::vector<ArraySummary> arrays = summarizeArrays(d);
    std::printf("arrays         %zu\n", arrays.size());
    if (!arrays.empty()) {
      std::printf("  %-20s %-5s %-9s %4s %-16s %12s %9s %13s %11s %11s\n", "name", "assoc", "type", "comp", "coding",
                  "bytes", "bits/val", "lossy/exact/=", "max bound", "max error");
    }
    for (const ArraySummary& a : arrays) {
      char counts[48];
      std::snprintf(counts, sizeof counts, "%lld/%lld/%lld", (long long)a.lossy, (long long)a.lossless,
                    (long long)a.unchanged);
      std::printf("  %-20s %-5s %-9s %4d %-16s %12llu %9.3f %13s %11.4g %11.4g\n", a.info.name.c_str(),
                  a.info.association == awc::Association::Point ? "point" : "cell", typeName(a.info.type),
                  a.info.components, awc::formatFieldCoding(a.info.coding).c_str(), (unsigned long long)a.bytes,
                  a.bitsPerValue, counts, a.maxBound, a.maxError);
    }
    const double raw = 12.0 * vertexFrames;
    std::printf("overall        %.3f bits per vertex per frame (whole file); float32 xyz: %.0f bytes, ratio %.1f:1\n",
                8.0 * double(d.fileBytes()) / vertexFrames, raw, raw / double(d.fileBytes()));
    printLayout(d, segments, arrays);
    if (!frames) {
      return kOk;
    }
    const bool segmented = d.numSegments() > 1;
    std::printf("\n%6s %14s %4s %11s %14s%s", "frame", "time", "type", "stored bpv", "reference bpv",
                segmented ? " segment" : "");
    if (bounds) {
      std::printf(" %12s %12s %10s %7s", "rmse bound", "max bound", "KG %", "arrays");
    }
    std::printf("\n");
    awc::DecodedFrame f;
    for (int64_t i = 0; i < n; ++i) {
      // Times as every message shows them (awc::formatNumber: exact, shortest).
      std::printf("%6lld %14s %4c %11.3f %14.3f", (long long)i, awc::formatNumber(t[size_t(i)]).c_str(), d.frameType(i),
                  d.storedBitsPerVertex(i), d.referenceBitsPerVertex(i));
      if (segmented) {
        std::printf(" %7lld", (long long)d.segmentOf(i));
      }
      if (bounds) {
        d.frame(i, awc::Budget{}, f);
        std::printf(" %12.4e %12.4e %10.4f %7zu", f.rmseBound, f.maxErrorBound, f.kgBound, f.arrays.size());
      }
      std::printf("\n");
    }
  } catch (const awc::Error& e) {
    std::fprintf(stderr, "awc: error: %s\n", e.what());
    return kFailed;
  }
  return kOk;
}

} // namespace awc_cli
