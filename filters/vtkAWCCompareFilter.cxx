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

} // namespace

vtkAWCCompareFilter::vtkAWCCompareFilter() {
  this->SetNumberOfInputPorts(2);
}

void vtkAWCCompareFilter::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
}

int vtkAWCCompareFilter::RequestUpdateExtent(vtkInformation*, vtkInformationVector** inputVector,
                                            vtkInformationVector* outputVector) {
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkInformation* original = inputVector[0]->GetInformationObject(0);
  vtkInformation* decoded = inputVector[1]->GetInformationObject(0);
  using SDDP = vtkStreamingDemandDrivenPipeline;
  const double time = outInfo->Has(SDDP::UPDATE_TIME_STEP()) ? outInfo->Get(SDDP::UPDATE_TIME_STEP())
    : original->Has(SDDP::TIME_STEPS()) && original->Length(SDDP::TIME_STEPS()) > 0
    ? original->Get(SDDP::TIME_STEPS())[0]
    : 0.0;
  if (outInfo->Has(SDDP::UPDATE_TIME_STEP()) || original->Has(SDDP::TIME_STEPS())) {
    original->Set(SDDP::UPDATE_TIME_STEP(), time);
    decoded->Set(SDDP::UPDATE_TIME_STEP(), time);
  }
  return 1;
}

int vtkAWCCompareFilter::RequestData(vtkInformation*, vtkInformationVector** inputVector,
                                     vtkInformationVector* outputVector) {
  vtkPolyData* original = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* decoded = vtkPolyData::GetData(inputVector[1], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  if (!original || !decoded || !output) {
    vtkErrorMacro("AWC compare: needs two vtkPolyData inputs (original, decoded).");
    return 0;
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
    return 0;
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
