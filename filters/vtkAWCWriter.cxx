#include "vtkAWCWriter.h"
#include "vtkAWCWriterInternals.h"

#include "vtkAWCArrayAdapter.h"
#include "vtkAWCBlocksOnRanks.h"
#include "vtkAWCMeshAdapter.h"
#include "vtkAWCSurfaceCells.h"

#include "awc/Encoder.h"
#include "awc/EncoderOptions.h"
#include "awc/Error.h"

#include "vtkCellData.h"
#include "vtkDataArraySelection.h"
#include "vtkDataObject.h"
#include "vtkCommand.h"
#include "vtkErrorCode.h"
#include "vtkOutputWindow.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMultiProcessController.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <exception>
#include <set>
#include <sstream>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkAWCWriter);

namespace {

// Index of the first cell that differs between two cell sets, or -1.
int64_t firstDifferentCell(const awc::PolygonCells& a, const awc::PolygonCells& b) {
  const int64_t n = std::min(a.numCells(), b.numCells());
  for (int64_t c = 0; c < n; ++c) {
    const int64_t begin = a.offsets[c], end = a.offsets[c + 1];
    if (b.offsets[c] != begin || b.offsets[c + 1] != end ||
        !std::equal(a.connectivity.begin() + begin, a.connectivity.begin() + end,
                    b.connectivity.begin() + begin)) {
      return c;
    }
  }
  return a.numCells() == b.numCells() ? -1 : n;
}

template <class A, class B>
bool sameArray(const A& a, const B& b) {
  return a.name == b.name && a.association == b.association;
}

} // namespace


vtkAWCWriter::vtkAWCWriter() : Internal(new Internals) {
  const awc::EncoderOptions defaults;
  // An RMSE target unless the caller sets a rate (docs/PARAVIEW.md, "Which
  // rate mode").
  this->RateMode = AUTOMATIC;
  this->BitsPerVertex = 0;
  this->TargetError = defaults.targetError;
  this->FrameMode = int(defaults.frameMode);
  this->KeyframeInterval = defaults.keyframeInterval;
  this->ReferenceBitsPerVertex = defaults.referenceBitsPerVertex;
  this->Anisotropic = defaults.transform.weights == awc::PredictorWeights::Anisotropic;
  this->SecondOrderPrediction = defaults.secondOrderPrediction;
  this->GroupSize = defaults.groupSize;
  this->ParametricBits = defaults.parametricBits;
  this->DetailScaleExponent = defaults.transform.scaleExponent;
  this->SpatialBlocks = defaults.blocks;
  this->ArrayErrorMode = int(defaults.arrays.mode);
  this->ArrayErrorTarget = defaults.arrays.target;
}

void vtkAWCWriter::AddSegmentStep(int step) {
  this->SegmentSteps.push_back(step);
  this->Modified();
}

void vtkAWCWriter::RemoveAllSegmentSteps() {
  if (!this->SegmentSteps.empty()) {
    this->SegmentSteps.clear();
    this->Modified();
  }
}

vtkAWCWriter::~vtkAWCWriter() {
  this->SetFileName(nullptr);
  this->SetArrayCodings(nullptr);
}

vtkDataArraySelection* vtkAWCWriter::GetPointDataArraySelection() {
  return this->Internal->pointSelection;
}

vtkDataArraySelection* vtkAWCWriter::GetCellDataArraySelection() {
  return this->Internal->cellSelection;
}

int vtkAWCWriter::FillInputPortInformation(int, vtkInformation* info) {
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataObject");
  return 1;
}

vtkTypeBool vtkAWCWriter::ProcessRequest(vtkInformation* request, vtkInformationVector** inputVector,
                                         vtkInformationVector* outputVector) {
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_INFORMATION())) {
    return this->RequestInformation(request, inputVector, outputVector);
  }
  if (request->Has(vtkStreamingDemandDrivenPipeline::REQUEST_UPDATE_EXTENT())) {
    return this->RequestUpdateExtent(request, inputVector, outputVector);
  }
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA())) {
    return this->RequestData(request, inputVector, outputVector);
  }
  return this->Superclass::ProcessRequest(request, inputVector, outputVector);
}

int vtkAWCWriter::RequestInformation(vtkInformation*, vtkInformationVector** inputVector,
                                     vtkInformationVector*) {
  // Write() marks the writer modified, so every write starts here afresh.
  Internals& s = *this->Internal;
  s.reset();
  s.timeSteps.clear();
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (this->WriteAllTimeSteps && inInfo->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS())) {
    const double* steps = inInfo->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
    s.timeSteps.assign(steps, steps + inInfo->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()));
  }
  return 1;
}

