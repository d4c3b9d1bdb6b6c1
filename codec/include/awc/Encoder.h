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
// A mesh that changes (a torn cloth, bodies that appear): startSegment()
// before the first frame on the new mesh.  The file then holds segments,
// each with its own static part, parametric frame and hierarchy, starting
// with an I-frame; the decoder crosses them transparently.
//
// Memory stays independent of the frame count (apart from the index, about
// 100 bytes per frame, and about 100 bytes per segment); the file appears only when finish() succeeds.
#pragma once

#include "awc/DataArray.h"
#include "awc/EncoderOptions.h"
#include "awc/FieldCoding.h"
#include "awc/TriangleMesh.h"

#include <exception>
#include <memory>
#include <string>
#include <vector>

namespace awc {

struct EncodedFrameStats {
  double time = 0;
  char type = 'I';  // 'I', 'P' or 'B' (format 7)
  uint32_t geometryBytes = 0;
  double rmse = 0, maxError = 0, kg = 0;  // of the stored frame; rmse/max relative to the diagonal
  uint32_t predictorMask = 0;  // the parts predicted to second order (ReferenceStore.h)
  uint32_t parametricMask = 0; // format 11: the levels predicted from M_par's details
};

struct EncodedFieldStats {
  FieldInfo info;            // with the coding used
  uint64_t bytes = 0;        // over all frames
  double maxError = 0;       // the largest |error| of any value of any frame
  double maxBound = 0;       // the largest bound promised for any frame
  int64_t lossyFrames = 0, losslessFrames = 0, unchangedFrames = 0;
};

// One segment: a stretch of frames on one mesh.
struct EncodedSegmentStats {
  int64_t firstFrame = 0;
  int64_t numPoints = 0, numCells = 0, baseVertices = 0, levels = 0;
  uint64_t staticBytes = 0, connectivityBytes = 0, parametricGeometryBytes = 0, hierarchyBytes = 0;
  double diagonal = 0;  // of its first frame (relative errors use the file's first frame's)
  bool inheritedParametricFrame = false;  // coded on the previous segment's parametric frame
  bool editedCells = false;               // cells stored as an edit of the previous segment's
};

struct EncoderStats {
  uint64_t fileBytes = 0;
  // The static parts (STAT payloads) of all segments, and their parts.
  uint64_t staticBytes = 0;
  uint64_t connectivityBytes = 0;    // cells + quad diagonals
  uint64_t parametricGeometryBytes = 0;
  uint64_t hierarchyBytes = 0;
  // Of the first segment (the whole file unless the mesh changes).
  int64_t numPoints = 0, baseVertices = 0, levels = 0;
  double diagonal = 0;
  std::vector<EncodedSegmentStats> segments;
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
  // The frames added from now on are on a new mesh (numPoints points,
  // cells), coded on firstFrame as their parametric frame (usually the next
  // frame's positions).  Needs at least one frame in the current segment;
  // the next frame must carry every declared array.
  // inheritParametricFrame: where the new mesh continues the old one (its
  // vertices keep their indices, new ones are twins of old ones across a
  // cut, as a tear or cut makes them), the segment is coded on the previous
  // segment's parametric frame instead, which costs almost nothing to
  // store.  Pass false to re-parametrize on firstFrame (a new segment on an
  // unchanged mesh whose shape has moved far from the parametric frame).
  void startSegment(const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
                    bool inheritParametricFrame = true);
  // The current segment's cells as the encoder holds them (given to open()
  // or startSegment()), for a caller that checks later frames against them
  // instead of keeping its own copy; null for a file of spatial blocks,
  // whose blocks hold their own.
  const PolygonCells* segmentCells() const;
  // Writes the index and moves the file into place.
  const EncoderStats& finish();
  const EncoderStats& stats() const;
  // After an error: a call refused for its input (a time that does not
  // increase, an undeclared or misshapen array, a non-finite point, a new
  // segment's mesh) leaves the encoder as it was, and the caller may go on.
  // One that fails while frames are coded or written (a target the
  // coefficients cannot reach, a full disk) stops the encoder: its
  // temporary file is removed and every later call throws, naming that
  // failure.

private:
  friend class BlockStreamEncoder;  // sets its arrays' RMSE factors
  struct Impl;
  struct Blocked;  // EncoderOptions::blocks > 1 (blocks/BlockedEncoder.h)
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<Blocked> blocked_;
  std::string failure_;  // why the encoder stopped (see above); empty while it works
  void refuseIfStopped(const char* call) const;
  void stop(const std::exception& why);
};

} // namespace awc
