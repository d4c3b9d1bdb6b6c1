#include "vtkAWCCompareFilter.h"

#include "vtkAWCMeshAdapter.h"

#include "awc/Metrics.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

vtkStandardNewMacro(vtkAWCCompareFilter);

namespace {

vtkNew<vtkDoubleArray> singleValue(const char* name, double value) {
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfValues(1);
  array->SetValue(0, value);
  return array;
}

// Field data of an AWC reader's output (it travels through most filters).
bool fromAwcReader(vtkPolyData* mesh) {
  return mesh->GetFieldData()->GetAbstractArray("AWCBitsPerVertex") != nullptr;
}

// After the error message: an empty output and 1, not 0, because a failed
// RequestData makes the executive add a dump of the whole request (a
// vtkInformation listing) to the message ParaView shows.
int fail(vtkPolyData* output) {
  if (output) {
    output->Initialize();
  }
  return 1;
}

} // namespace

vtkAWCCompareFilter::vtkAWCCompareFilter() {
  this->SetNumberOfInputPorts(2);
}

int vtkAWCCompareFilter::FillInputPortInformation(int port, vtkInformation* info) {
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  if (port == 0) {
    info->Set(vtkAlgorithm::INPUT_IS_REPEATABLE(), 1);
  } else {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

void vtkAWCCompareFilter::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
}

int vtkAWCCompareFilter::RequestUpdateExtent(vtkInformation*, vtkInformationVector** inputVector,
                                            vtkInformationVector* outputVector) {
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkInformation* first = inputVector[0]->GetInformationObject(0);
  if (!first) {
    return 1;
  }
  using SDDP = vtkStreamingDemandDrivenPipeline;
  const bool timed = outInfo->Has(SDDP::UPDATE_TIME_STEP()) != 0;
  const bool firstHasSteps = first->Has(SDDP::TIME_STEPS()) && first->Length(SDDP::TIME_STEPS()) > 0;
  if (!timed && !first->Has(SDDP::TIME_STEPS())) {
    return 1;
  }
  const double time = timed ? outInfo->Get(SDDP::UPDATE_TIME_STEP())
    : firstHasSteps         ? first->Get(SDDP::TIME_STEPS())[0]
                            : 0.0;
  for (int port = 0; port < 2; ++port) {
    for (int k = 0; k < inputVector[port]->GetNumberOfInformationObjects(); ++k) {
      inputVector[port]->GetInformationObject(k)->Set(SDDP::UPDATE_TIME_STEP(), time);
    }
  }
  return 1;
}

int vtkAWCCompareFilter::RequestData(vtkInformation*, vtkInformationVector** inputVector,
                                     vtkInformationVector* outputVector) {
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  const int onFirst = inputVector[0]->GetNumberOfInformationObjects();
  const int onSecond = inputVector[1]->GetNumberOfInformationObjects();
  vtkPolyData* original = nullptr;
  vtkPolyData* decoded = nullptr;
  if (onFirst == 1 && onSecond == 1) {
    original = vtkPolyData::GetData(inputVector[0], 0);
    decoded = vtkPolyData::GetData(inputVector[1], 0);
  } else if (onFirst == 2 && onSecond == 0) {
    // Both selected in the pipeline browser: ParaView connects them to the
    // first port in selection order, which the user cannot see.  The reader's
    // field data tells the decoded one; otherwise the order decides.
    original = vtkPolyData::GetData(inputVector[0], 0);
    decoded = vtkPolyData::GetData(inputVector[0], 1);
    if (original && decoded && fromAwcReader(original) && !fromAwcReader(decoded)) {
      std::swap(original, decoded);
    }
  } else {
    const std::string got = std::to_string(onFirst) + " input(s) on Input and " + std::to_string(onSecond) +
      " on Decoded";
    vtkErrorMacro("AWC compare: needs the original and the decoded mesh; got "
                  << got
                  << ".  Select both in the Pipeline Browser (Ctrl-click) before Filters > AWC > AWC "
                     "Compare, use Change Input to set Input and Decoded, or in Python AWCCompare(Input="
                     "original, Decoded=reader).");
    return fail(output);
  }
  if (!original || !decoded || !output) {
    vtkErrorMacro("AWC compare: both inputs must be vtkPolyData (original, decoded).");
    return fail(output);
  }
  if (original == decoded) {
    vtkErrorMacro("AWC compare: the original and the decoded input are the same data; the error would "
                  "be 0.  Connect the original series and the AWC reader of its file.");
    return fail(output);
  }
  vtkInformation* a = original->GetInformation();
  vtkInformation* b = decoded->GetInformation();
  if (a->Has(vtkDataObject::DATA_TIME_STEP()) && b->Has(vtkDataObject::DATA_TIME_STEP()) &&
      a->Get(vtkDataObject::DATA_TIME_STEP()) != b->Get(vtkDataObject::DATA_TIME_STEP())) {
    vtkWarningMacro("AWC compare: the original is at t = " << a->Get(vtkDataObject::DATA_TIME_STEP())
                                                          << ", the decoded mesh at t = "
                                                          << b->Get(vtkDataObject::DATA_TIME_STEP())
                                                          << "; the figures compare different steps.");
  }
  const std::vector<double> x = awc_vtk::pointsAsDoubles(original->GetPoints());
  const std::vector<double> y = awc_vtk::pointsAsDoubles(decoded->GetPoints());
  if (x.size() != y.size()) {
    vtkErrorMacro("AWC compare: the original has " << x.size() / 3 << " points, the decoded mesh "
                                                   << y.size() / 3 << "; they must be the same mesh.");
    return fail(output);
  }
  const int64_t n = int64_t(x.size() / 3);

  vtkNew<vtkDoubleArray> magnitude;
  magnitude->SetName("ErrorMagnitude");
  magnitude->SetNumberOfValues(n);
  for (int64_t v = 0; v < n; ++v) {
    const double* a = x.data() + 3 * v;
    const double* b = y.data() + 3 * v;
    magnitude->SetValue(v, std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                                     (a[2] - b[2]) * (a[2] - b[2])));
  }
  const awc::FrameError e = n > 0 ? awc::frameError(x.data(), y.data(), n) : awc::FrameError{};

  output->ShallowCopy(decoded);
  output->GetPointData()->AddArray(magnitude);
  output->GetPointData()->SetActiveScalars("ErrorMagnitude");
  // Added to the decoded mesh's own field data (the reader's budget and
  // bounds), so one plot over time can show bound and measured error.
  vtkFieldData* field = output->GetFieldData();
  field->AddArray(singleValue("RMSE", e.rmse));
  field->AddArray(singleValue("MaxError", e.maxError));
  field->AddArray(singleValue("KGError", e.kg));
  return 1;
}
