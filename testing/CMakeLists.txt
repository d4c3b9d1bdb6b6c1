find_package(GTest REQUIRED)
include(GoogleTest)

if(AWC_BUILD_PARAVIEW)
  add_subdirectory(support)  # awc_testing_vtk: .pvd loader for the shared data
endif()
add_subdirectory(codec)
add_subdirectory(golden)  # the generator; codec/ runs the golden-file test
add_subdirectory(fuzz)
if(AWC_BUILD_PARAVIEW)
  add_subdirectory(simulation)  # awc_simulate: Bullet soft-body scenes as .pvd series
  add_subdirectory(paraview)    # after simulation: a test runs the simulator
  add_subdirectory(benchmarks)  # after simulation: its smoke test simulates a scene
endif()
