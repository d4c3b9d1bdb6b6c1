// vtkAWCWriter under MPI: every rank hands rank 0 its piece of the step,
// rank 0 merges the pieces into the one mesh they were cut from and encodes
// it, and every rank then takes rank 0's outcome, so that all of them stop,
// continue and report alike (no rank waits for a step the others left).
// A file of spatial blocks is encoded on the ranks instead: rank 0 sends
// each rank its blocks' share of the step, every rank encodes its blocks,
// and at the last step sends rank 0 their streams (vtkAWCBlocksOnRanks.h).
//
// The order on every rank and every step is the same: each rank's input
// (or an empty mesh carrying the rank's own error) to rank 0, Broadcast (rank
// 0's outcome of the merge, and whether the ranks encode blocks); with
// blocks, rank 0 sends each rank its bundle and receives each rank's result
// (its error, or at the last step its streams); Broadcast (the outcome).
// Nothing between them may throw or return early on one rank only.
#include "vtkAWCWriter.h"
#include "vtkAWCWriterInternals.h"

#include "vtkAWCArrayAdapter.h"
#include "vtkAWCBlocksOnRanks.h"
#include "vtkAWCMeshAdapter.h"
#include "vtkAWCSurfaceCells.h"

#include "awc/DataArray.h"
#include "awc/Error.h"
#include "awc/MeshPieces.h"

#include "vtkCellData.h"
#include "vtkDataSetAttributes.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMultiProcessController.h"
#include "vtkMultiProcessStream.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <exception>
#include <string>
#include <vector>

