// vtkAWCHierarchyFilter: shows what the AWC codec's progressive hierarchy does
// with a surface mesh, without compressing anything.
//
// Output: a shallow copy of the input plus
//   point data  AWCBatch      (Int32) batch in which the vertex is removed,
//                             0 = removed first from the full mesh, -1 = base;
//                             the active scalars (ParaView colours by it);
//   field data  AWCNumBatches (Int32, 1 value) number of batches;
//               AWCNumBase    (Int32, 1 value) number of base vertices.
// The hierarchy is built by awc::ProgressiveHierarchy with default options,
// the same call the encoder makes, so the colours match a compressed file.
// Meshes the codec refuses produce a vtkErrorMacro carrying the codec's
// message (which names the offending vertex / cell / edge) and no output.
#pragma once

#include "AWCFiltersModule.h" // export macro
#include "vtkPolyDataAlgorithm.h"

class AWCFILTERS_EXPORT vtkAWCHierarchyFilter : public vtkPolyDataAlgorithm {
public:
  static vtkAWCHierarchyFilter* New();
  vtkTypeMacro(vtkAWCHierarchyFilter, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

protected:
  vtkAWCHierarchyFilter() = default;
  ~vtkAWCHierarchyFilter() override = default;

  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
                  vtkInformationVector* outputVector) override;

private:
  vtkAWCHierarchyFilter(const vtkAWCHierarchyFilter&) = delete;
  void operator=(const vtkAWCHierarchyFilter&) = delete;
};