int vtkAWCWriter::RequestUpdateExtent(vtkInformation*, vtkInformationVector** inputVector,
                                      vtkInformationVector*) {
  const Internals& s = *this->Internal;
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (s.next < s.timeSteps.size()) {
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP(), s.timeSteps[s.next]);
  }
  // Serial: the codec needs the whole mesh, whatever the caller's piece.  In
  // parallel: this rank's piece, which rank 0 merges with the others'.
  const bool parallel = this->NumberOfPieces > 1;
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), parallel ? this->Piece : 0);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), parallel ? this->NumberOfPieces : 1);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  return 1;
}


// The arrays of one step the writer keeps (the selection, numeric arrays
// only), cell data following the kept cells; `skipped` names the others.
std::vector<awc::DataArray> vtkAWCWriter::CollectArrays(vtkPolyData* mesh, const awc_vtk::SurfaceCells& surface,
                                                       std::vector<std::string>& skipped) {
  Internals& s = *this->Internal;
  std::vector<awc::DataArray> arrays;
  auto collect = [&](vtkFieldData* data, awc::Association association, vtkDataArraySelection* selection,
                     const std::vector<int64_t>& tupleIds) {
    for (int i = 0; i < data->GetNumberOfArrays(); ++i) {
      vtkAbstractArray* array = data->GetAbstractArray(i);
      const char* name = array->GetName();
      if (this->ChooseArraysToWrite && (!name || !selection->ArrayIsEnabled(name))) {
        continue;
      }
      awc::DataArray converted;
      if (awc_vtk::toCodecArray(array, association, tupleIds, converted)) {
        arrays.push_back(std::move(converted));
      } else {
        skipped.push_back(name ? name : "(unnamed)");
      }
    }
  };
  collect(mesh->GetPointData(), awc::Association::Point, s.pointSelection, {});
  collect(mesh->GetCellData(), awc::Association::Cell, s.cellSelection, surface.sourceCell);
  return arrays;
}

// The first step: what is dropped is said once, the encoder opens on this
// step's mesh (the parametric frame) and arrays, and codes it.
void vtkAWCWriter::StartSeries(const std::string& where, double time, const awc_vtk::SurfaceCells& surface,
                               std::vector<double>& positions, std::vector<awc::DataArray>& arrays,
                               const std::vector<std::string>& skipped, bool float32Points) {
  Internals& s = *this->Internal;
  if (surface.cells.numCells() == 0) {
    std::ostringstream m;
    m << where << " has no polygons (" << surface.droppedVertexCells << " vertex and " << surface.droppedLineCells
      << " line cells); .awc files store surfaces";
    throw awc::Error(m.str());
  }
  if (surface.numStrips > 0) {
    vtkWarningMacro("AWC writer: " << surface.numStrips << " triangle strip(s) written as " << surface.stripTriangles
                                   << " triangles.");
  }
  if (surface.droppedVertexCells + surface.droppedLineCells > 0) {
    vtkWarningMacro("AWC writer: " << surface.droppedVertexCells << " vertex and " << surface.droppedLineCells
                                   << " line cells are not part of a surface and are not written.");
  }
  if (!skipped.empty()) {
    std::string names;
    for (const std::string& n : skipped) {
      names += (names.empty() ? "" : ", ") + n;
    }
    vtkWarningMacro("AWC writer: arrays that are not numeric or have no name are not written: " << names);
  }
  for (const awc::DataArray& a : arrays) {
    s.fields.push_back(awc::fieldInfoOf(a));
  }
  const int64_t numPoints = int64_t(positions.size() / 3);
  awc::EncoderOptions options = this->CodecOptions();
  options.float32Points = float32Points;
  s.numPoints = numPoints;
  // Under MPI the ranks encode the blocks (rank 0 only cuts, stores the
  // seams and puts the file together): the same bytes as one process.
  if (const int blocks = awc::resolvedBlocks(options, numPoints); s.ranks > 1 && blocks > 1) {
    s.blocksOnRanks.reset(new awc_vtk::BlocksOnRanks(this->FileName, positions.data(), numPoints, surface.cells,
                                                     options, s.fields, blocks, s.ranks));
    s.rankBlocks.reset(new awc_vtk::RankBlocks(this->FileName));
    s.blocksOnRanks->AddFrame(time, positions.data(), arrays);
    s.keepCells(surface.cells);
    return;
  }
  s.encoder.reset(new awc::Encoder);
  s.encoder->open(this->FileName, positions.data(), numPoints, surface.cells, options, s.fields);
  s.keepCells(surface.cells);
  s.ahead.addFrame(*s.encoder, time, std::move(positions), std::move(arrays));
}

