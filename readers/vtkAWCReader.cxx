#include "vtkAWCReader.h"
#include "vtkAWCReaderInternals.h"

#include "vtkAWCArrayAdapter.h"

#include "awc/Decoder.h"
#include "awc/Error.h"

#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIdTypeArray.h"
#include "vtkIntArray.h"
#include "vtkUnsignedCharArray.h"
#include "vtkDataSetAttributes.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkAWCReader);

namespace {

template <typename ArrayT, typename T>
void addValue(vtkFieldData* field, const char* name, T value) {
  vtkNew<ArrayT> array;
  array->SetName(name);
  array->SetNumberOfValues(1);
  array->SetValue(0, value);
  field->AddArray(array);
}

std::string describeBudget(int mode, double bitsPerVertex, double target) {
  std::ostringstream s;
  switch (mode) {
  case vtkAWCReader::BITS_PER_VERTEX: s << bitsPerVertex << " bits per vertex"; break;
  case vtkAWCReader::RELATIVE_RMSE: s << "relative RMSE <= " << target; break;
  case vtkAWCReader::KG_ERROR: s << "KG error <= " << target << " %"; break;
  case vtkAWCReader::MAX_ERROR: s << "relative max error <= " << target; break;
  default: s << "full (everything stored)"; break;
  }
  return s.str();
}

// x rounded up to `digits` significant digits (3.99961 -> 4, 2.96104 -> 2.97
// with 3): a figure for a person that stays an upper bound.
double roundUp(double x, int digits) {
  if (!(x > 0) || !std::isfinite(x)) {
    return x;
  }
  const double unit = std::pow(10.0, std::floor(std::log10(x)) - (digits - 1));
  return std::ceil(x / unit - 1e-9) * unit;
}

// The codec reports a bound that does not exist (nothing read, a cut array
// stream) as infinity; field data says NaN, which ParaView's Information
// panel shows as no range and a plot as a gap (a lone infinity shows as
// "[1e+299, Infinity]").
double boundOrNaN(double bound) {
  return std::isinf(bound) ? std::numeric_limits<double>::quiet_NaN() : bound;
}

// DriftInfo: whether the budget makes P-frames drift, in words short enough
// for the Properties panel's default width.  `reference` is the file's
// reference budget, 0 without P-frames.  An error target picks the bits of
// each frame when it is read, so only the step's AWCDrift can tell.
std::string describeDrift(int mode, double bitsPerVertex, double reference) {
  std::ostringstream s;
  const double shown = roundUp(reference, 3);
  if (!(reference > 0)) {
    s << "no (I-frames only)";
  } else if (mode == vtkAWCReader::FULL) {
    s << "no (full budget)";
  } else if (mode != vtkAWCReader::BITS_PER_VERTEX) {
    s << "per step (AWCDrift)";
  } else if (bitsPerVertex < reference) {
    s << "yes (below " << shown << " bpv)";
  } else {
    s << "no (drifts below " << shown << " bpv)";
  }
  return s.str();
}

// Step index for a requested time: the last step at or before it (within
// rounding), the first step for earlier times.
// The step at or before t (times outside the run clamp to its ends, as
// ParaView's own readers do); t must not be NaN.
int64_t snapToStep(const std::vector<double>& times, double t) {
  if (t <= times.front()) return 0;
  if (t >= times.back()) return int64_t(times.size()) - 1;
  const double tolerance = 1e-9 * std::max(1.0, std::fabs(t));
  const auto after = std::upper_bound(times.begin(), times.end(), t + tolerance);
  return after == times.begin() ? 0 : int64_t(after - times.begin()) - 1;
}

} // namespace

static_assert(vtkAWCReader::FULL == int(awc::Budget::Full) &&
                vtkAWCReader::BITS_PER_VERTEX == int(awc::Budget::BitsPerVertex) &&
                vtkAWCReader::RELATIVE_RMSE == int(awc::Budget::RelativeRmse) &&
                vtkAWCReader::KG_ERROR == int(awc::Budget::KGError) &&
                vtkAWCReader::MAX_ERROR == int(awc::Budget::MaxError),
              "vtkAWCReader::BudgetModes must match awc::Budget::Kind");

