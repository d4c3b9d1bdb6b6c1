// vtkAWCWriter's state of one write, shared by its files (vtkAWCWriter.cxx,
// vtkAWCWriterPieces.cxx).
#pragma once

#include "vtkAWCBlocksOnRanks.h"
#include "vtkAWCEncodeAhead.h"
#include "vtkAWCWriter.h"

#include "awc/Encoder.h"

#include "vtkDataArraySelection.h"
#include "vtkNew.h"

#include <memory>
#include <set>
#include <string>
#include <vector>

// State of one write: the steps to visit and the open encoder.  Everything
// the later steps are checked against comes from the first step.
struct vtkAWCWriter::Internals {
  std::vector<double> timeSteps; // empty: only the step the pipeline gives
  size_t next = 0;               // step the next RequestData receives
  std::unique_ptr<awc::Encoder> encoder;
  // The encoder's frames, coded one step behind the pipeline (after
  // `encoder`: it is joined before the encoder goes).
  awc_vtk::EncodeAhead ahead;
  // Under MPI with spatial blocks, instead of `encoder`: rank 0's side of
  // the file, and on every rank the blocks it encodes (vtkAWCBlocksOnRanks.h).
  int ranks = 1;
  std::unique_ptr<awc_vtk::BlocksOnRanks> blocksOnRanks;
  std::unique_ptr<awc_vtk::RankBlocks> rankBlocks;
  // The current segment's kept cells, which later steps are checked
  // against: the encoder's own copy where it holds one, else (spatial
  // blocks, under MPI or not) `cells`.
  awc::PolygonCells cells;
  const awc::PolygonCells& segmentCells() const {
    const awc::PolygonCells* held = encoder ? encoder->segmentCells() : nullptr;
    return held ? *held : cells;
  }
  // Keeps c as `cells` only where the encoder holds none.
  void keepCells(const awc::PolygonCells& c) {
    cells = encoder && encoder->segmentCells() ? awc::PolygonCells{} : c;
  }
  int64_t numPoints = 0;
  std::vector<awc::FieldInfo> fields; // the first step's arrays
  std::set<std::string> missingWarned, extraWarned;
  vtkNew<vtkDataArraySelection> pointSelection, cellSelection;

  void reset() {
    ahead.drop();
    encoder.reset(); // an unfinished encoder leaves no file behind
    rankBlocks.reset();
    blocksOnRanks.reset();
    next = 0;
    cells = awc::PolygonCells{};
    numPoints = 0;
    fields.clear();
    missingWarned.clear();
    extraWarned.clear();
  }
};
