// awc::Decoder: random access to the frames of an .awc file at a chosen
// budget.  open() reads the header and the frame index only; the first
// frame() call decodes the static part (parametric mesh, hierarchy,
// stencils), which then serves every later call.  The decoder keeps the
// references it decoded, so sequential playback costs about one frame per
// call; random access replays the frames a step depends on (a chain: those
// since the keyframe; hierarchical groups: the anchors since the keyframe
// and at most ceil(log2 G) B-frames).
//
// A file whose mesh changes holds segments (one per stretch of frames on
// one mesh, each with its own static part, starting with an I-frame): the
// point and cell counts, the cells and the diagonal are then per frame
// (numPoints(i), cells(i), diagonal(i)); the decoder loads a segment's
// static part on first use and keeps the segments it decoded, most recent
// first, up to 500,000 vertices together (always the last two).
#pragma once

#include "awc/DataArray.h"
#include "awc/EncoderOptions.h"
#include "awc/FieldCoding.h"
#include "awc/TriangleMesh.h"

#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace awc {

struct Budget {
  enum Kind : uint8_t {
    Full = 0,           // everything stored
    BitsPerVertex = 1,  // read at most value bits per vertex of each frame
    RelativeRmse = 2,   // the least stored bytes whose RMSE / diagonal <= value
    KGError = 3,        // ... whose KG error (percent) <= value
    MaxError = 4,       // ... whose max vertex error / diagonal <= value
  };
  Kind kind = Full;
  double value = 0;
  bool operator==(const Budget& o) const { return kind == o.kind && value == o.value; }
};

struct DecodedFrame {
  double time = 0;
  std::vector<double> positions;  // 3 * numPoints
  // The selected arrays (all by default), in the order of fields(), and
  // what the decoder knows of each one's error in this frame.
  std::vector<DataArray> arrays;
  std::vector<FieldReport> fieldReports;
  uint32_t bytesUsed = 0;
  double bitsPerVertex = 0;       // geometry bits read per vertex
  // Errors the encoder measured at the truncation point at or below the
  // budget (relative to the diagonal; KG in percent).  Exact when the budget
  // is an error target; valid only without drift.
  double rmseBound = 0, maxErrorBound = 0, kgBound = 0;
  bool drift = false;  // a reference on the way was read below its reference budget
  // Geometry streams this call decoded: the frame's own and the references
  // it needed that the decoder did not hold (a random-access step in a
  // chain replays the frames since the keyframe; format 7's groups the
  // anchors and at most ceil(log2 G) B-frames).
  int64_t streamsDecoded = 0;
  int64_t segment = 0;  // the segment the frame belongs to
};

struct SegmentInfo {
  int64_t firstFrame = 0, numFrames = 0;
  int64_t numPoints = 0, numCells = 0;
  double diagonal = 0;       // of its first frame (relative errors use the file's first frame's, diagonal())
  uint64_t staticBytes = 0;  // its STAT section (static part)
  // Its parts, as the encoder's statistics count them (EncodedSegmentStats):
  // cells with quad diagonals, parametric frame, hierarchy record; all 0
  // where the section cannot be read (decoding it reports why).
  uint64_t connectivityBytes = 0, parametricGeometryBytes = 0, hierarchyBytes = 0;
  // Format 5 and later: the segment continues the previous one's mesh (its
  // parametric frame inherited, its cells an edit of the previous ones).
  bool inheritedParametricFrame = false, editedCells = false;
};

// True if the file starts with the .awc signature (cheap: reads 8 bytes).
bool looksLikeAwcFile(const std::string& path);

class Decoder {
public:
  Decoder();
  ~Decoder();
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;

