// vtkAWCReader's state: the open decoder and what the output shares between
// steps (the VTK cells of the last segments, the piece layout under MPI).
// Private to the reader's implementation.
#pragma once

#include "vtkAWCReader.h"

#include "awc/Decoder.h"
#include "awc/Error.h"
#include "vtkAWCArrayAdapter.h"

#include "vtkCallbackCommand.h"
#include "vtkCellArray.h"
#include "vtkDataArraySelection.h"
#include "vtkNew.h"
#include "vtkSmartPointer.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt64Array.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

// The decoder and what the output shares between steps.  Cells never change
// within a segment, so every step of a segment references the same VTK
// object instead of copying it (downstream filters do not modify their
// inputs); the VTK cells of the last two segments are kept (the decoder
// keeps more segments' static parts, so a switch costs only a copy).
struct vtkAWCReader::Internals {
  std::unique_ptr<awc::Decoder> decoder;
  std::string path;          // file the decoder has open
  struct stat fileStat = {}; // its size and time then: a rewritten file is reopened
  vtkSmartPointer<vtkCellArray> polys, sparePolys;
  int64_t polysSegment = -1, spareSegment = -1;
  awc::DecodedFrame frame;   // reused: its buffers keep their capacity
  // The step's arrays: the decoder writes their values straight into
  // them (frame's arrays keep only their description), so each is held
  // once, not also as a copy for the reader to convert.
  std::vector<vtkSmartPointer<vtkDataArray>> stepArrays;
  vtkNew<vtkDataArraySelection> pointSelection, cellSelection;
  vtkNew<vtkCallbackCommand> selectionObserver;
  bool driftWarned = false;  // the drift warning is given once per opened file
  std::string driftStatus;   // GetDriftStatus()'s text
  std::string frameType;     // FrameTypeInfo: of the step last read

  void close() {
    decoder.reset();
    path.clear();
    polys = sparePolys = nullptr;
    polysSegment = spareSegment = -1;
    layout = awc::Decoder::PieceLayout{};  // of the file that was open
    piecePolys = nullptr;
    driftWarned = false;
    frameType.clear();
  }

  static bool sameFile(const struct stat& a, const struct stat& b) {
    return a.st_size == b.st_size && a.st_mtim.tv_sec == b.st_mtim.tv_sec &&
           a.st_mtim.tv_nsec == b.st_mtim.tv_nsec && a.st_ino == b.st_ino;
  }

  // Opens `fileName` unless it is the file already open and unchanged.
  void open(const std::string& fileName) {
    struct stat now = {};
    if (stat(fileName.c_str(), &now) != 0) {
      close();
      throw awc::Error(fileName + ": cannot open (" + std::strerror(errno) + ")");
    }
    if (decoder && path == fileName && sameFile(now, fileStat)) {
      return;
    }
    close();
    auto fresh = std::make_unique<awc::Decoder>();
    fresh->open(fileName); // header and index only
    decoder = std::move(fresh);
    path = fileName;
    fileStat = now;
  }

  // The cells of step's segment, wrapped for VTK on first use (the
  // decoder decodes the segment's static part).
  void loadStatic(int64_t step) {
    const int64_t segment = decoder->segmentOf(step);
    if (polys && polysSegment == segment) {
      return;
    }
    std::swap(polys, sparePolys);
    std::swap(polysSegment, spareSegment);
    if (polys && polysSegment == segment) {
      return;
    }
    polysSegment = segment;
    polys = toCellArray(decoder->cells(step));
    // The VTK cells are the reader's copy: the decoder's (64-bit, twice
    // their size) go; a segment whose VTK cells were dropped decodes its
    // cells again when it comes back.
    decoder->releaseCells();
  }

  // VTK cells of `cells`, in 32-bit storage where every offset fits (half
  // the memory of 64-bit ids: 32 MB less at two million triangles); VTK's
  // filters read both storages.
  static vtkSmartPointer<vtkCellArray> toCellArray(const awc::PolygonCells& cells) {
    auto array = vtkSmartPointer<vtkCellArray>::New();
    // Offsets ascend, so the last bounds them all; the point ids are tested
    // themselves.
    const bool small = cells.offsets.back() <= std::numeric_limits<int32_t>::max() &&
      std::all_of(cells.connectivity.begin(), cells.connectivity.end(),
                  [](int64_t v) { return v <= std::numeric_limits<int32_t>::max(); });
    auto fill = [&](auto* offsets, auto* connectivity) {
      awc_vtk::sizeLarge(offsets, int64_t(cells.offsets.size()));
      std::copy(cells.offsets.begin(), cells.offsets.end(), offsets->GetPointer(0));
      awc_vtk::sizeLarge(connectivity, int64_t(cells.connectivity.size()));
      std::copy(cells.connectivity.begin(), cells.connectivity.end(), connectivity->GetPointer(0));
      array->SetData(offsets, connectivity);
    };
    if (small) {
      vtkNew<vtkTypeInt32Array> offsets, connectivity;
      fill(offsets.Get(), connectivity.Get());
    } else {
      vtkNew<vtkTypeInt64Array> offsets, connectivity;
      fill(offsets.Get(), connectivity.Get());
    }
    return array;
  }

  // Under MPI, a file of spatial blocks: piece `piece` of `pieces` is the
  // blocks [K piece / pieces, K (piece + 1) / pieces), decoded alone on the
  // union of their points (awc::Decoder::piece); the VTK cells are rebuilt
  // only when the blocks change.  False: no block for this piece.
  awc::Decoder::PieceLayout layout;
  vtkSmartPointer<vtkCellArray> piecePolys;
  bool readPiece(int64_t step, const awc::Budget& budget, int piece, int pieces, int ghostLevels) {
    const int64_t K = decoder->numBlocks();
    const int64_t first = K * piece / pieces, last = K * (piece + 1) / pieces;
    if (first == last) return false;
    const bool same =
      piecePolys && layout.first == first && layout.last == last && layout.ghostLevels == ghostLevels;
    decoder->piece(first, last, ghostLevels, step, budget, layout, frame);
    if (!same) {
      piecePolys = toCellArray(layout.cells);
    }
    return true;
  }
};
