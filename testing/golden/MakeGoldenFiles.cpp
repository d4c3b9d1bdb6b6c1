// Writes the golden .awc files of the current format version into a folder
// and prints their manifest lines (file, budget, checksum of the decoded
// output).  Run it only for a deliberate format change:
//
//   build/testing/golden/awc_make_golden testing/golden/v14.0 >> testing/golden/MANIFEST
//
// then commit the files beside the older versions' (docs/FORMAT.md,
// "Versioning").  Older golden files are never regenerated: they pin what
// the reader must keep decoding.
#include "GoldenChecksum.h"
#include "ArrayFixtures.h"
#include "SequenceFixtures.h"

#include "awc/Encoder.h"
#include "awc/Error.h"

#include <cmath>
#include <iostream>
#include <vector>

namespace {

using awc::Association;
using awc::DataArray;
using awc::EncoderOptions;
using awc::ValueType;
using awc_test::Sequence;
using awc_test::makeArray;

awc::EncoderStats encode(const std::string& path, const Sequence& s, const EncoderOptions& o,
                         const std::vector<std::vector<DataArray>>& arrays = {}) {
  std::vector<awc::FieldInfo> fields;
  if (!arrays.empty())
    for (const DataArray& a : arrays[0]) fields.push_back(awc::fieldInfoOf(a));
  awc::Encoder e;
  e.open(path, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o, fields);
  for (size_t f = 0; f < s.frames.size(); ++f)
    e.addFrame(s.times[f], s.frames[f].data(), arrays.empty() ? std::vector<DataArray>{} : arrays[f]);
  return e.finish();
}

// A cloth that bends, with what a solver writes: a velocity (zero at rest
// in frame 0), a height in double, a temperature and a speed under the other
// lossy codings, an integer flag and a per-cell stretch.
std::vector<std::vector<DataArray>> clothArrays(const Sequence& s) {
  std::vector<std::vector<DataArray>> out;
  const size_t V = size_t(s.mesh.numPoints()), C = size_t(s.mesh.cells.numCells());
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const auto& p = s.frames[f];
    std::vector<float> vel(3 * V, 0.0f), temp(V), speed(V), stretch(C);
    std::vector<double> height(V);
    std::vector<uint8_t> flag(V);
    for (size_t v = 0; v < V; ++v) {
      if (f > 0)
        for (size_t k = 0; k < 3; ++k) vel[3 * v + k] = float((p[3 * v + k] - s.frames[f - 1][3 * v + k]) / 0.04);
      height[v] = p[3 * v + 2];
      temp[v] = float(300.0 + 20.0 * std::sin(5 * p[3 * v] + 0.3 * double(f)) * p[3 * v + 1]);
      speed[v] = float(std::sqrt(vel[3 * v] * vel[3 * v] + vel[3 * v + 1] * vel[3 * v + 1] + vel[3 * v + 2] * vel[3 * v + 2]));
      flag[v] = p[3 * v + 2] > 0.02 ? 1 : 0;
    }
    for (size_t c = 0; c < C; ++c) {
      const size_t a = size_t(s.mesh.cells.connectivity[size_t(s.mesh.cells.offsets[c])]);
      stretch[c] = float(1.0 + 0.1 * std::sin(3 * p[3 * a] + 0.5 * double(f)) * p[3 * a + 1]);
    }
    out.push_back({makeArray("Velocity", Association::Point, ValueType::Float32, 3, vel),
                   makeArray("Height", Association::Point, ValueType::Float64, 1, height),
                   makeArray("Temperature", Association::Point, ValueType::Float32, 1, temp),
                   makeArray("Speed", Association::Point, ValueType::Float32, 1, speed),
                   makeArray("Flag", Association::Point, ValueType::UInt8, 1, flag),
                   makeArray("Stretch", Association::Cell, ValueType::Float32, 1, stretch)});
  }
  return out;
}