  void open(const std::string& path);
  int64_t numFrames() const;
  // Of the first segment: the whole file's unless its mesh changes.
  int64_t numPoints() const;
  int64_t numCells() const;
  // The first frame's bounding-box diagonal: the unit of every relative
  // error, bound and budget of the file, in every segment.
  double diagonal() const;
  // Of frame i's segment (its own first frame's diagonal is informational).
  int64_t numPoints(int64_t i) const;
  int64_t numCells(int64_t i) const;
  double diagonal(int64_t i) const;
  int64_t numSegments() const;
  int64_t segmentOf(int64_t i) const;
  SegmentInfo segment(int64_t k) const;
  const std::vector<double>& times() const;
  const EncoderOptions& options() const;
  // Stored geometry bits per vertex of frame i, and the smallest budget that
  // decodes frame i without drift.
  double storedBitsPerVertex(int64_t i) const;
  double referenceBitsPerVertex(int64_t i) const;
  char frameType(int64_t i) const;
  uint64_t fileBytes() const;
  uint64_t indexBytes() const;  // the frame index (INDX payload), read at open()
  uint16_t formatVersion() const;  // the file's major format version

  // The user's cells of the first segment, and of frame i's (decodes the
  // segment's static part).
  const PolygonCells& cells();
  const PolygonCells& cells(int64_t i);
  // Frees the decoder's copy of the cells of the segments it holds, for a
  // caller that has made its own (the reader's VTK cells): 67 MB at two
  // million triangles.  cells() decodes them again from the file if asked
  // (a segment's cells alone, without its model).  Frames decode as
  // before.  A file of spatial blocks frees the user's cells it gathered
  // from its blocks' and keeps the blocks' own (its pieces are built from
  // them).
  void releaseCells();

  // The point and cell arrays of the series, with their coding.
  const std::vector<FieldInfo>& fields() const;
  // Which arrays frame() decodes (one flag per field; default all): the
  // bytes of the others are never read.
  void setFieldSelection(const std::vector<bool>& selected);
  // Bits per value read of field k's wavelet streams (point arrays); 0, the
  // default, reads everything stored.  Below that the error bound is void
  // (reported as infinity) and P-frames drift until the next I-frame.
  void setFieldBudget(size_t k, double bitsPerValue);
  // What the index says of field k in frame i, without decoding it
  // (bytesRead = 0; an unchanged entry reports kind 'U').
  FieldReport storedField(int64_t i, size_t k) const;

  void frame(int64_t i, const Budget& budget, DecodedFrame& out);

  // Memory for the decoded references kept between calls (default
  // kDefaultReferenceMemory).  A step whose references are kept decodes
  // its own stream only, so scrubbing back and forth replays a chain or a
  // group once instead of at every jump.  The arrays' decoders keep states
  // of their chains in as much again (shared by the arrays), so that a jump
  // with arrays selected goes on from the nearest one.  Never fewer references than
  // playback needs (a few frames: a million-vertex file keeps just those);
  // a file of spatial blocks shares it among its blocks.  Decoded bits do
  // not depend on it.  May be set before or after open().
  static constexpr uint64_t kDefaultReferenceMemory = uint64_t(64) << 20;
  void setReferenceMemory(uint64_t bytes);
  uint64_t referenceMemory() const { return referenceMemory_; }
  // Array entries decoded since open() (diagnostics: how far the arrays'
  // chains were replayed; a file of spatial blocks counts its blocks').
  int64_t fieldEntriesDecoded() const;

  // Start-up progress.  A segment's first frame decodes its static part
  // and builds its model first (seconds at a million vertices): report is
  // called as that goes, with the fraction done (0 to 1, in order) and
  // the stage's name, on the thread that set it only (a reader hands it to
  // its GUI).  Files of spatial blocks, whose blocks start up side by side
  // on the pool, report nothing.  May be set before or after open(); an
  // empty function stops the reports.
  using ProgressReport = std::function<void(double fraction, const char* stage)>;
  void setProgressReport(ProgressReport report);