// A later step: on the previous step's mesh, or a new segment where the
// mesh changes (or the user asked for one); the first step's arrays (a new
// one is dropped, a missing one keeps its values), each said once.
void vtkAWCWriter::ContinueSeries(const std::string& where, double time, const awc_vtk::SurfaceCells& surface,
                                  std::vector<double>& positions, std::vector<awc::DataArray>& arrays) {
  Internals& s = *this->Internal;
  const int64_t numPoints = int64_t(positions.size() / 3);
  if (!s.encoder && !s.blocksOnRanks) {
    throw awc::Error(where + ": the write was not started at the first step");
  }
  if (numPoints == 0) {
    throw awc::Error(where + " has no points (an empty step: is a file of the series missing?)");
  }
  // A step on the previous cells carries none of its own (RequestData
  // compared them in place); a new segment on them takes a copy, since
  // the encoder's own are what it replaces.
  const awc::PolygonCells& previous = s.segmentCells();
  const awc::PolygonCells& cells = surface.sameAsPrevious ? previous : surface.cells;
  const bool refuse = this->ChangingMesh == REFUSE_CHANGING_MESH;
  const std::string advice = "; set ChangingMesh to 'New segment' to write a series whose mesh changes";
  bool changed = numPoints != s.numPoints;
  if (changed && refuse) {
    throw awc::Error(where + " has " + std::to_string(numPoints) + " points, the previous step " +
                     std::to_string(s.numPoints) + advice);
  }
  if (const int64_t c = changed || surface.sameAsPrevious ? -1 : firstDifferentCell(previous, cells); c >= 0) {
    changed = true;
    if (refuse) {
      const std::string counts = cells.numCells() == previous.numCells()
        ? ""
        : " (" + std::to_string(cells.numCells()) + " cells, the previous step " +
          std::to_string(previous.numCells()) + ")";
      throw awc::Error("connectivity changes at " + where + ": cell " + std::to_string(c) +
                       " differs from the previous step" + counts + advice);
    }
  }
  const int step = int(s.next);
  const bool asked = std::find(this->SegmentSteps.begin(), this->SegmentSteps.end(), step) != this->SegmentSteps.end();
  if ((changed || asked) && s.blocksOnRanks) {
    throw awc::Error("spatial blocks: the mesh changes at " + where + " (" + std::to_string(numPoints) +
                     " points); a file of " + std::to_string(s.blocksOnRanks->numBlocks()) +
                     " spatial blocks holds one mesh for the whole run: write it with one block");
  }
  if (changed || asked) {
    if (cells.numCells() == 0) {
      throw awc::Error(where + " has no polygons; .awc files store surfaces");
    }
    const awc::PolygonCells next = cells;  // `cells` may be the encoder's, which this replaces
    // A segment the user asked for re-parametrizes on this step's shape;
    // one the mesh change forces may keep the previous parametric frame
    // (where the new mesh continues the old one: a tear, a cut).
    s.ahead.wait();  // the previous step's frame, and its error
    s.encoder->startSegment(positions.data(), numPoints, next, !asked);
    s.keepCells(next);
    s.numPoints = numPoints;
  }
  std::vector<awc::DataArray> kept;
  for (awc::DataArray& a : arrays) {
    const auto f = std::find_if(s.fields.begin(), s.fields.end(), [&](const auto& g) { return sameArray(g, a); });
    if (f == s.fields.end() || f->type != a.type || f->components != a.components) {
      const awc::FieldInfo info = awc::fieldInfoOf(a);
      if (s.extraWarned.insert(awc::describeArray(info)).second) {
        vtkWarningMacro("AWC writer: " << awc::describeArray(info) << " at " << where
                                       << (f == s.fields.end() ? " is not in the first step"
                                                               : " changed its type or components")
                                       << "; it is not written.");
      }
      continue;
    }
    kept.push_back(std::move(a));
  }
  for (const awc::FieldInfo& f : s.fields) {
    const bool present = std::any_of(kept.begin(), kept.end(), [&](const auto& a) { return sameArray(f, a); });
    if (!present && s.missingWarned.insert(awc::describeArray(f)).second) {
      vtkWarningMacro("AWC writer: " << awc::describeArray(f) << " is missing from " << where
                                     << "; readers show its previous values there.");
    }
  }
  if (s.blocksOnRanks) {
    s.blocksOnRanks->AddFrame(time, positions.data(), kept);
  } else {
    s.ahead.addFrame(*s.encoder, time, std::move(positions), std::move(kept));
  }
}