namespace {

std::vector<int64_t> idsOf(vtkDataArray* ids, const std::vector<int64_t>& tupleIds, int64_t count) {
  std::vector<int64_t> out;
  if (!ids || ids->GetNumberOfComponents() != 1) {
    return out;
  }
  out.resize(size_t(count));
  for (int64_t k = 0; k < count; ++k) {
    out[size_t(k)] = int64_t(ids->GetTuple1(tupleIds.empty() ? k : tupleIds[size_t(k)]));
  }
  return out;
}

bool ghostArray(const awc::DataArray& a) { return a.name == vtkDataSetAttributes::GhostArrayName(); }

// Bundles and results travel as a length, then chunks small enough for any
// MPI's int counts.
const int BytesTag = 47810;
const int PieceTag = 47812;
const vtkIdType Chunk = vtkIdType(1) << 28;

bool sendBytes(vtkMultiProcessController* c, const char* data, size_t size, int to) {
  const long long n = static_cast<long long>(size);
  if (!c->Send(&n, 1, to, BytesTag)) return false;
  for (vtkIdType at = 0; at < vtkIdType(n); at += Chunk) {
    if (!c->Send(data + at, std::min(Chunk, vtkIdType(n) - at), to, BytesTag + 1)) return false;
  }
  return true;
}

bool sendBytes(vtkMultiProcessController* c, const std::vector<char>& bytes, int to) {
  return sendBytes(c, bytes.data(), bytes.size(), to);
}

bool receiveBytes(vtkMultiProcessController* c, std::vector<char>& bytes, int from) {
  long long n = 0;
  if (!c->Receive(&n, 1, from, BytesTag) || n < 0) return false;
  bytes.resize(size_t(n));
  for (vtkIdType at = 0; at < vtkIdType(n); at += Chunk) {
    if (!c->Receive(bytes.data() + at, std::min(Chunk, vtkIdType(n) - at), from, BytesTag + 1)) return false;
  }
  return true;
}

// A rank's piece as the merge takes it, what its conversion reported, or
// why it has none.
struct RankPiece {
  awc::MeshPiece piece;
  awc_vtk::SurfaceCells totals;  // the counts only
  std::vector<std::string> skipped;
  bool float32Points = true;
  std::string error;
};

bool sendPiece(vtkMultiProcessController* c, const RankPiece& p) {
  // The bytes first, so that a failure to make them travels as the error.
  std::string error = p.error;
  std::vector<uint8_t> bytes;
  if (error.empty()) {
    try {
      bytes = awc::encodeMeshPiece(p.piece);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  vtkMultiProcessStream head;
  head << error << static_cast<long long>(p.totals.numStrips) << static_cast<long long>(p.totals.stripTriangles)
       << static_cast<long long>(p.totals.droppedVertexCells) << static_cast<long long>(p.totals.droppedLineCells)
       << int(p.float32Points ? 1 : 0) << int(p.skipped.size());
  for (const std::string& name : p.skipped) head << name;
  if (!c->Send(head, 0, PieceTag)) return false;
  if (!error.empty()) return true;
  return sendBytes(c, reinterpret_cast<const char*>(bytes.data()), bytes.size(), 0);
}

bool receivePiece(vtkMultiProcessController* c, int from, RankPiece& p) {
  vtkMultiProcessStream head;
  if (!c->Receive(head, from, PieceTag)) {
    p.error = "no piece arrived";
    return false;
  }
  long long strips = 0, triangles = 0, vertexCells = 0, lineCells = 0;
  int float32 = 1, numSkipped = 0;
  head >> p.error >> strips >> triangles >> vertexCells >> lineCells >> float32 >> numSkipped;
  p.totals.numStrips = strips;
  p.totals.stripTriangles = triangles;
  p.totals.droppedVertexCells = vertexCells;
  p.totals.droppedLineCells = lineCells;
  p.float32Points = float32 != 0;
  for (int k = 0; k < numSkipped; ++k) {
    std::string name;
    head >> name;
    p.skipped.push_back(name);
  }
  if (!p.error.empty()) return true;
  std::vector<char> bytes;
  if (!receiveBytes(c, bytes, from)) {
    p.error = "its piece did not arrive";
    return false;
  }
  try {
    p.piece = awc::decodeMeshPiece(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  } catch (const std::exception& e) {
    p.error = e.what();
  }
  return true;
}

// A rank's result: 1 and its finished blocks, or 0 and its error.
std::vector<char> resultOf(const std::string& error, const std::vector<char>& finished) {
  std::vector<char> out(1, error.empty() ? 1 : 0);
  const std::vector<char>& rest = error.empty() ? finished : std::vector<char>(error.begin(), error.end());
  out.insert(out.end(), rest.begin(), rest.end());
  return out;
}

} // namespace

awc::MeshPiece vtkAWCWriter::PieceOf(vtkPolyData* mesh, awc_vtk::SurfaceCells& totals,
                                     std::vector<std::string>& skipped, bool& float32Points) {
  awc_vtk::SurfaceCells surface = awc_vtk::surfaceCells(mesh);
  totals.numStrips += surface.numStrips;
  totals.stripTriangles += surface.stripTriangles;
  totals.droppedVertexCells += surface.droppedVertexCells;
  totals.droppedLineCells += surface.droppedLineCells;
  if (mesh->GetNumberOfPoints() > 0 && (!mesh->GetPoints() || mesh->GetPoints()->GetDataType() != VTK_FLOAT)) {
    float32Points = false;
  }
  const int64_t inputCells = surface.cells.numCells();
  std::vector<int64_t> sourceCell = surface.sourceCell;
  if (sourceCell.empty()) {
    sourceCell.resize(size_t(inputCells));
    for (int64_t c = 0; c < inputCells; ++c) sourceCell[size_t(c)] = c;
  }

  // Ghost cells are another rank's cells: that rank writes them.
  if (vtkUnsignedCharArray* ghosts = mesh->GetCellData()->GetGhostArray()) {
    awc::PolygonCells owned;
    std::vector<int64_t> ownedSource;
    for (int64_t c = 0; c < inputCells; ++c) {
      if (ghosts->GetValue(sourceCell[size_t(c)]) & vtkDataSetAttributes::DUPLICATECELL) continue;
      const auto& cells = surface.cells;
      owned.connectivity.insert(owned.connectivity.end(), cells.connectivity.begin() + cells.offsets[size_t(c)],
                                cells.connectivity.begin() + cells.offsets[size_t(c) + 1]);
      owned.offsets.push_back(int64_t(owned.connectivity.size()));
      ownedSource.push_back(sourceCell[size_t(c)]);
    }
    surface.cells = std::move(owned);
    sourceCell = std::move(ownedSource);
  }
  surface.sourceCell = sourceCell;

  awc::MeshPiece piece;
  piece.positions = awc_vtk::pointsAsDoubles(mesh->GetPoints());
  piece.cells = surface.cells;
  piece.arrays = this->CollectArrays(mesh, surface, skipped);
  // Which copies are ghosts is the pipeline's business, not the user's data.
  piece.arrays.erase(std::remove_if(piece.arrays.begin(), piece.arrays.end(), ghostArray), piece.arrays.end());
  const int64_t numPoints = int64_t(piece.positions.size() / 3);
  piece.globalPointIds = idsOf(mesh->GetPointData()->GetGlobalIds(), {}, numPoints);
  // A strip's triangles share its id: cells from strips are not matched by id.
  if (surface.numStrips == 0) {
    piece.globalCellIds = idsOf(mesh->GetCellData()->GetGlobalIds(), sourceCell, piece.cells.numCells());
  }
  if (vtkUnsignedCharArray* ghosts = mesh->GetPointData()->GetGhostArray()) {
    piece.ghostPoint.resize(size_t(numPoints));
    for (int64_t i = 0; i < numPoints; ++i) {
      piece.ghostPoint[size_t(i)] = (ghosts->GetValue(i) & vtkDataSetAttributes::DUPLICATEPOINT) ? 1 : 0;
    }
  }
  return piece;
}

int vtkAWCWriter::RequestDataInParallel(vtkInformation* request, vtkInformationVector** inputVector,
                                        vtkMultiProcessController* controller) {
  Internals& s = *this->Internal;
  s.ranks = controller->GetNumberOfProcesses();
  const int rank = controller->GetLocalProcessId();
  const size_t step = this->CurrentStep();
  const size_t total = this->StepCount();
  vtkDataObject* input = vtkDataObject::GetData(inputVector[0], 0);
  const double time = this->StepTime(input, step);
  const std::string where = awc::describeStep(int64_t(step), time);
  const std::string fileName = this->FileName ? this->FileName : "";

  // This rank's piece in the codec's terms (every rank converts its own),
  // or why there is none.
  RankPiece own;
  if (vtkPolyData* mesh = vtkPolyData::SafeDownCast(input)) {
    try {
      own.piece = this->PieceOf(mesh, own.totals, own.skipped, own.float32Points);
    } catch (const std::exception& e) {
      own.error = e.what();
    }
  } else {
    own.error = std::string("the input is ") + (input ? input->GetClassName() : "missing") +
                "; .awc files store surface meshes (vtkPolyData): apply Extract Surface first";
  }
  // To rank 0: its own piece as it is, the others' as bytes.  (ParaView's
  // data-object Gather marshals every piece through VTK's legacy format,
  // rank 0's too: 5.5 s a step for a million-vertex cloth on rank 0.)
  std::vector<RankPiece> received;
  bool gathered = true;
  if (rank == 0) {
    received.push_back(std::move(own));
    for (int r = 1; r < controller->GetNumberOfProcesses(); ++r) {
      received.emplace_back();
      gathered = receivePiece(controller, r, received.back()) && gathered;
    }
  } else {
    gathered = sendPiece(controller, own);
  }

  // Rank 0 merges and writes; its outcome goes to every rank.
  int failed = 0;
  std::string message;
  if (rank == 0) {
    try {
      if (!gathered || int(received.size()) != controller->GetNumberOfProcesses()) {
        throw awc::Error("the ranks' pieces could not be gathered on rank 0");
      }
      if (fileName.empty()) {
        throw awc::Error("no FileName set");
      }
      std::vector<awc::MeshPiece> pieces(received.size());
      awc_vtk::SurfaceCells totals;
      std::vector<std::string> skipped;
      bool float32Points = true;
      for (size_t r = 0; r < received.size(); ++r) {
        RankPiece& got = received[r];
        if (!got.error.empty()) {
          throw awc::Error(where + ", MPI rank " + std::to_string(r) + ": " + got.error);
        }
        pieces[r] = std::move(got.piece);
        totals.numStrips += got.totals.numStrips;
        totals.stripTriangles += got.totals.stripTriangles;
        totals.droppedVertexCells += got.totals.droppedVertexCells;
        totals.droppedLineCells += got.totals.droppedLineCells;
        float32Points = float32Points && got.float32Points;
        for (const std::string& name : got.skipped) {
          if (std::find(skipped.begin(), skipped.end(), name) == skipped.end()) skipped.push_back(name);
        }
      }
      awc::MeshPiece merged;
      try {
        merged = awc::mergePieces(pieces);
      } catch (const awc::Error& e) {
        throw awc::Error(where + ": the ranks' pieces are not one mesh (piece k is MPI rank k): " + e.what());
      }
      totals.cells = std::move(merged.cells);
      this->WriteStep(where, time, totals, merged.positions, merged.arrays, skipped, float32Points);
      if (!s.blocksOnRanks) {
        this->StepDone(request, step, total);
      }
    } catch (const std::exception& e) {
      failed = 1;
      message = fileName + ": " + e.what();
    }
  }
  // Whether the ranks encode blocks: rank 0 knows from the first step's mesh.
  int onRanks = 0;
  vtkMultiProcessStream merge;
  if (rank == 0) {
    onRanks = s.blocksOnRanks ? 1 : 0;
    merge << failed << onRanks;
  }
  if (!controller->Broadcast(merge, 0)) {
    failed = 1;
    message = fileName + ": rank 0's outcome of the merge did not arrive";
  } else if (rank != 0) {
    merge >> failed >> onRanks;
  }
  if (!failed && onRanks) {
    this->EncodeBlocksOnRanks(controller, step + 1 >= total, failed, message);
    if (!failed && rank == 0) {
      this->StepDone(request, step, total);  // at the last step, after the file is whole
    }
  }
  vtkMultiProcessStream outcome;
  if (rank == 0) {
    outcome << failed << this->NumberOfWrittenFrames << this->NumberOfWrittenSegments
            << static_cast<long long>(this->WrittenFileBytes) << static_cast<long long>(this->WrittenStaticBytes)
            << static_cast<long long>(this->WrittenCellBytes)
            << static_cast<long long>(this->WrittenParametricFrameBytes)
            << static_cast<long long>(this->WrittenHierarchyBytes) << message;
  }
  if (!controller->Broadcast(outcome, 0)) {
    failed = 1;
    message = fileName + ": rank 0's outcome of the write did not arrive";
  } else if (rank != 0) {
    long long bytes = 0, statics = 0, cells = 0, frame = 0, hierarchy = 0;
    outcome >> failed >> this->NumberOfWrittenFrames >> this->NumberOfWrittenSegments >> bytes >> statics >>
      cells >> frame >> hierarchy >> message;
    this->WrittenFileBytes = vtkTypeInt64(bytes);
    this->WrittenStaticBytes = vtkTypeInt64(statics);
    this->WrittenCellBytes = vtkTypeInt64(cells);
    this->WrittenParametricFrameBytes = vtkTypeInt64(frame);
    this->WrittenHierarchyBytes = vtkTypeInt64(hierarchy);
  }

  if (failed) {
    // Rank 0 reports it; the others keep the same message for their callers.
    this->StepFailed(request, message, rank == 0);
  } else if (rank != 0) {
    this->StepDone(request, step, total); // the file is rank 0's: only the step advances
  }
  return 1;
}

// Every rank: rank 0 sends each rank its blocks' share of the step; each
// encodes its blocks; each sends rank 0 its result (its error, or at the
// last step its blocks' figures and streams), from which rank 0 puts the
// file together.  `failed` and `message` are rank 0's outcome on rank 0.
void vtkAWCWriter::EncodeBlocksOnRanks(vtkMultiProcessController* controller, bool last, int& failed,
                                       std::string& message) {
  Internals& s = *this->Internal;
  const int rank = controller->GetLocalProcessId();
  const int ranks = controller->GetNumberOfProcesses();
  const std::string fileName = this->FileName ? this->FileName : "";
  std::string error;
  std::vector<char> bundle;
  if (rank == 0) {
    for (int r = 1; r < ranks; ++r) {
      if (!sendBytes(controller, s.blocksOnRanks->TakeBundle(r), r) && error.empty()) {
        error = "the blocks' share of MPI rank " + std::to_string(r) + " could not be sent";
      }
    }
    bundle = s.blocksOnRanks->TakeBundle(0);
  } else if (!receiveBytes(controller, bundle, 0)) {
    error = "this rank's share of the blocks did not arrive from rank 0";
  }
  std::vector<char> finished;
  try {
    if (!s.rankBlocks) {
      s.rankBlocks.reset(new awc_vtk::RankBlocks(fileName));
    }
    if (error.empty()) {
      s.rankBlocks->Take(bundle);
      if (last) {
        finished = s.rankBlocks->Finish(rank != 0);
      }
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  bundle = std::vector<char>{};
  if (rank != 0) {
    sendBytes(controller, resultOf(error, finished), 0);
    return;
  }
  std::string first = error.empty() ? "" : "MPI rank 0: " + error;
  std::vector<std::vector<char>> results(static_cast<size_t>(ranks));
  results[0] = std::move(finished);
  for (int r = 1; r < ranks; ++r) {
    std::vector<char> result;
    if (!receiveBytes(controller, result, r) || result.empty()) {
      if (first.empty()) first = "MPI rank " + std::to_string(r) + "'s result did not arrive";
    } else if (result[0] != 1) {
      if (first.empty()) first = "MPI rank " + std::to_string(r) + ": " + std::string(result.begin() + 1, result.end());
    } else {
      results[size_t(r)].assign(result.begin() + 1, result.end());
    }
  }
  try {
    if (first.empty() && last) {
      this->RecordWritten(&s.blocksOnRanks->Finish(results));
      this->NumberOfBlocksFromOtherRanks = s.blocksOnRanks->FromOtherRanks();
    }
  } catch (const std::exception& e) {
    first = e.what();
  }
  if (!first.empty()) {
    failed = 1;
    message = fileName + ": " + first;
  }
}