vtkAWCReader::vtkAWCReader() : Internal(new Internals) {
  this->SetNumberOfInputPorts(0);
  this->ReferenceMemoryMB = int(awc::Decoder::kDefaultReferenceMemory >> 20);
  // Toggling an array re-executes the reader, as for VTK's XML readers.
  Internals& s = *this->Internal;
  s.selectionObserver->SetClientData(this);
  s.selectionObserver->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
    static_cast<vtkAWCReader*>(self)->Modified();
  });
  s.pointSelection->AddObserver(vtkCommand::ModifiedEvent, s.selectionObserver);
  s.cellSelection->AddObserver(vtkCommand::ModifiedEvent, s.selectionObserver);
}

vtkDataArraySelection* vtkAWCReader::GetPointDataArraySelection() {
  return this->Internal->pointSelection;
}
vtkDataArraySelection* vtkAWCReader::GetCellDataArraySelection() {
  return this->Internal->cellSelection;
}
int vtkAWCReader::GetNumberOfPointArrays() {
  return this->Internal->pointSelection->GetNumberOfArrays();
}
const char* vtkAWCReader::GetPointArrayName(int index) {
  return this->Internal->pointSelection->GetArrayName(index);
}
int vtkAWCReader::GetPointArrayStatus(const char* name) {
  return this->Internal->pointSelection->ArrayIsEnabled(name);
}
void vtkAWCReader::SetPointArrayStatus(const char* name, int status) {
  this->Internal->pointSelection->SetArraySetting(name, status);
}
int vtkAWCReader::GetNumberOfCellArrays() {
  return this->Internal->cellSelection->GetNumberOfArrays();
}
const char* vtkAWCReader::GetCellArrayName(int index) {
  return this->Internal->cellSelection->GetArrayName(index);
}
int vtkAWCReader::GetCellArrayStatus(const char* name) {
  return this->Internal->cellSelection->ArrayIsEnabled(name);
}
void vtkAWCReader::SetCellArrayStatus(const char* name, int status) {
  this->Internal->cellSelection->SetArraySetting(name, status);
}

vtkAWCReader::~vtkAWCReader() {
  this->SetFileName(nullptr);
}

const char* vtkAWCReader::GetDriftStatus() {
  // From the budget and the file's reference, not from the step last read:
  // ParaView asks for information properties before it updates the data, so
  // a step's status would show in the panel one step late.
  Internals& s = *this->Internal;
  s.driftStatus =
    s.decoder ? describeDrift(this->BudgetMode, this->BitsPerVertex, this->ReferenceBitsPerVertex) : "";
  return s.driftStatus.c_str();
}
const char* vtkAWCReader::GetFrameType() {
  return this->Internal->frameType.c_str();
}

int vtkAWCReader::CanReadFile(const char* fileName) {
  return fileName && awc::looksLikeAwcFile(fileName) ? 1 : 0;
}

int vtkAWCReader::RequestInformation(vtkInformation*, vtkInformationVector**,
                                     vtkInformationVector* outputVector) {
  Internals& s = *this->Internal;
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  this->NumberOfTimeSteps = 0;
  this->BitsPerVertexRange[0] = this->BitsPerVertexRange[1] = 0.0;
  this->ReferenceBitsPerVertex = 0.0;
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
  if (!this->FileName || !*this->FileName) {
    vtkErrorMacro("AWC reader: no FileName set.");
    return 0;
  }
  try {
    s.open(this->FileName);
  } catch (const std::exception& e) {
    vtkErrorMacro("AWC reader: " << e.what());
    return 0;
  }

  const awc::Decoder& d = *s.decoder;
  // List the file's arrays, keeping the user's choices for names seen
  // before (a new array starts enabled).
  for (const awc::FieldInfo& f : d.fields()) {
    vtkDataArraySelection* selection =
      f.association == awc::Association::Point ? s.pointSelection.Get() : s.cellSelection.Get();
    if (!selection->ArrayExists(f.name.c_str())) {
      selection->AddArray(f.name.c_str(), true);
    }
  }
  const std::vector<double>& times = d.times();
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), times.data(), int(times.size()));
  const double range[2] = {times.front(), times.back()};
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  outInfo->Set(CAN_HANDLE_PIECE_REQUEST(), 1);

  this->NumberOfTimeSteps = int(times.size());
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    this->BitsPerVertexRange[1] = std::max(this->BitsPerVertexRange[1], d.storedBitsPerVertex(i));
    // A frame another frame refers to: one before a P- or B-frame, or a
    // predicted frame itself (a B-frame's later reference comes after it).
    if (d.frameType(i) != 'I' || (i + 1 < d.numFrames() && d.frameType(i + 1) != 'I')) {
      this->ReferenceBitsPerVertex = std::max(this->ReferenceBitsPerVertex, d.referenceBitsPerVertex(i));
    }
  }
  // The slider's top: the largest stored rate rounded up (a file written at
  // 4 bits per vertex stores 3.99961), so that it still reads everything.
  this->BitsPerVertexRange[1] = roundUp(this->BitsPerVertexRange[1], 2);
  return 1;
}

