# AWC::Filters: thin VTK classes over libawc.  All mesh logic stays in the codec;
# these only move data between VTK objects and awc types.
vtk_module_add_module(AWC::Filters
  # Built into the plugin library itself, so that AWC.so is one self-contained
  # file and libawc (static) is linked exactly once however many AWC modules
  # the plugin bundles.
  FORCE_STATIC
  CLASSES
    vtkAWCCompareFilter
    vtkAWCHierarchyFilter
    vtkAWCWriter
  # The adapters are plain functions over awc types: nothing for the
  # ParaView client-server wrapper to expose (and it could not parse awc/).
  NOWRAP_CLASSES
    vtkAWCArrayAdapter
    vtkAWCBlocksOnRanks
    vtkAWCEncodeAhead
    vtkAWCMeshAdapter
    vtkAWCSurfaceCells
  # The writer's parallel step and its options, more files of vtkAWCWriter.
  SOURCES
    vtkAWCWriterOptions.cxx
    vtkAWCWriterPieces.cxx)

# PUBLIC: the adapter headers expose awc types (PolygonCells, DataArray) to
# their users.
vtk_module_link(AWC::Filters
  PUBLIC
    AWC::awc)