  // Spatial blocks (format 8; one for every other file).  A block is a part
  // of the mesh that decodes alone, so that a parallel reader decodes only
  // the blocks it returns.  Block k holds the user's points blockPointIds(k)
  // (in its stream's order: format 10 on, the points its own cells use,
  // then those only its halo uses, each increasing; before, all of them
  // increasing), and the cells blockCellIds(k), as blockCells(k) on those
  // points: its own blockOwnCells(k) cells, then its halo (the other
  // blocks' cells that share a point with its own: a reader's ghost cells).
  // Both lists are empty for a file of one block (the identity).
  int64_t numBlocks() const;
  const std::vector<int64_t>& blockPointIds(int64_t k) const;
  const std::vector<int64_t>& blockCellIds(int64_t k) const;
  int64_t blockOwnCells(int64_t k) const;
  const PolygonCells& blockCells(int64_t k);
  // Block k of frame i on its points (its own cells' and its halo's; seam
  // points exact, as frame() gives them); bounds in units of diagonal(),
  // as frame()'s.
  void blockFrame(int64_t k, int64_t i, const Budget& budget, DecodedFrame& out);
  // Blocks [first, last) of frame i as one mesh (a parallel reader's
  // piece), with `ghostLevels` rings (0 to 16) of the other blocks' cells
  // around it: a ring is the cells that share a point with the cells inside
  // it.  The first ring is the blocks' halos; the rings beyond decode the
  // other blocks they reach.  `layout` gets its points once each (pointIds,
  // increasing user indices) and its cells on those points, block after
  // block (cellIds: their user indices); ghostPoint /
  // ghostCell flag what another piece owns (a point is owned by the first
  // block whose own cells use it), empty without ghost levels.  `out` gets the
  // positions and arrays on those points and cells, and the largest of the
  // blocks' bounds.  The layout is rebuilt only when the blocks or the
  // ghost levels change.
  struct PieceLayout {
    int64_t first = -1, last = -1;
    int ghostLevels = 0;
    std::vector<int64_t> pointIds, cellIds;
    PolygonCells cells;
    std::vector<uint8_t> ghostPoint, ghostCell;
    struct Part {
      int64_t block = 0;
      std::vector<int64_t> at;     // per block point: its index in pointIds, or -1
      std::vector<int64_t> cells;  // the block's cells taken, in the piece's order
    };
    std::vector<Part> parts;
  };
  void piece(int64_t first, int64_t last, int ghostLevels, int64_t i, const Budget& budget, PieceLayout& layout,
             DecodedFrame& out);

  // Only the selected arrays of frame i (out.arrays, out.fieldReports and
  // out.time; the geometry is neither read nor decoded).
  void arrays(int64_t i, DecodedFrame& out);

  // Where frame(), piece() and arrays() put the selected arrays' values:
  // by default into DecodedFrame::arrays' bytes.  With a destination, the
  // decoder asks it for memory for each array, described by out.arrays[j]
  // (name, association, type, components, tuples; its bytes left empty),
  // and writes the values there: a caller that keeps its own arrays (the
  // ParaView reader's VTK arrays) holds each one once instead of twice
  // (39 MB for the million-vertex cloth's five arrays).  The memory must
  // hold tuples x components values of the type; a null pointer is an
  // error.  An empty function restores the default.
  using ArrayDestination = std::function<void*(size_t j, const DataArray& described)>;
  void setArrayDestination(ArrayDestination destination);
  DecodedFrame frame(int64_t i, const Budget& budget = {});

private:
  struct Impl;
  struct Blocked;  // a format 8 file (blocks/BlockedDecoder.h)
  // One stream: a whole file, or a block's stream inside a blocked file.
  void openStream(const std::string& path, uint64_t offset, uint64_t length, const std::string& name);
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<Blocked> blocked_;
  uint64_t referenceMemory_ = kDefaultReferenceMemory;
  ProgressReport progress_;
  ArrayDestination arrayDestination_;
  std::thread::id progressThread_;  // where setProgressReport was called
  void applyProgressReport();
};

} // namespace awc