void vtkAWCWriter::WriteStep(const std::string& where, double time, const awc_vtk::SurfaceCells& surface,
                             std::vector<double>& positions, std::vector<awc::DataArray>& arrays,
                             const std::vector<std::string>& skipped, bool float32Points) {
  if (this->Internal->next == 0) {
    this->StartSeries(where, time, surface, positions, arrays, skipped, float32Points);
  } else {
    this->ContinueSeries(where, time, surface, positions, arrays);
  }
}

void vtkAWCWriter::StepDone(vtkInformation* request, size_t step, size_t total) {
  Internals& s = *this->Internal;
  s.next = step + 1;
  if (s.next < total) {
    // The frames coded so far: this step's is still on its way (EncodeAhead;
    // those before it are done).
    this->UpdateProgress(double(s.encoder ? step : step + 1) / double(total));
    request->Set(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING(), 1);
    return;
  }
  request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
  if (s.encoder) { // in parallel, only rank 0 has one
    this->UpdateProgress(double(step) / double(total));
    s.ahead.wait();  // the last step's frame, and its error
    this->RecordWritten(&s.encoder->finish());
  }
  this->UpdateProgress(1.0);
  s.reset();
}

void vtkAWCWriter::RecordWritten(const awc::EncoderStats* stats) {
  this->NumberOfWrittenFrames = stats ? int(stats->frames.size()) : 0;
  this->NumberOfWrittenSegments = stats ? int(stats->segments.size()) : 0;
  this->WrittenFileBytes = stats ? vtkTypeInt64(stats->fileBytes) : 0;
  this->WrittenStaticBytes = stats ? vtkTypeInt64(stats->staticBytes) : 0;
  this->WrittenCellBytes = stats ? vtkTypeInt64(stats->connectivityBytes) : 0;
  this->WrittenParametricFrameBytes = stats ? vtkTypeInt64(stats->parametricGeometryBytes) : 0;
  this->WrittenHierarchyBytes = stats ? vtkTypeInt64(stats->hierarchyBytes) : 0;
}

void vtkAWCWriter::StepFailed(vtkInformation* request, const std::string& message, bool report) {
  request->Remove(vtkStreamingDemandDrivenPipeline::CONTINUE_EXECUTING());
  this->SetErrorCode(vtkErrorCode::UserError);
  this->RecordWritten(nullptr);
  this->NumberOfBlocksFromOtherRanks = 0;
  this->Internal->reset();
  if (report) {
    this->ReportWriteError(message);
  } else {
    this->ErrorMessage = message;
  }
}

size_t vtkAWCWriter::CurrentStep() const {
  return this->Internal->next;
}

size_t vtkAWCWriter::StepCount() const {
  return std::max<size_t>(1, this->Internal->timeSteps.size());
}

double vtkAWCWriter::StepTime(vtkDataObject* input, size_t step) const {
  const Internals& s = *this->Internal;
  double time = s.timeSteps.empty() ? 0.0 : s.timeSteps[step];
  if (input && input->GetInformation()->Has(vtkDataObject::DATA_TIME_STEP())) {
    time = input->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP());
  }
  return time;
}

