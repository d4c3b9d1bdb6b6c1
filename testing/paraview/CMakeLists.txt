# pvbatch tests of the AWC ParaView plugin: it loads into a real ParaView, its
# proxies (hierarchy filter, .awc writer and reader, compare filter) run,
# bad meshes and damaged files are refused without taking ParaView down; the
# `awc` command line and the plain VTK Python package are tested here too.
# Needs the AWC target and AWC_PLUGIN_PATH from cmake/AWCParaView.cmake.

if(NOT TARGET AWC OR NOT AWC_PLUGIN_PATH)
  message(FATAL_ERROR "testing/paraview needs the AWC plugin (AWC_BUILD_PARAVIEW=ON).")
endif()

# Prefer the pvbatch of the ParaView we built against.
find_program(AWC_PVBATCH_EXECUTABLE
  NAMES pvbatch
  HINTS "${ParaView_PREFIX_PATH}/bin"
  DOC "pvbatch used by the AWC plugin tests")
if(NOT AWC_PVBATCH_EXECUTABLE)
  message(FATAL_ERROR
    "pvbatch not found (Debian: python3-paraview); set AWC_PVBATCH_EXECUTABLE "
    "or configure with -DAWC_BUILD_TESTING=OFF.")
endif()

# Every script takes the plugin path as its first argument (extra arguments
# after the script name follow it).  Besides the exit status, a debug-leaks
# VTK reporting leaked objects fails the test: the classes must release
# everything they create.  Status 77 means "skipped" (shared data absent).
function(awc_add_pvbatch_test name script)
  add_test(NAME "paraview.${name}"
    COMMAND "${AWC_PVBATCH_EXECUTABLE}"
            "${CMAKE_CURRENT_SOURCE_DIR}/${script}" "${AWC_PLUGIN_PATH}" ${ARGN})
  set_tests_properties("paraview.${name}" PROPERTIES
    FAIL_REGULAR_EXPRESSION "instance\\(s\\) still around"
    SKIP_RETURN_CODE 77
    LABELS "paraview"
    TIMEOUT 300)
endfunction()

awc_add_pvbatch_test(plugin_loads plugin_loads.py)
awc_add_pvbatch_test(plugin_refuses_bad_input plugin_refuses_bad_input.py)

# .awc reader, writer and comparison filter on series the tests make.
awc_add_pvbatch_test(generated_roundtrip generated_roundtrip.py)
awc_add_pvbatch_test(writer_options writer_options.py)
awc_add_pvbatch_test(writer_refuses writer_refuses.py)
awc_add_pvbatch_test(changing_mesh changing_mesh.py "$<TARGET_FILE:awc_cli>")
awc_add_pvbatch_test(writer_failure_visible writer_failure_visible.py "${AWC_PVBATCH_EXECUTABLE}")
awc_add_pvbatch_test(reader_random_access reader_random_access.py)
awc_add_pvbatch_test(reader_bad_files reader_bad_files.py)
awc_add_pvbatch_test(compare_filter compare_filter.py)
awc_add_pvbatch_test(cli_roundtrip cli_roundtrip.py "$<TARGET_FILE:awc_cli>")

# The writer and the reader under MPI: `mpiexec -n 2 pvbatch` (Debian's ParaView is built
# with Open MPI).  Root may run it (CI does), and two ranks may share fewer
# cores; run_mpi.sh skips where two MPI processes cannot start at all.
find_program(AWC_MPIEXEC_EXECUTABLE NAMES mpiexec mpirun DOC "mpiexec for the parallel pvbatch tests")
if(AWC_MPIEXEC_EXECUTABLE)
  add_test(NAME paraview.parallel_writer
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_mpi.sh" "${AWC_MPIEXEC_EXECUTABLE}" "${AWC_PVBATCH_EXECUTABLE}"
            "${CMAKE_CURRENT_SOURCE_DIR}/parallel_writer.py" "${AWC_PLUGIN_PATH}" "$<TARGET_FILE:awc_cli>")
  add_test(NAME paraview.parallel_reader
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_mpi.sh" "${AWC_MPIEXEC_EXECUTABLE}" "${AWC_PVBATCH_EXECUTABLE}"
            "${CMAKE_CURRENT_SOURCE_DIR}/parallel_reader.py" "${AWC_PLUGIN_PATH}" "$<TARGET_FILE:awc_cli>")
  set_tests_properties(paraview.parallel_writer paraview.parallel_reader PROPERTIES
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1"
    FAIL_REGULAR_EXPRESSION "instance\\(s\\) still around"
    SKIP_RETURN_CODE 77
    LABELS "paraview;mpi"
    TIMEOUT 300)
