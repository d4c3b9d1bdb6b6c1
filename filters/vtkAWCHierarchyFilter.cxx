#include "vtkAWCHierarchyFilter.h"

#include "vtkAWCMeshAdapter.h"

#include "awc/Error.h"
#include "awc/ProgressiveHierarchy.h"
#include "awc/TriangleMesh.h"

#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"

#include <exception>
#include <string>

vtkStandardNewMacro(vtkAWCHierarchyFilter);

namespace {

vtkNew<vtkIntArray> singleValue(const char* name, int value) {
  vtkNew<vtkIntArray> array;
  array->SetName(name);
  array->SetNumberOfValues(1);
  array->SetValue(0, value);
  return array;
}

} // namespace

void vtkAWCHierarchyFilter::PrintSelf(ostream& os, vtkIndent indent) {
  this->Superclass::PrintSelf(os, indent);
}

int vtkAWCHierarchyFilter::RequestData(vtkInformation*, vtkInformationVector** inputVector,
                                       vtkInformationVector* outputVector) {
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  if (!input || !output) {
    vtkErrorMacro("AWC hierarchy: input and output must be vtkPolyData.");
    return 0;
  }

  try {
    const awc_vtk::PolyDataMesh adapted = awc_vtk::meshFromPolyData(input);
    const awc::TriangleMesh mesh =
      awc::TriangleMesh::fromPolygons(adapted.points.data(), adapted.numPoints, adapted.cells);
    const awc::ProgressiveHierarchy hierarchy = awc::ProgressiveHierarchy::build(mesh);
    // One batch value per input point is the contract of AWCBatch; a codec
    // that renumbered or dropped vertices would break it silently.
    if (int64_t(hierarchy.numVertices()) != adapted.numPoints) {
      throw awc::Error("hierarchy has " + std::to_string(hierarchy.numVertices()) +
                       " vertices for " + std::to_string(adapted.numPoints) + " input points");
    }

    vtkNew<vtkIntArray> batch;
    batch->SetName("AWCBatch");
    batch->SetNumberOfValues(hierarchy.numVertices());
    for (int32_t v = 0; v < hierarchy.numVertices(); ++v) {
      batch->SetValue(v, hierarchy.batchOf(v));
    }

    output->ShallowCopy(input);
    output->GetPointData()->AddArray(batch);
    // Active scalars: ParaView colours a new representation by them, so the
    // filter's output shows the batches on Apply (its purpose) instead of a
    // solid colour or the input's own scalars.
    output->GetPointData()->SetActiveScalars("AWCBatch");
    output->GetFieldData()->AddArray(singleValue("AWCNumBatches", hierarchy.numBatches()));
    output->GetFieldData()->AddArray(
      singleValue("AWCNumBase", int(hierarchy.baseVertices().size())));
  } catch (const awc::Error& e) {
    vtkErrorMacro("AWC hierarchy: mesh refused: " << e.what());
    output->Initialize(); // no half-annotated output
    return 0;
  } catch (const std::exception& e) {
    // Anything else (out of memory, ...) must not unwind through the VTK
    // pipeline, which would take ParaView down with it.
    vtkErrorMacro("AWC hierarchy: internal failure: " << e.what());
    output->Initialize();
    return 0;
  }
  return 1;
}