void line(const std::string& dir, const std::string& name, const std::string& budget) {
  const std::string path = dir + "/" + name;
  const std::string version = dir.substr(dir.find_last_of('/') + 1);
  std::cout << version << "/" << name << " " << budget << " "
            << awc_golden::hex(awc_golden::decodedChecksum(path, awc_golden::parseBudget(budget))) << "\n";
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: awc_make_golden DIR  (DIR named after the format version, e.g. v14.0)\n";
    return 2;
  }
  const std::string dir = argv[1];
  try {
    // I- and P-frames at a fixed rate, quads, an open boundary.
    {
      EncoderOptions o;
      o.bitsPerVertex = 6;
      o.keyframeInterval = 4;
      encode(dir + "/ip_fixed.awc", awc_test::wavingCloth(12, 10, 8), o);
      line(dir, "ip_fixed.awc", "full");
      line(dir, "ip_fixed.awc", "bpv:2");  // below the reference cut: drift
    }
    // A closed sphere in rigid motion under a per-frame RMSE target.
    {
      EncoderOptions o;
      o.rateMode = awc::RateMode::RelativeRmse;
      o.targetError = 1e-3;
      encode(dir + "/error_target.awc", awc_test::rigidlyMoving(awc_test::icosphere(2), 6), o);
      line(dir, "error_target.awc", "full");
      line(dir, "error_target.awc", "rmse:0.01");
    }
    // Point and cell arrays under every coding.
    {
      Sequence s = awc_test::wavingCloth(10, 8, 6);
      EncoderOptions o;
      o.arrayCodings = {{"Height", Association::Point, false, {awc::FieldMode::AbsoluteMax, 1e-4}},
                        {"Temperature", Association::Point, false, {awc::FieldMode::RelativeRmse, 1e-3}},
                        {"Speed", Association::Point, false, {awc::FieldMode::BitsPerValue, 6}}};
      encode(dir + "/arrays.awc", s, o, clothArrays(s));
      line(dir, "arrays.awc", "full");
      line(dir, "arrays.awc", "bpv:3");
    }
    // Several components (quads with a boundary, a closed sphere, triangles),
    // I-frames only, under a guaranteed max-error target.
    {
      Sequence s = awc_test::rigidlyMoving(awc_test::multiComponentMesh(), 5);
      EncoderOptions o;
      o.frameMode = awc::FrameMode::IOnly;
      o.rateMode = awc::RateMode::MaxError;
      o.targetError = 1e-3;
      // Format 11: in rigid motion every I-frame takes M_par's details.
      for (const auto& fs : encode(dir + "/multi_component.awc", s, o).frames)
        if (fs.parametricMask == 0)
          throw awc::Error("multi_component.awc: an I-frame does not predict from M_par's details");
      line(dir, "multi_component.awc", "full");
      line(dir, "multi_component.awc", "max:0.01");
    }
    // Format 5: a mesh that changes twice (segments), I/P at a fixed
    // rate, with a float and an integer point array sized to each mesh.
    {
      const awc_test::ChangingSequence s = awc_test::changingMesh();
      EncoderOptions o;
      o.bitsPerVertex = 5;
      o.keyframeInterval = 4;
      awc::Encoder e;
      const auto arraysAt = [&](size_t f) {
        const size_t V = size_t(s.pointsAt(f));
        std::vector<float> height(V);
        std::vector<int32_t> id(V);
        for (size_t v = 0; v < V; ++v) height[v] = float(s.frames[f][3 * v + 2]), id[v] = int32_t(v % 11 + f);
        return std::vector<DataArray>{makeArray("Height", Association::Point, ValueType::Float32, 1, height),
                                      makeArray("Id", Association::Point, ValueType::Int32, 1, id)};
      };
      const auto first = arraysAt(0);
      e.open(dir + "/segments.awc", s.frames[0].data(), s.pointsAt(0), s.meshAt(0).cells, o,
             {awc::fieldInfoOf(first[0]), awc::fieldInfoOf(first[1])});
      for (size_t f = 0; f < s.frames.size(); ++f) {
        if (f > 0 && s.meshOf[f] != s.meshOf[f - 1])
          e.startSegment(s.frames[f].data(), s.pointsAt(f), s.meshAt(f).cells);
        e.addFrame(s.times[f], s.frames[f].data(), arraysAt(f));
      }
      e.finish();
      line(dir, "segments.awc", "full");
      line(dir, "segments.awc", "bpv:2");
    }
    // Format 5: a cloth that tears (segments with edited cells and an
    // inherited parametric frame), I/P under an RMSE target.
    {
      const awc_test::ChangingSequence s = awc_test::tearingCloth();
      EncoderOptions o;
      o.rateMode = awc::RateMode::RelativeRmse;
      o.targetError = 1e-3;
      o.keyframeInterval = 3;
      awc::Encoder e;
      e.open(dir + "/tear.awc", s.frames[0].data(), s.pointsAt(0), s.meshAt(0).cells, o);
      for (size_t f = 0; f < s.frames.size(); ++f) {
        if (f > 0 && s.meshOf[f] != s.meshOf[f - 1])
          e.startSegment(s.frames[f].data(), s.pointsAt(f), s.meshAt(f).cells);
        e.addFrame(s.times[f], s.frames[f].data());
      }
      const awc::EncoderStats& st = e.finish();
      if (!st.segments.back().inheritedParametricFrame || !st.segments.back().editedCells)
        throw awc::Error("tear.awc: the tear no longer inherits its parametric frame and edits its cells");
      line(dir, "tear.awc", "full");
      line(dir, "tear.awc", "rmse:0.01");
    }
    // Format 6: a wave travelling at constant speed, P-frames at a fixed
    // rate, predicted to second order at most levels.
    {
      Sequence s;
      s.mesh = awc_test::clothGrid(12, 10, true, 0.2, 0.05);
      for (int f = 0; f < 10; ++f) {
        std::vector<double> p = s.mesh.points;
        for (size_t i = 0; i < p.size(); i += 3)
          p[i + 2] += 0.15 * std::sin(4 * s.mesh.points[i] - 0.12 * f) * s.mesh.points[i + 1];
        s.frames.push_back(std::move(p));
        s.times.push_back(0.02 * f);
      }
      EncoderOptions o;
      o.bitsPerVertex = 6;
      o.keyframeInterval = 10;
      o.groupSize = 0;  // format 7: the I/P chain, as format 6 wrote it
      awc::Encoder e;
      e.open(dir + "/second_order.awc", s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o);
      for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data());
      int masked = 0;
      for (const auto& fs : e.finish().frames) masked += fs.predictorMask != 0;
      if (masked < 4) throw awc::Error("second_order.awc: fewer than 4 frames use the second-order predictor");
      line(dir, "second_order.awc", "full");
      line(dir, "second_order.awc", "bpv:3");
    }
    // Format 7: hierarchical groups of 4 between anchors, a keyframe every
    // 16, unevenly spaced times (interpolation at the time values), a last
    // group cut short by the end of the run, under an RMSE target.
    {
      Sequence s;
      s.mesh = awc_test::clothGrid(12, 10, true, 0.2, 0.05);
      double t = 0;
      for (int f = 0; f < 23; ++f) {
        t += 0.01 + 0.005 * (f % 3);
        std::vector<double> p = s.mesh.points;
        for (size_t i = 0; i < p.size(); i += 3)
          p[i + 2] += 0.15 * std::sin(4 * s.mesh.points[i] - 6 * t) * s.mesh.points[i + 1];
        s.frames.push_back(std::move(p));
        s.times.push_back(t);
      }
      EncoderOptions o;
      o.rateMode = awc::RateMode::RelativeRmse;
      o.targetError = 1e-3;
      o.keyframeInterval = 16;
      o.groupSize = 4;
      awc::Encoder e;
      e.open(dir + "/b_frames.awc", s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o);
      for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data());
      int b = 0, quadratic = 0;
      for (const auto& fs : e.finish().frames) {
        b += fs.type == 'B';
        for (int p = 0; p < 16 && fs.type == 'B'; ++p) quadratic += ((fs.predictorMask >> (2 * p)) & 3u) == 3u;
      }
      if (b != 16) throw awc::Error("b_frames.awc: expected 16 B-frames, got " + std::to_string(b));
      // Format 12: some B-frame parts on the quadratic through a third reference.
      if (quadratic == 0) throw awc::Error("b_frames.awc: no B-frame part takes the quadratic");
      line(dir, "b_frames.awc", "full");
      line(dir, "b_frames.awc", "bpv:2");  // below the references' cuts: drift
    }
    // Format 8: three spatial blocks of a cloth with arrays, under an RMSE
    // target (the blocks' targets scaled to their diagonals), seams exact.
    {
      Sequence s = awc_test::wavingCloth(16, 12, 6);
      EncoderOptions o;
      o.rateMode = awc::RateMode::RelativeRmse;
      o.targetError = 1e-3;
      o.blocks = 3;
      encode(dir + "/blocks.awc", s, o, clothArrays(s));
      line(dir, "blocks.awc", "full");
      line(dir, "blocks.awc", "rmse:0.01");
    }
  } catch (const std::exception& e) {
    std::cerr << "awc_make_golden: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
