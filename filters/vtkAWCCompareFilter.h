// vtkAWCCompareFilter: how far a decoded mesh is from the original, per point
// and per time step.
//
// Inputs: the original surface and the decoded one (same points, same order,
// e.g. an AWC reader of a file written from the original), either
//   - port 0 the original and port 1 the decoded mesh (ParaView: Input and
//     Decoded), or
//   - both on port 0 (ParaView: the two sources selected together, then
//     Filters > AWC > AWC Compare).  The one whose field data comes from an
//     AWC reader (it carries AWCBitsPerVertex) is the decoded mesh; when both
//     or neither do, the first connection is the original.
// Anything else (one input, three, or the same data twice) is an error that
// says so.  Output: a shallow copy of the decoded mesh plus
//   point data  ErrorMagnitude (double) |decoded - original| per point;
//   field data  RMSE, MaxError (absolute, in the data's units) and KGError
//               (percent: 100 ||X - Y|| / ||X - centroid(X)||), one value
//               each, computed by the codec's awc::frameError so that they
//               match what the encoder and the reader report.
// Field data of one tuple per step is what "Plot Global Variables Over Time"
// draws against time.  Both inputs are asked for the same time (a warning
// says so if their data still carry different times); the output's time
// steps are those of the first connection of port 0.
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

  // Removes the connections of port 0 only (ParaView's clean command of the
  // repeatable Input property; vtkAlgorithm::RemoveAllInputs would drop the
  // Decoded port too).
  void RemoveAllOriginalConnections() { this->RemoveAllInputConnections(0); }

protected:
  vtkAWCCompareFilter();
  ~vtkAWCCompareFilter() override = default;

  // Port 0 repeatable (original, or original and decoded), port 1 optional.
  int FillInputPortInformation(int port, vtkInformation* info) override;

  // Both inputs must describe the same instant: a request without a time
  // (some plot-over-time filters start that way) asks every input for the
  // first time step of port 0's first connection instead of leaving each
  // source at its own last step.
  int RequestUpdateExtent(vtkInformation* request, vtkInformationVector** inputVector,
                          vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
                  vtkInformationVector* outputVector) override;

private:
  vtkAWCCompareFilter(const vtkAWCCompareFilter&) = delete;
  void operator=(const vtkAWCCompareFilter&) = delete;
};
