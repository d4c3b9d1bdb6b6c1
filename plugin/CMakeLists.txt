# The AWC ParaView plugin.  Reached through paraview_plugin_build() in
# cmake/AWCParaView.cmake, never through a plain add_subdirectory().
#
# The VTK classes live in their own modules (filters/, readers/) so that C++
# code, the `awc` command line and plain VTK Python can use them without
# ParaView; this file only bundles them and adds one server-manager XML per
# proxy.
paraview_add_plugin(AWC
  REQUIRED_ON_SERVER
  VERSION "0.1"
  MODULES
    AWC::Filters
    AWC::Readers
  MODULE_FILES
    "${PROJECT_SOURCE_DIR}/filters/vtk.module"
    "${PROJECT_SOURCE_DIR}/readers/vtk.module"
  SERVER_MANAGER_XML
    AWCCompareFilter.xml
    AWCHierarchyFilter.xml
    AWCReader.xml
    AWCWriter.xml)