int vtkAWCWriter::RequestData(vtkInformation* request, vtkInformationVector** inputVector,
                              vtkInformationVector*) {
  Internals& s = *this->Internal;
  this->SetErrorCode(vtkErrorCode::NoError);
  if (s.next == 0) {
    this->ErrorMessage.clear();
    this->NumberOfBlocksFromOtherRanks = 0;
  }
  const std::string fileName = this->FileName ? this->FileName : "";
  if (this->NumberOfPieces > 1) {
    // Checked alike on every rank, before anything collective.
    vtkMultiProcessController* controller = vtkMultiProcessController::GetGlobalController();
    const int ranks = controller ? controller->GetNumberOfProcesses() : 1;
    const int rank = controller ? controller->GetLocalProcessId() : 0;
    if (ranks != this->NumberOfPieces || rank != this->Piece) {
      this->StepFailed(request,
                       fileName + ": NumberOfPieces " + std::to_string(this->NumberOfPieces) + " and Piece " +
                         std::to_string(this->Piece) + " do not match this process, MPI rank " +
                         std::to_string(rank) + " of " + std::to_string(ranks),
                       true);
      return 1;
    }
    return this->RequestDataInParallel(request, inputVector, controller);
  }

  const size_t step = s.next;
  vtkDataObject* input = vtkDataObject::GetData(inputVector[0], 0);
  const double time = this->StepTime(input, step);
  const std::string where = awc::describeStep(int64_t(step), time);
  try {
    if (fileName.empty()) {
      throw awc::Error("no FileName set");
    }
    vtkPolyData* mesh = vtkPolyData::SafeDownCast(input);
    if (!mesh) {
      throw awc::Error(std::string("the input is ") + (input ? input->GetClassName() : "missing") +
                       "; .awc files store surface meshes (vtkPolyData): apply Extract Surface first");
    }
    // A later step on the same cells is checked in place, not copied.
    awc_vtk::SurfaceCells surface;
    if (s.next > 0 && (s.encoder || s.blocksOnRanks) && awc_vtk::keepsTheSameCells(mesh, s.segmentCells())) {
      surface.sameAsPrevious = true;
    } else {
      surface = awc_vtk::surfaceCells(mesh);
    }
    std::vector<double> positions = awc_vtk::pointsAsDoubles(mesh->GetPoints());
    std::vector<std::string> skipped;
    std::vector<awc::DataArray> arrays = this->CollectArrays(mesh, surface, skipped);
    this->WriteStep(where, time, surface, positions, arrays, skipped,
                    mesh->GetPoints() && mesh->GetPoints()->GetDataType() == VTK_FLOAT);
    this->StepDone(request, step, this->StepCount());
  } catch (const std::exception& e) {
    // awc::Error names the file, section or step; anything else (out of
    // memory, ...) must not unwind through the pipeline either.
    this->StepFailed(request, fileName + ": " + e.what(), true);
  }
  // 1, not 0, even after a failure: a failed RequestData makes the executive
  // print the whole request (a vtkInformation dump) after the message.  The
  // failure is in GetErrorCode(), Write()'s result and ErrorMessage.
  return 1;
}

void vtkAWCWriter::ReportWriteError(const std::string& message) {
  this->ErrorMessage = message;
  // As vtkErrorMacro does, observers (ParaView's, a test's) get the text;
  // without one it is printed as one line, not with a source file and line.
  if (this->HasObserver(vtkCommand::ErrorEvent)) {
    this->InvokeEvent(vtkCommand::ErrorEvent, const_cast<char*>(message.c_str()));
  } else if (vtkObject::GetGlobalWarningDisplay()) {
    vtkOutputWindowDisplayErrorText(("AWC writer: " + message + "\n").c_str());
  }
}

void vtkAWCWriter::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n"
     << indent << "WriteAllTimeSteps: " << this->WriteAllTimeSteps << "\n"
     << indent << "RateMode: " << this->RateMode << "\n"
     << indent << "BitsPerVertex: " << this->BitsPerVertex << "\n"
     << indent << "TargetError: " << this->TargetError << "\n"
     << indent << "FrameMode: " << this->FrameMode << "\n"
     << indent << "KeyframeInterval: " << this->KeyframeInterval << "\n"
     << indent << "ChangingMesh: " << this->ChangingMesh << "\n"
     << indent << "SegmentSteps: " << this->SegmentSteps.size() << "\n"
     << indent << "ReferenceBitsPerVertex: " << this->ReferenceBitsPerVertex << "\n"
     << indent << "Anisotropic: " << this->Anisotropic << "\n"
     << indent << "SecondOrderPrediction: " << this->SecondOrderPrediction << "\n"
     << indent << "GroupSize: " << this->GroupSize << "\n"
     << indent << "ParametricBits: " << this->ParametricBits << "\n"
     << indent << "DetailScaleExponent: " << this->DetailScaleExponent << "\n"
     << indent << "SpatialBlocks: " << this->SpatialBlocks << "\n"
     << indent << "ChooseArraysToWrite: " << this->ChooseArraysToWrite << "\n"
     << indent << "ArrayErrorMode: " << this->ArrayErrorMode << "\n"
     << indent << "ArrayErrorTarget: " << this->ArrayErrorTarget << "\n"
     << indent << "LosslessArrays: " << this->LosslessArrays << "\n"
     << indent << "ArrayCodings: " << (this->ArrayCodings ? this->ArrayCodings : "") << "\n"
     << indent << "NumberOfPieces: " << this->NumberOfPieces << "\n"
     << indent << "Piece: " << this->Piece << "\n";
}
