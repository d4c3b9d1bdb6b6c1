# pvbatch tests of the AWC ParaView plugin: it loads into a real ParaView, its
# proxy runs, and bad meshes are refused without taking ParaView down.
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

# Every script takes the plugin path as its first argument.  Besides the exit
# status, a debug-leaks VTK reporting leaked objects fails the test: the
# filter must release everything it creates.
function(awc_add_pvbatch_test name script)
  add_test(NAME "paraview.${name}"
    COMMAND "${AWC_PVBATCH_EXECUTABLE}"
            "${CMAKE_CURRENT_SOURCE_DIR}/${script}" "${AWC_PLUGIN_PATH}")
  set_tests_properties("paraview.${name}" PROPERTIES
    FAIL_REGULAR_EXPRESSION "instance\\(s\\) still around"
    LABELS "paraview"
    TIMEOUT 120)
endfunction()

awc_add_pvbatch_test(plugin_loads plugin_loads.py)
awc_add_pvbatch_test(plugin_refuses_bad_input plugin_refuses_bad_input.py)
