# AWC::Readers: the .awc reader.  Like AWC::Filters it is a thin VTK layer:
# awc::Decoder does the decoding, the reader moves its output into vtkPolyData.
vtk_module_add_module(AWC::Readers
  # Static and bundled into AWC.so, for the reason given in filters/.
  FORCE_STATIC
  CLASSES
    vtkAWCReader
  PRIVATE_HEADERS
    vtkAWCReaderInternals.h)

# PRIVATE: the reader's header has no awc types; its implementation uses the
# decoder and the array adapter of AWC::Filters.
vtk_module_link(AWC::Readers
  PRIVATE
    AWC::awc)
