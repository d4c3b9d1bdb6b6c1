// What the sequence tests share: a sequence encoded into a file, and
// playback of a file coded at an RMSE target, every frame within the
// target of the sequence it was coded from.
#pragma once

#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Metrics.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace awc_test {

// Every frame of `s` into `path` (with `fields`, and frameArrays[f] for
// frame f where given); the encoder's figures.
inline awc::EncoderStats encode(const Sequence& s, const std::string& path, const awc::EncoderOptions& o,
                                const std::vector<awc::FieldInfo>& fields = {},
                                const std::vector<std::vector<awc::DataArray>>& frameArrays = {}) {
  awc::Encoder e;
  e.open(path, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o, fields);
  for (size_t f = 0; f < s.frames.size(); ++f)
    e.addFrame(s.times[f], s.frames[f].data(), frameArrays.empty() ? std::vector<awc::DataArray>{} : frameArrays[f]);
  return e.finish();
}

// Decodes every frame of `path` in order, each within `target` x the
// file's diagonal of `s` (RMSE); returns the positions.
inline std::vector<std::vector<double>> playWithinTarget(const std::string& path, const Sequence& s, double target) {
  awc::Decoder d;
  d.open(path);
  std::vector<std::vector<double>> played;
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    played.push_back(d.frame(i).positions);
    const auto e = awc::frameError(s.frames[size_t(i)].data(), played.back().data(), s.mesh.numPoints());
    EXPECT_LE(e.rmse / d.diagonal(), target * (1 + 1e-6)) << "frame " << i;
  }
  return played;
}

} // namespace awc_test
