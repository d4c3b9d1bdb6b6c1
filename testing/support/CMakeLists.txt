# awc_testing_vtk: VTK-based helpers for tests and benchmarks (loading the
# shared .pvd sequences).  Only built with AWC_BUILD_PARAVIEW, since it needs
# ParaView's VTK; the codec's own tests must not depend on it.
add_library(awc_testing_vtk STATIC
  PvdSeries.cxx
  PvdSeries.h)
target_include_directories(awc_testing_vtk
  PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
# AWC::Filters for its mesh adapter: tests then see exactly the mesh that the
# plugin (and later the .awc writer) hands to the codec.
target_link_libraries(awc_testing_vtk
  PUBLIC
    AWC::awc
  PRIVATE
    AWC::Filters
    VTK::CommonCore
    VTK::CommonDataModel
    VTK::IOXML
    VTK::IOXMLParser)
# Where to look for ../shared/data when AWC_SHARED_DATA is not set.
target_compile_definitions(awc_testing_vtk
  PRIVATE "AWC_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
