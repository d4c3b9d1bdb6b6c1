// The encoder fuzzer's input bytes as a Spec: the choices (bytes) that
// EncoderInput.h expands into a series.  One visitor reads (parse) or writes
// (serialize) them, so the seeds program and the fuzzer agree on the layout;
// missing bytes read as 0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace awc_fuzz {


struct CellMut {
  uint8_t kind = 0;
  uint16_t cell = 0, value = 0;
};
struct CoordMut {
  uint16_t vertex = 0;  // vertex * 3 + axis, modulo the point count
  uint8_t value = 0;
};
struct ValueMut {
  uint8_t frame = 0;
  uint16_t index = 0;
  uint8_t value = 0;
};

struct FrameSpec {
  uint8_t time = 0;    // first frame: the start time; later: the step
  uint8_t motion = 0;  // how this frame moves from the parametric frame
  uint8_t amp = 0;
  uint8_t omit = 0;    // bit k: array k is left out of this frame
  uint8_t fault = 0;   // < 10 (mod 16): none; else an invalid array
  std::vector<CoordMut> coords;
};

// Whether frame f starts a new segment (Spec::segments[f]; a missing entry
// or kind 0: no), on which mesh, and how (EncoderSegments.h).
struct SegmentSpec {
  uint8_t kind = 0;   // % 8: 0 none; 1, 2 torn; 3 remeshed; 4 the same mesh, not inherited;
                      // 5 the same mesh; 6 torn, not inherited; 7 remeshed, not inherited
  uint8_t flags = 0;  // bit 0: first frame = the rest shape (else the frame's positions);
                      // 1: a remesh keeps the cell mutations; 2: omitted arrays stay omitted
                      // (refused); 3: startSegment twice (the second refused); 4-5: remesh shape
  uint8_t cut = 0;    // the tear: pivot vertex cut * V / 256, on whose coordinate the cut lies
  uint8_t depth = 0;  // bits 0-6: how far the cut runs; bit 7: the cut's axis (x or y)
  uint8_t pull = 0;   // how far the torn sides move apart (kAmplitude)
  uint8_t meshKind = 0, nx = 0, ny = 0;  // a remesh
};

struct ArraySpec {
  uint8_t name = 0, assoc = 0, type = 0, comps = 0;
  uint8_t codingWhere = 0, codingMode = 0, codingTarget = 0;
  uint8_t pattern = 0, magnitude = 0;
  std::vector<ValueMut> values;
};

struct Spec {
  // options
  uint8_t rateMode = 0, bpv = 0, target = 0, frameMode = 0, keyframe = 0, refBpv = 0;
  uint8_t contexts = 0, truncation = 0, paramBits = 0, transform = 0, hierarchy = 0;
  uint8_t arraysMode = 0, arraysTarget = 0;
  // mesh
  uint8_t meshKind = 0, nx = 0, ny = 0, extraPoints = 0;
  uint8_t shape = 0, scale = 0, offset = 0;
  std::vector<CellMut> cellMuts;
  std::vector<uint8_t> rawCells;  // meshKind 6: cells straight from bytes
  std::vector<CoordMut> coords;   // on the parametric frame and every frame
  std::vector<uint8_t> noise;
  // series
  std::vector<FrameSpec> frames;
  std::vector<ArraySpec> arrays;
  uint8_t misuse = 0;
  // Last in the byte layout, so that inputs written before segments (which
  // end earlier) keep their meaning: entry f for frame f.
  std::vector<SegmentSpec> segments;
  // After the segments, for the same reason: 0 (inputs written before
  // spatial blocks) is one block.
  uint8_t blocks = 0;
};

// One visitor reads (Reader) or writes (Writer) a Spec.
struct Reader {
  const uint8_t* p;
  size_t n, at = 0;
  void u8(uint8_t& x) { x = at < n ? p[at++] : 0; }
  void u16(uint16_t& x) {
    uint8_t a, b;
    u8(a), u8(b);
    x = uint16_t(a | (b << 8));
  }
  template <class T, class F>
  void vec(std::vector<T>& v, size_t max, F each) {
    uint8_t c;
    u8(c);
    v.resize(size_t(c) % (max + 1));
    for (T& e : v) each(*this, e);
  }
};
struct Writer {
  std::vector<uint8_t> out;
  void u8(uint8_t& x) { out.push_back(x); }
  void u16(uint16_t& x) { out.push_back(uint8_t(x)), out.push_back(uint8_t(x >> 8)); }
  template <class T, class F>
  void vec(std::vector<T>& v, size_t max, F each) {
    uint8_t c = uint8_t(std::min(v.size(), max));
    u8(c);
    for (size_t k = 0; k < c; ++k) each(*this, v[k]);
  }
};

template <class A>
void visit(A& a, Spec& s) {
  for (uint8_t* x : {&s.rateMode, &s.bpv, &s.target, &s.frameMode, &s.keyframe, &s.refBpv, &s.contexts,
                     &s.truncation, &s.paramBits, &s.transform, &s.hierarchy, &s.arraysMode, &s.arraysTarget,
                     &s.meshKind, &s.nx, &s.ny, &s.extraPoints, &s.shape, &s.scale, &s.offset, &s.misuse})
    a.u8(*x);
  auto coord = [](auto& r, CoordMut& c) { r.u16(c.vertex), r.u8(c.value); };
  a.vec(s.cellMuts, 16, [](auto& r, CellMut& m) { r.u8(m.kind), r.u16(m.cell), r.u16(m.value); });
  a.vec(s.coords, 8, coord);
  a.vec(s.frames, 4, [&](auto& r, FrameSpec& f) {
    r.u8(f.time), r.u8(f.motion), r.u8(f.amp), r.u8(f.omit), r.u8(f.fault);
    r.vec(f.coords, 4, coord);
  });
  a.vec(s.arrays, 3, [](auto& r, ArraySpec& x) {
    for (uint8_t* b : {&x.name, &x.assoc, &x.type, &x.comps, &x.codingWhere, &x.codingMode, &x.codingTarget,
                       &x.pattern, &x.magnitude})
      r.u8(*b);
    r.vec(x.values, 8, [](auto& q, ValueMut& m) { q.u8(m.frame), q.u16(m.index), q.u8(m.value); });
  });
  a.vec(s.noise, 64, [](auto& r, uint8_t& b) { r.u8(b); });
  a.vec(s.rawCells, 255, [](auto& r, uint8_t& b) { r.u8(b); });
  a.vec(s.segments, 4, [](auto& r, SegmentSpec& g) {
    for (uint8_t* b : {&g.kind, &g.flags, &g.cut, &g.depth, &g.pull, &g.meshKind, &g.nx, &g.ny}) r.u8(*b);
  });
  a.u8(s.blocks);
}

inline Spec parse(const uint8_t* data, size_t size) {
  Spec s;
  Reader r{data, size};
  visit(r, s);
  return s;
}

inline std::vector<uint8_t> serialize(Spec s) {
  Writer w;
  visit(w, s);
  return w.out;
}

} // namespace awc_fuzz