int vtkAWCReader::RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector) {
  Internals& s = *this->Internal;
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkPolyData* output = vtkPolyData::GetData(outInfo);
  if (!this->FileName || !*this->FileName) {
    vtkErrorMacro("AWC reader: no FileName set.");
    return 0;
  }

  try {
    s.open(this->FileName); // no-op unless an error closed it or the file changed
    const std::vector<double>& times = s.decoder->times();
    const bool timed = outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()) != 0;
    const double requested = timed ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()) : 0.0;
    if (timed && std::isnan(requested)) {
      vtkErrorMacro(<< this->FileName << ": time NaN requested; the file's time steps run from t = "
                    << awc::formatNumber(times.front()) << " to " << awc::formatNumber(times.back()));
      return 0;
    }
    const int64_t step = timed ? snapToStep(times, requested) : 0;
    output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), times[size_t(step)]);

    // Under MPI each rank asks for its piece: of a file of spatial blocks,
    // its share of whole blocks; of one block, piece 0 holds it all.
    const int piece = outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())
      ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())
      : 0;
    const int pieces = outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES())
      ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES())
      : 1;
    const bool byBlocks = s.decoder->numBlocks() > 1 && pieces > 1;
    if (!byBlocks && piece > 0) {
      return 1;
    }

    awc::Budget budget;
    budget.kind = awc::Budget::Kind(this->BudgetMode);
    budget.value = this->BudgetMode == BITS_PER_VERTEX ? this->BitsPerVertex
      : this->BudgetMode == FULL                       ? 0.0
                                                       : this->TargetError;
    awc::Decoder& d = *s.decoder;
    const std::vector<awc::FieldInfo>& fields = d.fields();
    std::vector<bool> selected(fields.size());
    for (size_t k = 0; k < fields.size(); ++k) {
      const awc::FieldInfo& f = fields[k];
      selected[k] = (f.association == awc::Association::Point ? s.pointSelection.Get() : s.cellSelection.Get())
                      ->ArrayIsEnabled(f.name.c_str()) != 0;
      d.setFieldBudget(k, this->FieldBitsPerValue);
    }
    d.setFieldSelection(selected);
    d.setReferenceMemory(uint64_t(this->ReferenceMemoryMB) << 20);
    // A segment's first step builds its static part first (seconds at a
    // million points): ParaView's progress bar follows its stages.
    d.setProgressReport([this](double fraction, const char* stage) {
      const std::string text = std::string("AWC start-up: ") + stage;
      this->SetProgressText(text.c_str());
      this->UpdateProgress(0.9 * fraction);
    });
    s.stepArrays.clear();
    d.setArrayDestination([&s](size_t j, const awc::DataArray& described) -> void* {
      if (s.stepArrays.size() <= j) s.stepArrays.resize(j + 1);
      s.stepArrays[j] = awc_vtk::makeVTKArray(described);
      return s.stepArrays[j]->GetVoidPointer(0);
    });
    if (byBlocks) {
      const int ghostLevels =
        outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS())
          ? std::clamp(outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS()), 0, 16)
          : 0;
      if (!s.readPiece(step, budget, piece, pieces, ghostLevels)) {
        return 1;
      }
    } else {
      d.frame(step, budget, s.frame);
      s.loadStatic(step);
    }
    d.setProgressReport({});
    this->SetProgressText(nullptr);
    const awc::DecodedFrame& f = s.frame;
    const int64_t numPoints = int64_t(f.positions.size() / 3);

    // Points in the precision the writer's input had (format 7; double
    // before): a float series stays float in memory and in `awc decode`'s
    // .vtp files.
    vtkSmartPointer<vtkDataArray> coordinates;
    // Rounding to float32 moves a vertex by at most sqrt(3) x its largest
    // coordinate x 2^-24: the reported bounds grow by that much.
    double rounding = 0;
    if (d.options().float32Points) {
      vtkNew<vtkFloatArray> c;
      c->SetNumberOfComponents(3);
      awc_vtk::sizeLarge(c, numPoints);
      double largest = 0;
      float* xyz = c->GetPointer(0);  // once: a call into VTK per value was 5 % of a small step
      for (size_t k = 0; k < f.positions.size(); ++k) {
        xyz[k] = float(f.positions[k]);
        largest = std::max(largest, std::fabs(f.positions[k]));
      }
      rounding = std::sqrt(3.0) * std::ldexp(largest, -24);
      coordinates = c;
    } else {
      vtkNew<vtkDoubleArray> c;
      c->SetNumberOfComponents(3);
      awc_vtk::sizeLarge(c, numPoints);
      std::copy(f.positions.begin(), f.positions.end(), c->GetPointer(0));
      coordinates = c;
    }
    vtkNew<vtkPoints> points;
    points->SetData(coordinates);
    output->SetPoints(points);
    output->SetPolys(byBlocks ? s.piecePolys : s.polys);
    if (byBlocks) {
      // The user's indices: downstream filters match seams between ranks by them.
      vtkNew<vtkIdTypeArray> pointIds, cellIds;
      pointIds->SetName("GlobalIds");
      awc_vtk::sizeLarge(pointIds, int64_t(s.layout.pointIds.size()));
      std::copy(s.layout.pointIds.begin(), s.layout.pointIds.end(), pointIds->GetPointer(0));
      cellIds->SetName("GlobalCellIds");
      awc_vtk::sizeLarge(cellIds, int64_t(s.layout.cellIds.size()));
      std::copy(s.layout.cellIds.begin(), s.layout.cellIds.end(), cellIds->GetPointer(0));
      output->GetPointData()->SetGlobalIds(pointIds);
      output->GetCellData()->SetGlobalIds(cellIds);
      // Ghost levels asked for: the other pieces' cells around this one and
      // the points they own, as VTK marks them.
      if (!s.layout.ghostPoint.empty()) {
        vtkNew<vtkUnsignedCharArray> pointGhosts, cellGhosts;
        pointGhosts->SetName(vtkDataSetAttributes::GhostArrayName());
        cellGhosts->SetName(vtkDataSetAttributes::GhostArrayName());
        pointGhosts->SetNumberOfValues(vtkIdType(s.layout.ghostPoint.size()));
        cellGhosts->SetNumberOfValues(vtkIdType(s.layout.ghostCell.size()));
        for (size_t k = 0; k < s.layout.ghostPoint.size(); ++k)
          pointGhosts->SetValue(vtkIdType(k), s.layout.ghostPoint[k] ? vtkDataSetAttributes::DUPLICATEPOINT : 0);
        for (size_t k = 0; k < s.layout.ghostCell.size(); ++k)
          cellGhosts->SetValue(vtkIdType(k), s.layout.ghostCell[k] ? vtkDataSetAttributes::DUPLICATECELL : 0);
        output->GetPointData()->AddArray(pointGhosts);
        output->GetCellData()->AddArray(cellGhosts);
        output->GetInformation()->Set(vtkDataObject::DATA_NUMBER_OF_GHOST_LEVELS(), s.layout.ghostLevels);
      }
    }

    vtkNew<vtkDoubleArray> arrayBounds;
    vtkNew<vtkIntArray> arrayDrift;
    arrayBounds->SetName("AWCArrayMaxErrorBound");
    arrayDrift->SetName("AWCArrayDrift");
    const int numArrays = int(f.arrays.size());
    arrayBounds->SetNumberOfComponents(std::max(1, numArrays));
    arrayDrift->SetNumberOfComponents(std::max(1, numArrays));
    arrayBounds->SetNumberOfTuples(numArrays > 0 ? 1 : 0);
    arrayDrift->SetNumberOfTuples(numArrays > 0 ? 1 : 0);
    for (int k = 0; k < numArrays; ++k) {
      const awc::DataArray& a = f.arrays[size_t(k)];
      (a.association == awc::Association::Point ? static_cast<vtkFieldData*>(output->GetPointData())
                                                : output->GetCellData())
        ->AddArray(s.stepArrays[size_t(k)]);
      arrayBounds->SetComponentName(k, a.name.c_str());
      arrayDrift->SetComponentName(k, a.name.c_str());
      arrayBounds->SetComponent(0, k, boundOrNaN(f.fieldReports[size_t(k)].maxErrorBound));
      arrayDrift->SetComponent(0, k, f.fieldReports[size_t(k)].drift ? 1 : 0);
    }
    s.stepArrays.clear();  // the output holds them now

    // Field data: the figures of this step a user plots against time (Plot
    // Global Variables Over Time), and nothing else, since ParaView lists
    // every field array for colouring.  The budget is the reader's own
    // properties, the step's frame type an information property
    // (FrameTypeInfo).
    vtkFieldData* field = output->GetFieldData();
    addValue<vtkDoubleArray>(field, "AWCBitsPerVertex", f.bitsPerVertex);
    addValue<vtkDoubleArray>(field, "AWCDiagonal", d.diagonal());
    const double roundingRelative = rounding / d.diagonal();
    addValue<vtkDoubleArray>(field, "AWCRelativeRMSEBound", boundOrNaN(f.rmseBound + roundingRelative));
    addValue<vtkDoubleArray>(field, "AWCRelativeMaxErrorBound", boundOrNaN(f.maxErrorBound + roundingRelative));
    // The KG bound is the RMSE bound over the spread: it grows in proportion.
    const double kg = f.rmseBound > 0 ? f.kgBound * (1 + roundingRelative / f.rmseBound) : f.kgBound;
    addValue<vtkDoubleArray>(field, "AWCKGErrorBound", boundOrNaN(kg));
    addValue<vtkIntArray>(field, "AWCDrift", f.drift ? 1 : 0);
    if (numArrays > 0) {
      field->AddArray(arrayBounds);
      field->AddArray(arrayDrift);
    }

    s.frameType = std::string(1, d.frameType(step));
    if (f.drift && !s.driftWarned) {
      // Once per file: a slider dragged below the reference would otherwise
      // pop up ParaView's message window at every new value.
      s.driftWarned = true;
      const std::string budgetText = describeBudget(this->BudgetMode, this->BitsPerVertex, this->TargetError);
      vtkWarningMacro("AWC reader: " << s.path << ": at " << budgetText
                                     << ", below the file's reference budget ("
                                     << roundUp(this->ReferenceBitsPerVertex, 3)
                                     << " bits per vertex), P-frames drift and their error bounds do not "
                                        "hold. The reader's Drift property says whether a budget drifts, "
                                        "the field array AWCDrift which steps do; this warning is given "
                                        "once per file.");
    }
  } catch (const std::exception& e) {
    // A damaged frame may leave the decoder's reference chain half advanced:
    // start from a fresh decoder next time.
    s.close();
    output->Initialize();
    vtkErrorMacro("AWC reader: " << e.what());
    return 0;
  }
  return 1;
}

void vtkAWCReader::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n"
     << indent << "BudgetMode: " << this->BudgetMode << "\n"
     << indent << "BitsPerVertex: " << this->BitsPerVertex << "\n"
     << indent << "TargetError: " << this->TargetError << "\n"
     << indent << "FieldBitsPerValue: " << this->FieldBitsPerValue << "\n"
     << indent << "ReferenceMemoryMB: " << this->ReferenceMemoryMB << "\n"
     << indent << "BitsPerVertexRange: " << this->BitsPerVertexRange[0] << " "
     << this->BitsPerVertexRange[1] << "\n"
     << indent << "ReferenceBitsPerVertex: " << this->ReferenceBitsPerVertex << "\n"
     << indent << "NumberOfTimeSteps: " << this->NumberOfTimeSteps << "\n";
}
