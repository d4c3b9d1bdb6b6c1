// vtkAWCArrayAdapter: point and cell data arrays between VTK and the codec's
// awc::DataArray (raw little-endian values plus a type tag).
//
// Shared by the writer (VTK -> codec) and the reader (codec -> VTK) so that
// both agree on the type mapping.  The codec stores arrays losslessly; what a
// round trip cannot keep is VTK-only metadata: the array class where two VTK
// types share one codec type (char / signed char -> Int8; long, long long and
// vtkIdType -> Int64, read back as vtkIdTypeArray), component names, and the
// "active attribute" flags.  Plain functions: nothing here has state.
#pragma once

#include "AWCFiltersModule.h" // export macro

#include "awc/DataArray.h"

#include "vtkSmartPointer.h"

#include <cstdint>
#include <vector>

class vtkAbstractArray;
class vtkDataArray;

namespace awc_vtk {

// The codec value type of a VTK data type (VTK_FLOAT, ...); false for types
// the codec does not carry (strings, variants, bits).
AWCFILTERS_EXPORT bool codecValueType(int vtkType, awc::ValueType& out);

// Copies a numeric VTK array (any memory layout) into a codec array.  With a
// non-empty `tupleIds`, only those tuples, in that order (cell data of the
// cells the codec keeps).  Returns false, and leaves `out` alone, for an
// array the codec cannot carry (non-numeric, unnamed).
AWCFILTERS_EXPORT bool toCodecArray(vtkAbstractArray* array, awc::Association association,
                                    const std::vector<int64_t>& tupleIds, awc::DataArray& out);

// A new VTK array holding a copy of a codec array.
AWCFILTERS_EXPORT vtkSmartPointer<vtkDataArray> toVTKArray(const awc::DataArray& array);
// An array of the type, components and tuples described (its values not
// set; in huge pages as sizeLarge gives them), for a decoder to write into
// (awc::Decoder::setArrayDestination).
AWCFILTERS_EXPORT vtkSmartPointer<vtkDataArray> makeVTKArray(const awc::DataArray& described);

// Sizes a new (empty) VTK array to `tuples` and asks for huge pages on its
// memory before anything writes it (awc/HugePages.h): the reader's output
// arrays are fresh memory at every step, which a million-vertex step spent
// as long faulting in as decoding.
AWCFILTERS_EXPORT void sizeLarge(vtkDataArray* array, int64_t tuples);

} // namespace awc_vtk
