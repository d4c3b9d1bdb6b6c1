# The AWC ParaView plugin.  Reached through paraview_plugin_build() in
# cmake/AWCParaView.cmake, never through a plain add_subdirectory().
#
# The VTK classes live in their own modules (filters/, later readers/) so that
# C++ code can use them without ParaView; this file only bundles them and adds
# one server-manager XML per proxy.
paraview_add_plugin(AWC
  REQUIRED_ON_SERVER
  VERSION "0.1"
  MODULES AWC::Filters
  MODULE_FILES "${PROJECT_SOURCE_DIR}/filters/vtk.module"
  SERVER_MANAGER_XML
    AWCHierarchyFilter.xml)
