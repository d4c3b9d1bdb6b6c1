# AWC::Filters: thin VTK classes over libawc.  All mesh logic stays in the codec;
# these only move data between VTK objects and awc types.
vtk_module_add_module(AWC::Filters
  # Built into the plugin library itself, so that AWC.so is one self-contained
  # file and libawc (static) is linked exactly once however many AWC modules
  # the plugin bundles.
  FORCE_STATIC
  CLASSES
    vtkAWCHierarchyFilter
  # The adapter is a set of plain functions over awc types: nothing for the
  # ParaView client-server wrapper to expose (and it could not parse awc/).
  NOWRAP_CLASSES
    vtkAWCMeshAdapter)

# PUBLIC: vtkAWCMeshAdapter.h exposes awc::PolygonCells to its users.
vtk_module_link(AWC::Filters
  PUBLIC
    AWC::awc)
