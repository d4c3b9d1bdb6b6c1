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

# The help pages (the Properties panel's "?" button) are generated from the
# XMLs above, but ParaView 5.11's rule depends on the list of XML files, not
# on the files (its DEPENDS names an unset variable), and the .qch only on
# ParaView's own script: an edited XML left the help stale until a fresh
# build directory.  Add the missing dependencies to both rules.
set(awc_help_dir "${CMAKE_CURRENT_BINARY_DIR}/paraview_help")
if (TARGET AWC_doc AND TARGET AWC_qch)
  add_custom_command(OUTPUT "${awc_help_dir}/AWC_doc.xslt" APPEND
    DEPENDS
      "${CMAKE_CURRENT_SOURCE_DIR}/AWCCompareFilter.xml"
      "${CMAKE_CURRENT_SOURCE_DIR}/AWCHierarchyFilter.xml"
      "${CMAKE_CURRENT_SOURCE_DIR}/AWCReader.xml"
      "${CMAKE_CURRENT_SOURCE_DIR}/AWCWriter.xml")
  add_custom_command(OUTPUT "${awc_help_dir}/AWC.qch" APPEND
    DEPENDS "${awc_help_dir}/AWC_doc.xslt")
endif ()
