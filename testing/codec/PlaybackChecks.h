// A check the sequence tests share: playback of a file coded at an RMSE
// target, every frame within the target of the sequence it was coded from.
#pragma once

#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Metrics.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace awc_test {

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
