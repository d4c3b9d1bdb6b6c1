# ParaView side of AWC: the VTK modules under filters/ and readers/, the
# ParaView plugin "AWC" that bundles them, their Python wrapping and the `awc`
# command line (tools/).  Included from the top-level CMakeLists.txt after the
# codec, so AWC::awc already exists when the modules link to it.
#
# Results for the rest of the build:
#   - target AWC (the plugin, a loadable module), the VTK modules AWC::Filters
#     and AWC::Readers, AWC::Python (package awc_vtk) and awc_cli (build/bin/awc);
#   - AWC_PLUGIN_PATH: full path of the built plugin library in the build tree,
#     which the pvbatch tests hand to LoadPlugin();
#   - AWC_PYTHON_DIR: the directory holding awc_vtk (for PYTHONPATH).

find_package(ParaView REQUIRED)
include(GNUInstallDirs)

# The plugin is wired in a function so that the settings ParaView's plugin
# machinery reads from variables (BUILD_SHARED_LIBS, output directories) stay
# local to it and do not leak into the codec's tests and benchmarks.
function(_awc_add_paraview_plugin)
  # paraview_add_plugin builds a STATIC plugin (not loadable by LoadPlugin)
  # unless BUILD_SHARED_LIBS is on.  The project itself builds libawc static.
  set(BUILD_SHARED_LIBS ON)

  # Building the plugin is the whole point of AWC_BUILD_PARAVIEW, so it is on
  # by default and its PARAVIEW_PLUGIN_ENABLE_AWC option is kept out of sight.
  paraview_plugin_scan(
    PLUGIN_FILES            "${PROJECT_SOURCE_DIR}/plugin/paraview.plugin"
    PROVIDES_PLUGINS        awc_plugins
    REQUIRES_MODULES        awc_plugin_required_modules
    ENABLE_BY_DEFAULT       ON
    HIDE_PLUGINS_FROM_CACHE ON)

  foreach(awc_module IN LISTS awc_plugin_required_modules)
    if(NOT TARGET "${awc_module}")
      message(FATAL_ERROR
        "AWC plugin: ParaView does not provide the VTK module ${awc_module}; "
        "install paraview-dev or configure with -DAWC_BUILD_PARAVIEW=OFF.")
    endif()
  endforeach()

  # Same layout as an installed ParaView (lib/paraview-5.11/plugins/AWC/AWC.so)
  # in the build tree too, so tests and users find the plugin in one place.
  paraview_plugin_build(
    RUNTIME_DESTINATION  "${CMAKE_INSTALL_BINDIR}"
    LIBRARY_DESTINATION  "${CMAKE_INSTALL_LIBDIR}"
    LIBRARY_SUBDIRECTORY "${PARAVIEW_PLUGIN_SUBDIR}"
    PLUGINS_FILE_NAME    "awc.plugins.xml"
    PLUGINS              ${awc_plugins})

  if(NOT TARGET AWC)
    message(FATAL_ERROR "AWC plugin: not built (is PARAVIEW_PLUGIN_ENABLE_AWC off?); "
      "it is required with AWC_BUILD_PARAVIEW=ON.")
  endif()

  # Taken from the target rather than rebuilt from the destinations above, so
  # it stays right if ParaView changes where paraview_add_plugin puts plugins.
  get_target_property(awc_plugin_dir AWC LIBRARY_OUTPUT_DIRECTORY)
  get_target_property(awc_plugin_name AWC OUTPUT_NAME)
  if(NOT awc_plugin_name)
    set(awc_plugin_name AWC)
  endif()
  set(awc_plugin_path "${awc_plugin_dir}/${awc_plugin_name}${CMAKE_SHARED_MODULE_SUFFIX}")
  set(AWC_PLUGIN_PATH "${awc_plugin_path}" CACHE INTERNAL
    "Full path of the AWC ParaView plugin library in the build tree")
  set(AWC_PLUGIN_PATH "${awc_plugin_path}" PARENT_SCOPE)
endfunction()

_awc_add_paraview_plugin()
message(STATUS "AWC ParaView plugin: ${AWC_PLUGIN_PATH}")

# Plain VTK Python: the AWC modules wrapped as the package `awc_vtk`
# (build/python/awc_vtk), importable next to ParaView's `vtkmodules`:
#   PYTHONPATH=build/python pvpython -c "from awc_vtk.AWCReaders import vtkAWCReader"
# The extension modules link the static module libraries, so they are
# independent of AWC.so (a process may load both).
function(_awc_wrap_python)
  set(BUILD_SHARED_LIBS ON)
  find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  vtk_module_wrap_python(
    MODULES          AWC::Filters AWC::Readers
    TARGET           AWC::Python
    WRAPPED_MODULES  awc_wrapped_modules
    BUILD_STATIC     OFF
    INSTALL_HEADERS  OFF
    PYTHON_PACKAGE   "awc_vtk"
    MODULE_DESTINATION "python"
    LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}")
  # The package itself: import the classes of both modules.
  file(WRITE "${PROJECT_BINARY_DIR}/python/awc_vtk/__init__.py"
    "\"\"\"AWC VTK classes: vtkAWCReader, vtkAWCWriter, vtkAWCCompareFilter, vtkAWCHierarchyFilter.\"\"\"\n"
    "from .AWCFilters import *  # noqa: F401,F403\n"
    "from .AWCReaders import *  # noqa: F401,F403\n")
  set(AWC_PYTHON_DIR "${PROJECT_BINARY_DIR}/python" CACHE INTERNAL
    "Directory to add to PYTHONPATH for `import awc_vtk`")
endfunction()
_awc_wrap_python()

# The `awc` command line (build/bin/awc), on the same VTK modules.
add_subdirectory("${PROJECT_SOURCE_DIR}/tools" "${PROJECT_BINARY_DIR}/tools")
