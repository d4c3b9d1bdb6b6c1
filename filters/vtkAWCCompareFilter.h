// vtkAWCCompareFilter: how far a decoded mesh is from the original, per point
// and per time step.
//
// Input 0: the original surface; input 1: the decoded one (same points, same
// order, e.g. an AWC reader of a file written from input 0).  Output: a
// shallow copy of the decoded mesh plus
//   point data  ErrorMagnitude (double) |decoded - original| per point;
//   field data  RMSE, MaxError (absolute, in the data's units) and KGError
//               (percent: 100 ||X - Y|| / ||X - centroid(X)||), one value
//               each, computed by the codec's awc::frameError so that they
//               match what the encoder and the reader report.
// Field data of one tuple per step is what "Plot Data Over Time" (Field Data)
// draws against time.  Both inputs are asked for the same time (a warning
// says so if their data still carry different times); the output's time
// steps are those of input 0.
#pragma once

#include "AWCFiltersModule.h" // export macro
#include "vtkPolyDataAlgorithm.h"

class AWCFILTERS_EXPORT vtkAWCCompareFilter : public vtkPolyDataAlgorithm {
public:
  static vtkAWCCompareFilter* New();
  vtkTypeMacro(vtkAWCCompareFilter, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Convenience for the second input (the decoded mesh).
  void SetDecodedConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }

protected:
  vtkAWCCompareFilter();
  ~vtkAWCCompareFilter() override = default;

  // Both inputs must describe the same instant: a request without a time
  // (some plot-over-time filters start that way) asks both for input 0's
  // first time step instead of leaving each source at its own last step.
  int RequestUpdateExtent(vtkInformation* request, vtkInformationVector** inputVector,
                          vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
                  vtkInformationVector* outputVector) override;

private:
  vtkAWCCompareFilter(const vtkAWCCompareFilter&) = delete;
  void operator=(const vtkAWCCompareFilter&) = delete;
};