else()
  message(STATUS "AWC: no mpiexec; the parallel writer and reader tests are not built")
endif()

# The shared reference sequences (skip when ../shared/data is absent;
# $AWC_SHARED_DATA overrides the directory, as for the codec tests).
set(awc_shared_data "${PROJECT_SOURCE_DIR}/../shared/data")
awc_add_pvbatch_test(shared_roundtrip.horse shared_roundtrip.py
  "${awc_shared_data}" horse-gallop horse-gallop)
awc_add_pvbatch_test(shared_roundtrip.chicken shared_roundtrip.py
  "${awc_shared_data}" chickenCrossing chickenCrossing)
# 400 steps read seven times, twice backwards (every P-frame replays its
# chain): about a minute on an idle 2-core machine, three on a busy one.
set_tests_properties(paraview.shared_roundtrip.chicken PROPERTIES TIMEOUT 900)

# Plain VTK Python (no ParaView proxies) on the wrapped package awc_vtk, with
# the interpreter the wrapping was built for.
if(TARGET AWC::Python AND AWC_PYTHON_DIR)
  add_test(NAME paraview.vtk_python
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/vtk_python.py")
  set_tests_properties(paraview.vtk_python PROPERTIES
    ENVIRONMENT "PYTHONPATH=${AWC_PYTHON_DIR}"
    FAIL_REGULAR_EXPRESSION "instance\\(s\\) still around"
    LABELS "paraview"
    TIMEOUT 300)
endif()

# Real solver fields from the Bullet simulator through the writer and reader.
if(TARGET awc_simulate)
  awc_add_pvbatch_test(fields_simulated fields_simulated.py "$<TARGET_FILE:awc_simulate>" "$<TARGET_FILE:awc_cli>")
  awc_add_pvbatch_test(tear_simulated tear_simulated.py "$<TARGET_FILE:awc_simulate>" "$<TARGET_FILE:awc_cli>")
endif()

# The real GUI (the `paraview` binary) under Xvfb, driven by Qt events:
# File > Open, the budget slider, the time toolbar, AWC Compare on two
# selected sources, AWC Hierarchy Levels, File > Save Data.  Skips (77)
# without Xvfb or paraview; screenshots and ParaView's output go to
# build/testing/paraview/gui_session/.
find_program(AWC_PARAVIEW_EXECUTABLE
  NAMES paraview
  HINTS "${ParaView_PREFIX_PATH}/bin"
  DOC "paraview (GUI) used by the AWC GUI test")
if(NOT AWC_PARAVIEW_EXECUTABLE)
  set(AWC_PARAVIEW_EXECUTABLE paraview)  # the test skips with a message
endif()
if(NOT Python3_EXECUTABLE)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
endif()
add_test(NAME paraview.gui_session
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/gui_session.py"
          "${AWC_PARAVIEW_EXECUTABLE}" "${AWC_PLUGIN_PATH}" "$<TARGET_FILE:awc_cli>"
          "${CMAKE_CURRENT_BINARY_DIR}/gui_session")
set_tests_properties(paraview.gui_session PROPERTIES
  SKIP_RETURN_CODE 77
  LABELS "paraview"
  TIMEOUT 180)
