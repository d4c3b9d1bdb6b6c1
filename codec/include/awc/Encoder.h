// awc::Encoder: compresses a time series of one mesh into an .awc file.
//
//   awc::Encoder e;
//   e.open("run.awc", frame0, numPoints, cells, options, fields);  // frame0: the parametric frame
//   for (each time step) e.addFrame(time, positions, arrays);  // every frame, frame 0 too
//
// `fields` declares the point and cell arrays of the series (name,
// association, type, components; fieldInfoOf(array) makes one); each
// frame's `arrays` carries their values.  Floating-point arrays are coded
// lossily within EncoderOptions::arrays / arrayCodings, verified on every
// value; integer arrays and arrays marked lossless stay bit-exact.
//   e.finish();
//
// Memory stays independent of the frame count (apart from the index, about
// 100 bytes per frame); the file appears only when finish() succeeds.
#pragma once

#include "awc/DataArray.h"
#include "awc/EncoderOptions.h"
#include "awc/FieldCoding.h"
#include "awc/TriangleMesh.h"

#include <memory>
#include <string>
#include <vector>

namespace awc {

struct EncodedFrameStats {
  double time = 0;
  char type = 'I';
  uint32_t geometryBytes = 0;
  double rmse = 0, maxError = 0, kg = 0;  // of the stored frame; rmse/max relative to the diagonal
};

struct EncodedFieldStats {
  FieldInfo info;            // with the coding used
  uint64_t bytes = 0;        // over all frames
  double maxError = 0;       // the largest |error| of any value of any frame
  double maxBound = 0;       // the largest bound promised for any frame
  int64_t lossyFrames = 0, losslessFrames = 0, unchangedFrames = 0;
};

struct EncoderStats {
  uint64_t fileBytes = 0;
  uint64_t staticBytes = 0;          // STAT section payload
  uint64_t connectivityBytes = 0;    // cells + quad diagonals
  uint64_t parametricGeometryBytes = 0;
  uint64_t hierarchyBytes = 0;
  int64_t numPoints = 0, baseVertices = 0, levels = 0;
  double diagonal = 0;
  std::vector<EncodedFrameStats> frames;
  std::vector<EncodedFieldStats> fields;
};

class Encoder {
public:
  Encoder();
  ~Encoder();
  Encoder(const Encoder&) = delete;
  Encoder& operator=(const Encoder&) = delete;

  // firstFrame: 3 * numPoints doubles, the parametric frame M_par.  Throws
  // awc::Error for a mesh or options the codec cannot take.
  void open(const std::string& path, const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
            const EncoderOptions& options = {}, const std::vector<FieldInfo>& fields = {});
  // Times must increase.  arrays: values of declared fields (the first frame
  // must carry every one; a later frame that leaves one out keeps its
  // previous values).
  void addFrame(double time, const double* positions, const std::vector<DataArray>& arrays = {});
  // Writes the index and moves the file into place.
  const EncoderStats& finish();
  const EncoderStats& stats() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace awc
