# tools/: the `awc` command line (encode / decode / info), built on the VTK
# classes of AWC::Filters and AWC::Readers, so it reads and writes exactly
# what the ParaView plugin does.  The shell scripts here (setup.sh, demo.sh,
# test.sh) are not part of the build.
#
# Added from cmake/AWCParaView.cmake after the plugin: it needs the AWC VTK
# modules, and ParaView's vtkPVDReader for .pvd input.

add_executable(awc_cli
  awc/Cli.h
  awc/DecodeCommand.cxx
  awc/EncodeCommand.cxx
  awc/InfoCommand.cxx
  awc/OutputWindow.cxx
  awc/Progress.cxx
  awc/main.cxx)
# The library target is already called "awc"; the program still is `awc`.
set_target_properties(awc_cli PROPERTIES
  OUTPUT_NAME awc
  RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
target_link_libraries(awc_cli
  PRIVATE
    AWC::awc
    AWC::Filters
    AWC::Readers
    ParaView::VTKExtensionsIOCore
    VTK::CommonCore
    VTK::CommonDataModel
    VTK::CommonExecutionModel
    VTK::IOXML)
install(TARGETS awc_cli RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")

set(AWC_CLI_PATH "$<TARGET_FILE:awc_cli>" PARENT_SCOPE)
